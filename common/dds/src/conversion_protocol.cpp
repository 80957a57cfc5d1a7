// IDL <-> domain for the protocol between server, cars and operator.
#include <fmt/format.h>

#include "avp/dds/conversion.hpp"
#include "idl_values.hpp"
#include "message_check.hpp"

namespace avp::dds {

static_assert(avp_msg::PLACE_STATE_OUT_OF_SERVICE == static_cast<int>(PlaceState::kOutOfService));
static_assert(avp_msg::REQUEST_KIND_RETRIEVE == static_cast<int>(RequestKind::kRetrieve));
static_assert(avp_msg::ASSIGNMENT_KIND_REFUSAL == static_cast<int>(AssignmentKind::kRefusal));
static_assert(avp_msg::REFUSAL_REASON_INVALID_REQUEST == static_cast<int>(RefusalReason::kInvalidRequest));
static_assert(avp_msg::MISSION_STATE_FAILED == static_cast<int>(MissionState::kFailed));
static_assert(avp_msg::OBJECT_CLASS_AVP_CAR == static_cast<int>(ObjectClass::kAvpCar));
static_assert(avp_msg::COMMAND_KIND_RETRIEVE == static_cast<int>(CommandKind::kRetrieve));
static_assert(avp_msg::OPERATOR_ACTION_SUMMON == static_cast<int>(OperatorAction::kSummon));
static_assert(avp_msg::HEALTH_FAILED == static_cast<int>(Health::kFailed));

namespace {

MessageCheck& vehicle(MessageCheck& check, const avp_msg::VehicleParams& v) {
  check.positive("vehicle.length", v.length())
      .positive("vehicle.width", v.width())
      .positive("vehicle.wheelbase", v.wheelbase())
      .nonNegative("vehicle.rear_overhang", v.rear_overhang())
      .positive("vehicle.max_steering_angle", v.max_steering_angle())
      .positive("vehicle.max_steering_rate", v.max_steering_rate())
      .positive("vehicle.max_speed", v.max_speed())
      .positive("vehicle.max_reverse_speed", v.max_reverse_speed())
      .positive("vehicle.max_acceleration", v.max_acceleration())
      .positive("vehicle.max_deceleration", v.max_deceleration());
  if (check.ok()) {
    if (auto valid = fromIdl(v).validate(); !valid) check.fail(RejectReason::kInvalidValue, valid.error());
  }
  return check;
}

}  // namespace

// ---------------------------------------------------------------- PlaceStatus
avp_msg::PlaceStatus toIdl(const PlaceStatus& m) {
  avp_msg::PlaceStatus out;
  out.header(header(m.stamp));
  out.place_id(m.place_id);
  out.state(enumCast<avp_msg::PlaceState>(m.state));
  out.car_id(m.car_id);
  out.car_unresponsive(m.car_unresponsive);
  return out;
}

Validated<PlaceStatus> fromIdl(const avp_msg::PlaceStatus& m, const ValidationContext& context) {
  MessageCheck check("PlaceStatus", context);
  check.version(m.header())
      .placeId("place_id", m.place_id(), true)
      .enumeration("state", m.state(), avp_msg::PLACE_STATE_OUT_OF_SERVICE)
      .id("car_id", m.car_id(), false);
  const bool held = m.state() == avp_msg::PLACE_STATE_RESERVED || m.state() == avp_msg::PLACE_STATE_OCCUPIED;
  if (check.ok() && held && m.car_id().empty()) check.fail(RejectReason::kMissingId, "car_id is empty for a held place");
  if (!check.ok()) return std::unexpected(check.rejection());
  return PlaceStatus{m.header().stamp_ns(), m.place_id(), enumCast<PlaceState>(m.state()), m.car_id(),
                     m.car_unresponsive()};
}

// ---------------------------------------------------------------- ParkingRequest
avp_msg::ParkingRequest toIdl(const ParkingRequest& m) {
  avp_msg::ParkingRequest out;
  out.header(header(m.stamp));
  out.car_id(m.car_id);
  out.request_id(m.request_id);
  out.kind(enumCast<avp_msg::RequestKind>(m.kind));
  out.vehicle(toIdl(m.vehicle));
  return out;
}

Validated<ParkingRequest> fromIdl(const avp_msg::ParkingRequest& m, const ValidationContext& context) {
  MessageCheck check("ParkingRequest", context);
  check.version(m.header()).id("car_id", m.car_id()).enumeration("kind", m.kind(), avp_msg::REQUEST_KIND_RETRIEVE);
  if (check.ok() && m.car_id() == kAllCars) check.fail(RejectReason::kInvalidValue, "car_id '*' is reserved");
  vehicle(check, m.vehicle());
  if (!check.ok()) return std::unexpected(check.rejection());
  return ParkingRequest{m.header().stamp_ns(), m.car_id(), m.request_id(), enumCast<RequestKind>(m.kind()),
                        fromIdl(m.vehicle())};
}

// ---------------------------------------------------------------- Assignment
avp_msg::Assignment toIdl(const Assignment& m) {
  avp_msg::Assignment out;
  out.header(header(m.stamp));
  out.car_id(m.car_id);
  out.request_id(m.request_id);
  out.revision(m.revision);
  out.kind(enumCast<avp_msg::AssignmentKind>(m.kind));
  out.place_id(m.place_id);
  out.itinerary().reserve(m.itinerary.size());
  for (const Waypoint& w : m.itinerary) {
    avp_msg::Waypoint wp;
    wp.x(w.pose.x());
    wp.y(w.pose.y());
    wp.heading(w.pose.heading());
    wp.speed_limit(w.speed_limit);
    out.itinerary().push_back(wp);
  }
  out.refusal_reason(enumCast<avp_msg::RefusalReason>(m.refusal_reason));
  out.refusal_text(m.refusal_text);
  return out;
}

Validated<Assignment> fromIdl(const avp_msg::Assignment& m, const ValidationContext& context) {
  MessageCheck check("Assignment", context);
  check.version(m.header())
      .id("car_id", m.car_id())
      .enumeration("kind", m.kind(), avp_msg::ASSIGNMENT_KIND_REFUSAL)
      .placeId("place_id", m.place_id(), m.kind() != avp_msg::ASSIGNMENT_KIND_REFUSAL)
      .size("itinerary", m.itinerary().size(), avp_msg::MAX_WAYPOINTS)
      .enumeration("refusal_reason", m.refusal_reason(), avp_msg::REFUSAL_REASON_INVALID_REQUEST)
      .text("refusal_text", m.refusal_text());
  if (check.ok() && m.revision() == 0) check.fail(RejectReason::kInvalidValue, "revision is 0, revisions start at 1");
  for (std::size_t i = 0; i < m.itinerary().size() && check.ok(); ++i) {
    const auto& w = m.itinerary()[i];
    const FieldName field("itinerary", i);
    check.finite(field.then("x"), w.x()).finite(field.then("y"), w.y()).finite(field.then("heading"), w.heading());
    check.positive(field.then("speed_limit"), w.speed_limit()).inMap(field, w.x(), w.y());
  }
  if (!check.ok()) return std::unexpected(check.rejection());
  Assignment out{m.header().stamp_ns(), m.car_id(), m.request_id(), m.revision(), enumCast<AssignmentKind>(m.kind()),
                 m.place_id(), {}, enumCast<RefusalReason>(m.refusal_reason()), m.refusal_text()};
  out.itinerary.reserve(m.itinerary().size());
  for (const auto& w : m.itinerary()) out.itinerary.push_back({Pose2(w.x(), w.y(), w.heading()), w.speed_limit()});
  return out;
}

// ---------------------------------------------------------------- CarStatus
avp_msg::CarStatus toIdl(const CarStatus& m) {
  avp_msg::CarStatus out;
  out.header(header(m.stamp));
  out.car_id(m.car_id);
  out.state(toIdl(m.state));
  out.covariance(toIdl(m.covariance));
  out.mission(enumCast<avp_msg::MissionState>(m.mission));
  out.place_id(m.place_id);
  out.reason(m.reason);
  out.trajectory().reserve(m.trajectory.size());
  for (const TimedState& s : m.trajectory) out.trajectory().push_back(toIdl(s));
  return out;
}

Validated<CarStatus> fromIdl(const avp_msg::CarStatus& m, const ValidationContext& context) {
  MessageCheck check("CarStatus", context);
  check.version(m.header())
      .id("car_id", m.car_id())
      .timedState("state", m.state())
      .covariance("covariance", m.covariance())
      .enumeration("mission", m.mission(), avp_msg::MISSION_STATE_FAILED)
      .placeId("place_id", m.place_id(), false)
      .text("reason", m.reason())
      .size("trajectory", m.trajectory().size(), avp_msg::MAX_TRAJECTORY_STATES);
  for (std::size_t i = 0; i < m.trajectory().size() && check.ok(); ++i) {
    check.timedState(FieldName("trajectory", i), m.trajectory()[i]);
  }
  if (!check.ok()) return std::unexpected(check.rejection());
  CarStatus out{m.header().stamp_ns(), m.car_id(), fromIdl(m.state()), fromIdl(m.covariance()),
                enumCast<MissionState>(m.mission()), m.place_id(), m.reason(), {}};
  out.trajectory.reserve(m.trajectory().size());
  for (const auto& s : m.trajectory()) out.trajectory.push_back(fromIdl(s));
  return out;
}

// ---------------------------------------------------------------- LocalisationFix
avp_msg::LocalisationFix toIdl(const LocalisationFix& m) {
  avp_msg::LocalisationFix out;
  out.header(header(m.stamp));
  out.car_id(m.car_id);
  out.measured_ns(m.measured);
  out.pose(toIdl(m.pose));
  out.covariance(toIdl(m.covariance));
  out.source(m.source);
  return out;
}

Validated<LocalisationFix> fromIdl(const avp_msg::LocalisationFix& m, const ValidationContext& context) {
  MessageCheck check("LocalisationFix", context);
  check.version(m.header())
      .id("car_id", m.car_id())
      .pose("pose", m.pose())
      .covariance("covariance", m.covariance())
      .id("source", m.source(), false);
  if (!check.ok()) return std::unexpected(check.rejection());
  return LocalisationFix{m.header().stamp_ns(), m.car_id(), m.measured_ns(), fromIdl(m.pose()),
                         fromIdl(m.covariance()), m.source()};
}

// ---------------------------------------------------------------- MovingObjects
avp_msg::MovingObjects toIdl(const MovingObjects& m) {
  avp_msg::MovingObjects out;
  out.header(header(m.stamp));
  out.objects().reserve(m.objects.size());
  for (const MovingObject& o : m.objects) {
    avp_msg::MovingObject mo;
    mo.track_id(o.track_id);
    mo.object_class(enumCast<avp_msg::ObjectClass>(o.object_class));
    mo.car_id(o.car_id);
    mo.pose(toIdl(o.pose));
    mo.velocity(toIdl(o.velocity));
    mo.covariance(toIdl(o.covariance));
    for (const PredictedSample& p : o.prediction) {
      avp_msg::PredictedSample ps;
      ps.stamp_ns(p.stamp);
      ps.position(toIdl(p.position));
      ps.spread(p.spread);
      mo.prediction().push_back(ps);
    }
    for (const auto& [goal, probability] : o.goals) {
      avp_msg::GoalProbability g;
      g.goal_id(goal);
      g.probability(probability);
      mo.goals().push_back(g);
    }
    out.objects().push_back(std::move(mo));
  }
  return out;
}

Validated<MovingObjects> fromIdl(const avp_msg::MovingObjects& m, const ValidationContext& context) {
  MessageCheck check("MovingObjects", context);
  check.version(m.header()).size("objects", m.objects().size(), avp_msg::MAX_MOVING_OBJECTS);
  for (std::size_t i = 0; i < m.objects().size() && check.ok(); ++i) {
    const auto& o = m.objects()[i];
    const FieldName f("objects", i);
    check.enumeration(f.then("object_class"), o.object_class(), avp_msg::OBJECT_CLASS_AVP_CAR)
        .id(f.then("car_id"), o.car_id(), o.object_class() == avp_msg::OBJECT_CLASS_AVP_CAR)
        .pose(f.then("pose"), o.pose())
        .finite(f.then("velocity").then("x"), o.velocity().x())
        .finite(f.then("velocity").then("y"), o.velocity().y())
        .covariance(f.then("covariance"), o.covariance())
        .size(f.then("prediction"), o.prediction().size(), avp_msg::MAX_PREDICTION_SAMPLES)
        .size(f.then("goals"), o.goals().size(), avp_msg::MAX_GOALS);
    for (std::size_t k = 0; k < o.prediction().size() && check.ok(); ++k) {
      const auto& p = o.prediction()[k];
      // Predictions may run past the walls of the premises; only finiteness.
      check.finite(f.then("prediction", k).then("position").then("x"), p.position().x())
          .finite(f.then("prediction", k).then("position").then("y"), p.position().y())
          .nonNegative(f.then("prediction", k).then("spread"), p.spread());
    }
    for (std::size_t k = 0; k < o.goals().size() && check.ok(); ++k) {
      check.id(f.then("goals", k).then("goal_id"), o.goals()[k].goal_id())
          .probability(f.then("goals", k).then("probability"), o.goals()[k].probability());
    }
  }
  if (!check.ok()) return std::unexpected(check.rejection());
  MovingObjects out{m.header().stamp_ns(), {}};
  out.objects.reserve(m.objects().size());
  for (const auto& o : m.objects()) {
    MovingObject mo{o.track_id(), enumCast<ObjectClass>(o.object_class()), o.car_id(), fromIdl(o.pose()),
                    fromIdl(o.velocity()), fromIdl(o.covariance()), {}, {}};
    for (const auto& p : o.prediction()) mo.prediction.push_back({p.stamp_ns(), fromIdl(p.position()), p.spread()});
    for (const auto& g : o.goals()) mo.goals.emplace_back(g.goal_id(), g.probability());
    out.objects.push_back(std::move(mo));
  }
  return out;
}

// ---------------------------------------------------------------- CarCommand
avp_msg::CarCommand toIdl(const CarCommand& m) {
  avp_msg::CarCommand out;
  out.header(header(m.stamp));
  out.car_id(m.car_id);
  out.command_id(m.command_id);
  out.kind(enumCast<avp_msg::CommandKind>(m.kind));
  out.reason(m.reason);
  return out;
}

Validated<CarCommand> fromIdl(const avp_msg::CarCommand& m, const ValidationContext& context) {
  MessageCheck check("CarCommand", context);
  check.version(m.header())
      .id("car_id", m.car_id())
      .enumeration("kind", m.kind(), avp_msg::COMMAND_KIND_RETRIEVE)
      .text("reason", m.reason());
  if (!check.ok()) return std::unexpected(check.rejection());
  return CarCommand{m.header().stamp_ns(), m.car_id(), m.command_id(), enumCast<CommandKind>(m.kind()), m.reason()};
}

// ---------------------------------------------------------------- OperatorRequest
avp_msg::OperatorRequest toIdl(const OperatorRequest& m) {
  avp_msg::OperatorRequest out;
  out.header(header(m.stamp));
  out.operator_id(m.operator_id);
  out.request_id(m.request_id);
  out.action(enumCast<avp_msg::OperatorAction>(m.action));
  out.place_id(m.place_id);
  out.car_id(m.car_id);
  out.reason(m.reason);
  return out;
}

Validated<OperatorRequest> fromIdl(const avp_msg::OperatorRequest& m, const ValidationContext& context) {
  MessageCheck check("OperatorRequest", context);
  const bool about_place = m.action() == avp_msg::OPERATOR_ACTION_PLACE_OUT_OF_SERVICE ||
                           m.action() == avp_msg::OPERATOR_ACTION_PLACE_IN_SERVICE;
  check.version(m.header())
      .id("operator_id", m.operator_id())
      .enumeration("action", m.action(), avp_msg::OPERATOR_ACTION_SUMMON)
      .placeId("place_id", m.place_id(), about_place)
      .id("car_id", m.car_id(), m.action() == avp_msg::OPERATOR_ACTION_SUMMON)
      .text("reason", m.reason());
  if (!check.ok()) return std::unexpected(check.rejection());
  return OperatorRequest{m.header().stamp_ns(), m.operator_id(), m.request_id(), enumCast<OperatorAction>(m.action()),
                         m.place_id(), m.car_id(), m.reason()};
}

// ---------------------------------------------------------------- Diagnostics
avp_msg::Diagnostics toIdl(const Diagnostics& m) {
  avp_msg::Diagnostics out;
  out.header(header(m.stamp));
  out.process_id(m.process_id);
  out.health(enumCast<avp_msg::HealthLevel>(m.health));
  out.detail(m.detail);
  for (const auto& [name, value] : m.counters) {
    avp_msg::Counter c;
    c.name(name);
    c.value(value);
    out.counters().push_back(c);
  }
  return out;
}

Validated<Diagnostics> fromIdl(const avp_msg::Diagnostics& m, const ValidationContext& context) {
  MessageCheck check("Diagnostics", context);
  check.version(m.header())
      .id("process_id", m.process_id())
      .enumeration("health", m.health(), avp_msg::HEALTH_FAILED)
      .text("detail", m.detail())
      .size("counters", m.counters().size(), avp_msg::MAX_COUNTERS);
  for (std::size_t i = 0; i < m.counters().size() && check.ok(); ++i) {
    check.id(FieldName("counters", i).then("name"), m.counters()[i].name());
  }
  if (!check.ok()) return std::unexpected(check.rejection());
  Diagnostics out{m.header().stamp_ns(), m.process_id(), enumCast<Health>(m.health()), m.detail(), {}};
  for (const auto& c : m.counters()) out.counters[c.name()] = c.value();
  return out;
}

}  // namespace avp::dds
