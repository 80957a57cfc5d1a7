#include "avp/car/ics_checker.hpp"

#include <algorithm>
#include <cmath>

namespace avp::car {

IcsChecker::IcsChecker(const VehicleModel& model, const FutureModel& future, IcsConfig config)
    : model_(model), future_(future), config_(config) {}

bool IcsChecker::brake(const VehicleState& start, double t, double steering_rate, Trajectory* out, bool check) const {
  const VehicleParams& p = model_.params();
  const double decel = p.max_deceleration;
  VehicleState s = start;
  // Midpoint steps on arcs: the speed falls linearly, the steering moves at
  // its rate within its bound; a step ends early where the car stops.
  while (s.speed != 0.0) {
    const double stop_in = std::abs(s.speed) / decel;
    const double h = std::min(config_.step_s, stop_in);
    const double v_end = h >= stop_in ? 0.0 : s.speed - std::copysign(decel * h, s.speed);
    const double xi_end = std::clamp(s.steering + steering_rate * h, -p.max_steering_angle, p.max_steering_angle);
    const double v_mid = 0.5 * (s.speed + v_end), xi_mid = 0.5 * (s.steering + xi_end);
    const double dtheta = v_mid * std::tan(xi_mid) / p.wheelbase * h;
    const double theta_mid = s.heading + 0.5 * dtheta;
    if (out) out->push_back({t, s, {-std::copysign(decel, s.speed), steering_rate}});
    s.x += v_mid * h * std::cos(theta_mid);
    s.y += v_mid * h * std::sin(theta_mid);
    s.heading += dtheta;
    s.speed = v_end;
    s.steering = xi_end;
    t += h;
    if (check && future_.collides(s.pose(), t, s.speed)) return false;
  }
  if (check && t > horizon_end_) return false;  // it cannot stop within the horizon
  if (check && future_.collidesStanding(s.pose(), t, horizon_end_)) return false;
  if (out) {
    out->push_back({t, s, {0.0, 0.0}});
    if (horizon_end_ > t) out->push_back({horizon_end_, s, {0.0, 0.0}});
  }
  return true;
}

std::optional<Trajectory> IcsChecker::escape(const VehicleState& state, double t) const {
  ++checks_;
  if (future_.collides(state.pose(), t, state.speed)) return std::nullopt;
  const double gamma = model_.params().max_steering_rate;
  Trajectory out;
  for (const double rate : {0.0, gamma, -gamma}) {
    if (brake(state, t, rate, &out)) return out;
    out.clear();
  }
  return std::nullopt;
}

Trajectory IcsChecker::brakeStraight(const VehicleState& state, double t) const {
  Trajectory out;
  brake(state, t, 0.0, &out, false);
  return out;
}

bool IcsChecker::isIcs(const VehicleState& state, double t) const {
  ++checks_;
  if (future_.collides(state.pose(), t, state.speed)) return true;
  const double gamma = model_.params().max_steering_rate;
  for (const double rate : {0.0, gamma, -gamma}) {
    if (brake(state, t, rate, nullptr)) return false;
  }
  return true;
}

}  // namespace avp::car
