#pragma once

// Conversions of the small value types shared by several messages. They do
// not validate: the caller's MessageCheck has checked the fields first.

#include "avp/dds/conversion.hpp"

namespace avp::dds {

inline avp_msg::MessageHeader header(TimeNs stamp) {
  avp_msg::MessageHeader h;
  h.protocol_version(avp_msg::AVP_PROTOCOL_VERSION);
  h.stamp_ns(stamp);
  return h;
}

inline avp_msg::Vec2 toIdl(const Vec2& v) {
  avp_msg::Vec2 m;
  m.x(v.x());
  m.y(v.y());
  return m;
}
inline Vec2 fromIdl(const avp_msg::Vec2& m) { return {m.x(), m.y()}; }

inline avp_msg::Pose2 toIdl(const Pose2& p) {
  avp_msg::Pose2 m;
  m.x(p.x());
  m.y(p.y());
  m.heading(p.heading());
  return m;
}
inline Pose2 fromIdl(const avp_msg::Pose2& m) { return {m.x(), m.y(), m.heading()}; }

inline avp_msg::OrientedBox toIdl(const OrientedBox& b) {
  avp_msg::OrientedBox m;
  m.pose(toIdl(b.pose()));
  m.length(b.length());
  m.width(b.width());
  return m;
}
inline OrientedBox fromIdl(const avp_msg::OrientedBox& m) { return {fromIdl(m.pose()), m.length(), m.width()}; }

inline std::array<double, 9> toIdl(const Eigen::Matrix3d& c) {
  std::array<double, 9> out;
  Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(out.data()) = c;
  return out;
}
inline Eigen::Matrix3d fromIdl(const std::array<double, 9>& c) {
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(c.data());
}

inline avp_msg::TimedState toIdl(const TimedState& s) {
  avp_msg::TimedState m;
  m.stamp_ns(s.stamp);
  m.x(s.state.x);
  m.y(s.state.y);
  m.heading(s.state.heading);
  m.speed(s.state.speed);
  m.steering(s.state.steering);
  return m;
}
inline TimedState fromIdl(const avp_msg::TimedState& m) {
  return {m.stamp_ns(), {m.x(), m.y(), m.heading(), m.speed(), m.steering()}};
}

inline avp_msg::VehicleParams toIdl(const VehicleParams& p) {
  avp_msg::VehicleParams m;
  m.length(p.length);
  m.width(p.width);
  m.wheelbase(p.wheelbase);
  m.rear_overhang(p.rear_overhang);
  m.max_steering_angle(p.max_steering_angle);
  m.max_steering_rate(p.max_steering_rate);
  m.max_speed(p.max_speed);
  m.max_reverse_speed(p.max_reverse_speed);
  m.max_acceleration(p.max_acceleration);
  m.max_deceleration(p.max_deceleration);
  return m;
}
inline VehicleParams fromIdl(const avp_msg::VehicleParams& m) {
  return {m.length(),     m.width(),          m.wheelbase(),         m.rear_overhang(),    m.max_steering_angle(),
          m.max_steering_rate(), m.max_speed(), m.max_reverse_speed(), m.max_acceleration(), m.max_deceleration()};
}

// Domain and IDL enumerations list their values in the same order
// (static_asserts in the conversion files keep them so).
template <typename To, typename From>
To enumCast(From value) {
  return static_cast<To>(static_cast<std::uint32_t>(value));
}

}  // namespace avp::dds
