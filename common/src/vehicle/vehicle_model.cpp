#include "avp/vehicle/vehicle_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace avp {

bool VehicleState::isFinite() const {
  return std::isfinite(x) && std::isfinite(y) && std::isfinite(heading) && std::isfinite(speed) &&
         std::isfinite(steering);
}

VehicleModel::VehicleModel(const VehicleParams& params) : params_(params) {}

VehicleControl VehicleModel::clamp(const VehicleControl& control, double speed) const {
  // Brakes act in either direction of travel: |a| up to |a_min| against the
  // motion, up to a_max along it. From standstill any push is acceleration.
  const bool reversing = speed < 0.0 || (speed == 0.0 && control.acceleration < 0.0);
  const double lo = reversing ? -params_.max_acceleration : -params_.max_deceleration;
  const double hi = reversing ? params_.max_deceleration : params_.max_acceleration;
  return {std::clamp(control.acceleration, lo, hi),
          std::clamp(control.steering_rate, -params_.max_steering_rate, params_.max_steering_rate)};
}

VehicleState VehicleModel::stepMidpoint(const VehicleState& state, const VehicleControl& control, double h) const {
  const auto arc = [&](VehicleState s, const VehicleControl& u, double dt) {
    const double v_end = std::clamp(s.speed + u.acceleration * dt, -params_.max_reverse_speed, params_.max_speed);
    const double xi_end =
        std::clamp(s.steering + u.steering_rate * dt, -params_.max_steering_angle, params_.max_steering_angle);
    const double v = 0.5 * (s.speed + v_end), xi = 0.5 * (s.steering + xi_end);
    const double turn = v * std::tan(xi) / params_.wheelbase * dt;
    const double mid = s.heading + 0.5 * turn;
    s.x += v * dt * std::cos(mid);
    s.y += v * dt * std::sin(mid);
    s.heading += turn;
    s.speed = v_end;
    s.steering = xi_end;
    return s;
  };
  VehicleState s = state;
  const VehicleControl u = clamp(control, s.speed);
  // The piece until the speed reaches zero, if braking gets there in this step.
  if (s.speed != 0.0 && u.acceleration * s.speed < 0.0 && std::abs(s.speed) < std::abs(u.acceleration) * h) {
    const double stop = std::abs(s.speed / u.acceleration);
    s = arc(s, u, stop);
    s.speed = 0.0;
    return arc(s, clamp(control, 0.0), h - stop);
  }
  return arc(s, u, h);
}

VehicleState VehicleModel::derivative(const VehicleState& s, const VehicleControl& u) const {
  return {s.speed * std::cos(s.heading), s.speed * std::sin(s.heading),
          s.speed * std::tan(s.steering) / params_.wheelbase, u.acceleration, u.steering_rate};
}

namespace {

VehicleState axpy(const VehicleState& s, double h, const VehicleState& d) {
  return {s.x + h * d.x, s.y + h * d.y, s.heading + h * d.heading, s.speed + h * d.speed,
          s.steering + h * d.steering};
}

// Time until a quantity moving at `rate` from `value` reaches [lo, hi]'s
// bound in that direction; infinity when it never does.
double timeToBound(double value, double rate, double lo, double hi) {
  if (rate > 0.0) return std::max(0.0, (hi - value) / rate);
  if (rate < 0.0) return std::max(0.0, (lo - value) / rate);
  return std::numeric_limits<double>::infinity();
}

}  // namespace

VehicleState VehicleModel::rk4Step(const VehicleState& s, const VehicleControl& u, double h) const {
  const VehicleState k1 = derivative(s, u);
  const VehicleState k2 = derivative(axpy(s, 0.5 * h, k1), u);
  const VehicleState k3 = derivative(axpy(s, 0.5 * h, k2), u);
  const VehicleState k4 = derivative(axpy(s, h, k3), u);
  return {s.x + h / 6.0 * (k1.x + 2.0 * k2.x + 2.0 * k3.x + k4.x),
          s.y + h / 6.0 * (k1.y + 2.0 * k2.y + 2.0 * k3.y + k4.y),
          s.heading + h / 6.0 * (k1.heading + 2.0 * k2.heading + 2.0 * k3.heading + k4.heading),
          s.speed + h / 6.0 * (k1.speed + 2.0 * k2.speed + 2.0 * k3.speed + k4.speed),
          s.steering + h / 6.0 * (k1.steering + 2.0 * k2.steering + 2.0 * k3.steering + k4.steering)};
}

