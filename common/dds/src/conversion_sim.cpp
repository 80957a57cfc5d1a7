// IDL <-> domain for the simulator's topics.
#include <fmt/format.h>

#include "avp/dds/conversion.hpp"
#include "idl_values.hpp"
#include "message_check.hpp"

namespace avp::dds {

namespace {

// Detections and ground truth carry the class as a number in ObjectClass order.
constexpr std::uint32_t kLastObjectClass = static_cast<std::uint32_t>(ObjectClass::kAvpCar);

}  // namespace

// ---------------------------------------------------------------- LaserScan
avp_msg::LaserScan toIdl(const LaserScan& m) {
  avp_msg::LaserScan out;
  out.header(header(m.stamp));
  out.car_id(m.car_id);
  out.tick(m.tick);
  out.mount(toIdl(m.mount));
  out.angle_min(m.angle_min);
  out.angle_increment(m.angle_increment);
  out.range_max(m.range_max);
  out.ranges(m.ranges);
  return out;
}

Validated<LaserScan> fromIdl(const avp_msg::LaserScan& m, const ValidationContext&) {
  // The mount is in the car's frame, not the premises': no map check.
  MessageCheck check("LaserScan", ValidationContext{});
  check.version(m.header())
      .id("car_id", m.car_id())
      .finite("mount.x", m.mount().x())
      .finite("mount.y", m.mount().y())
      .finite("mount.heading", m.mount().heading())
      .finite("angle_min", m.angle_min())
      .positive("angle_increment", m.angle_increment())
      .positive("range_max", m.range_max())
      .size("ranges", m.ranges().size(), avp_msg::MAX_SCAN_RANGES);
  for (std::size_t i = 0; i < m.ranges().size() && check.ok(); ++i) {
    // A reading beyond range_max (including +inf) means "nothing seen"; NaN
    // and negative readings are faults.
    const float r = m.ranges()[i];
    if (std::isnan(r) || r < 0.0f) check.fail(RejectReason::kNonFinite, fmt::format("ranges[{}] is {}", i, r));
  }
  if (!check.ok()) return std::unexpected(check.rejection());
  return LaserScan{m.header().stamp_ns(), m.car_id(),     m.tick(),      fromIdl(m.mount()),
                   m.angle_min(),         m.angle_increment(), m.range_max(), m.ranges()};
}

// ---------------------------------------------------------------- Odometry
avp_msg::Odometry toIdl(const Odometry& m) {
  avp_msg::Odometry out;
  out.header(header(m.stamp));
  out.car_id(m.car_id);
  out.tick(m.tick);
  out.speed(m.speed);
  out.steering(m.steering);
  out.yaw_rate(m.yaw_rate);
  out.distance(m.distance);
  return out;
}

Validated<Odometry> fromIdl(const avp_msg::Odometry& m, const ValidationContext& context) {
  MessageCheck check("Odometry", context);
  check.version(m.header())
      .id("car_id", m.car_id())
      .finite("speed", m.speed())
      .finite("steering", m.steering())
      .finite("yaw_rate", m.yaw_rate())
      .finite("distance", m.distance());
  if (!check.ok()) return std::unexpected(check.rejection());
  return Odometry{m.header().stamp_ns(), m.car_id(), m.tick(), m.speed(), m.steering(), m.yaw_rate(), m.distance()};
}

// ---------------------------------------------------------------- Detections
avp_msg::Detections toIdl(const Detections& m) {
  avp_msg::Detections out;
  out.header(header(m.stamp));
  out.sensor_id(m.sensor_id);
  out.tick(m.tick);
  out.measured_ns(m.measured);
  out.detections().reserve(m.detections.size());
  for (const Detection& d : m.detections) {
    avp_msg::Detection md;
    md.object_class(static_cast<std::uint32_t>(d.object_class));
    md.position(toIdl(d.position));
    std::array<double, 4> c;
    Eigen::Map<Eigen::Matrix<double, 2, 2, Eigen::RowMajor>>(c.data()) = d.covariance;
    md.covariance(c);
    out.detections().push_back(md);
  }
  return out;
}

Validated<Detections> fromIdl(const avp_msg::Detections& m, const ValidationContext& context) {
  MessageCheck check("Detections", context);
  check.version(m.header()).id("sensor_id", m.sensor_id()).size("detections", m.detections().size(),
                                                                 avp_msg::MAX_DETECTIONS);
  for (std::size_t i = 0; i < m.detections().size() && check.ok(); ++i) {
    const auto& d = m.detections()[i];
    const FieldName f("detections", i);
    check.enumeration(f.then("object_class"), d.object_class(), kLastObjectClass)
        .point(f.then("position"), d.position())
        .covariance(f.then("covariance"), d.covariance());
  }
  if (!check.ok()) return std::unexpected(check.rejection());
  Detections out{m.header().stamp_ns(), m.sensor_id(), m.tick(), m.measured_ns(), {}};
  out.detections.reserve(m.detections().size());
  for (const auto& d : m.detections()) {
    out.detections.push_back({static_cast<ObjectClass>(d.object_class()), fromIdl(d.position()),
                              Eigen::Map<const Eigen::Matrix<double, 2, 2, Eigen::RowMajor>>(d.covariance().data())});
  }
  return out;
}

// ---------------------------------------------------------------- VehicleCommand
avp_msg::VehicleCommand toIdl(const VehicleCommand& m) {
  avp_msg::VehicleCommand out;
  out.header(header(m.stamp));
  out.car_id(m.car_id);
  out.tick(m.tick);
  out.acceleration(m.control.acceleration);
  out.steering_rate(m.control.steering_rate);
  return out;
}

Validated<VehicleCommand> fromIdl(const avp_msg::VehicleCommand& m, const ValidationContext& context) {
  MessageCheck check("VehicleCommand", context);
  check.version(m.header())
      .id("car_id", m.car_id())
      .finite("acceleration", m.acceleration())
      .finite("steering_rate", m.steering_rate());
  if (!check.ok()) return std::unexpected(check.rejection());
  return VehicleCommand{m.header().stamp_ns(), m.car_id(), m.tick(), {m.acceleration(), m.steering_rate()}};
}

// ---------------------------------------------------------------- CollisionEvent
avp_msg::CollisionEvent toIdl(const CollisionEvent& m) {
  avp_msg::CollisionEvent out;
  out.header(header(m.stamp));
  out.car_id(m.car_id);
  out.other_id(m.other_id);
  out.other_kind(m.other_kind);
  out.position(toIdl(m.position));
  out.relative_speed(m.relative_speed);
  out.passive(m.passive);
  return out;
}

Validated<CollisionEvent> fromIdl(const avp_msg::CollisionEvent& m, const ValidationContext& context) {
  MessageCheck check("CollisionEvent", context);
  check.version(m.header())
      .id("car_id", m.car_id())
      .id("other_id", m.other_id())
      .id("other_kind", m.other_kind())
      .point("position", m.position())
      .nonNegative("relative_speed", m.relative_speed());
  if (!check.ok()) return std::unexpected(check.rejection());
  return CollisionEvent{m.header().stamp_ns(), m.car_id(),         m.other_id(), m.other_kind(),
                        fromIdl(m.position()), m.relative_speed(), m.passive()};
}

// ---------------------------------------------------------------- ClockTick, TickAck
avp_msg::ClockTick toIdl(const ClockTick& m) {
  avp_msg::ClockTick out;
  out.header(header(m.stamp));
  out.tick(m.tick);
  out.sim_time_ns(m.sim_time);
  out.step_ns(m.step);
  return out;
}

Validated<ClockTick> fromIdl(const avp_msg::ClockTick& m, const ValidationContext& context) {
  MessageCheck check("ClockTick", context);
  check.version(m.header());
  if (check.ok() && m.step_ns() <= 0) check.fail(RejectReason::kInvalidValue, fmt::format("step_ns is {}", m.step_ns()));
  if (check.ok() && m.sim_time_ns() < 0) {
    check.fail(RejectReason::kInvalidValue, fmt::format("sim_time_ns is {}", m.sim_time_ns()));
  }
  if (!check.ok()) return std::unexpected(check.rejection());
  return ClockTick{m.header().stamp_ns(), m.tick(), m.sim_time_ns(), m.step_ns()};
}

avp_msg::TickAck toIdl(const TickAck& m) {
  avp_msg::TickAck out;
  out.header(header(m.stamp));
  out.process_id(m.process_id);
  out.tick(m.tick);
  return out;
}

Validated<TickAck> fromIdl(const avp_msg::TickAck& m, const ValidationContext& context) {
  MessageCheck check("TickAck", context);
  check.version(m.header()).id("process_id", m.process_id());
  if (!check.ok()) return std::unexpected(check.rejection());
  return TickAck{m.header().stamp_ns(), m.process_id(), m.tick()};
}

// ---------------------------------------------------------------- GroundTruth
avp_msg::GroundTruth toIdl(const GroundTruth& m) {
  avp_msg::GroundTruth out;
  out.header(header(m.stamp));
  out.tick(m.tick);
  out.objects().reserve(m.objects.size());
  for (const TruthObject& o : m.objects) {
    avp_msg::TruthObject t;
    t.id(o.id);
    t.object_class(static_cast<std::uint32_t>(o.object_class));
    t.pose(toIdl(o.pose));
    t.velocity(toIdl(o.velocity));
    t.footprint(toIdl(o.footprint));
    out.objects().push_back(std::move(t));
  }
  return out;
}

Validated<GroundTruth> fromIdl(const avp_msg::GroundTruth& m, const ValidationContext& context) {
  MessageCheck check("GroundTruth", context);
  check.version(m.header()).size("objects", m.objects().size(), avp_msg::MAX_TRUTH_OBJECTS);
  for (std::size_t i = 0; i < m.objects().size() && check.ok(); ++i) {
    const auto& o = m.objects()[i];
    const FieldName f("objects", i);
    check.id(f.then("id"), o.id())
        .enumeration(f.then("object_class"), o.object_class(), kLastObjectClass)
        .pose(f.then("pose"), o.pose())
        .finite(f.then("velocity").then("x"), o.velocity().x())
        .finite(f.then("velocity").then("y"), o.velocity().y())
        .finite(f.then("footprint").then("pose").then("x"), o.footprint().pose().x())
        .finite(f.then("footprint").then("pose").then("y"), o.footprint().pose().y())
        .finite(f.then("footprint").then("pose").then("heading"), o.footprint().pose().heading())
        .positive(f.then("footprint").then("length"), o.footprint().length())
        .positive(f.then("footprint").then("width"), o.footprint().width());
  }
  if (!check.ok()) return std::unexpected(check.rejection());
  GroundTruth out{m.header().stamp_ns(), m.tick(), {}};
  for (const auto& o : m.objects()) {
    out.objects.push_back({o.id(), static_cast<ObjectClass>(o.object_class()), fromIdl(o.pose()),
                           fromIdl(o.velocity()), fromIdl(o.footprint())});
  }
  return out;
}

}  // namespace avp::dds