VehicleState VehicleModel::integrateSmooth(VehicleState state, const VehicleControl& control, double duration,
                                           double max_step) const {
  if (duration <= 0.0) return state;
  const int steps = std::max(1, static_cast<int>(std::ceil(duration / max_step - 1e-9)));
  const double h = duration / steps;
  for (int i = 0; i < steps; ++i) state = rk4Step(state, control, h);
  return state;
}

VehicleState VehicleModel::propagate(const VehicleState& start, const VehicleControl& requested, double duration,
                                     double max_step) const {
  const double v_lo = -params_.max_reverse_speed, v_hi = params_.max_speed;
  const double xi_max = params_.max_steering_angle;
  VehicleState s = start;
  s.speed = std::clamp(s.speed, v_lo, v_hi);
  s.steering = std::clamp(s.steering, -xi_max, xi_max);
  double remaining = duration;
  // Events end a piece: speed or steering reaching a bound, and the speed
  // passing zero (where the acceleration bound changes side). Each happens at
  // most once, so there are at most four pieces.
  while (remaining > 0.0) {
    VehicleControl u = clamp(requested, s.speed);
    if ((s.speed >= v_hi && u.acceleration > 0.0) || (s.speed <= v_lo && u.acceleration < 0.0)) u.acceleration = 0.0;
    if ((s.steering >= xi_max && u.steering_rate > 0.0) || (s.steering <= -xi_max && u.steering_rate < 0.0)) {
      u.steering_rate = 0.0;
    }
    const double t_speed = timeToBound(s.speed, u.acceleration, v_lo, v_hi);
    const double t_steer = timeToBound(s.steering, u.steering_rate, -xi_max, xi_max);
    const bool braking = s.speed * u.acceleration < 0.0;
    const double t_zero = braking ? -s.speed / u.acceleration : std::numeric_limits<double>::infinity();
    const double piece = std::min({remaining, t_speed, t_steer, t_zero});
    s = integrateSmooth(s, u, piece, max_step);
    remaining -= piece;
    if (piece == t_speed) s.speed = u.acceleration > 0.0 ? v_hi : v_lo;
    if (piece == t_steer) s.steering = u.steering_rate > 0.0 ? xi_max : -xi_max;
    if (piece == t_zero) s.speed = 0.0;
  }
  s.heading = normalizeAngle(s.heading);
  return s;
}

VehicleState VehicleModel::propagateArc(const VehicleState& s, double duration) const {
  VehicleState out = s;
  const double distance = s.speed * duration;
  const double curvature = std::tan(s.steering) / params_.wheelbase;
  if (std::abs(curvature * distance) < 1e-12) {
    out.x += distance * std::cos(s.heading);
    out.y += distance * std::sin(s.heading);
    return out;
  }
  const double radius = 1.0 / curvature;
  const double end_heading = s.heading + curvature * distance;
  out.x += radius * (std::sin(end_heading) - std::sin(s.heading));
  out.y -= radius * (std::cos(end_heading) - std::cos(s.heading));
  out.heading = normalizeAngle(end_heading);
  return out;
}

double VehicleModel::brakingTime(double speed) const { return std::abs(speed) / params_.max_deceleration; }

double VehicleModel::brakingDistance(double speed) const {
  return speed * speed / (2.0 * params_.max_deceleration);
}

VehicleState VehicleModel::brake(const VehicleState& state, double steering_rate, double duration,
                                 double max_step) const {
  const double stop_time = std::min(duration, brakingTime(state.speed));
  const double decel = state.speed > 0.0 ? -params_.max_deceleration : params_.max_deceleration;
  VehicleState s = propagate(state, {decel, steering_rate}, stop_time, max_step);
  if (stop_time < duration) {
    s.speed = 0.0;  // exactly at rest; rounding must not creep it backwards
    // Standing still: the wheels may still turn, the car does not move.
    s = propagate(s, {0.0, steering_rate}, duration - stop_time, max_step);
  }
  return s;
}

}  // namespace avp
