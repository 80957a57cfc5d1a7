#include "avp/sim/sim_car.hpp"

#include <cmath>

namespace avp::sim {

SimCar::SimCar(std::string id, const VehicleParams& params, const VehicleState& initial, TimeNs watchdog_timeout)
    : id_(std::move(id)), model_(params), state_(initial), watchdog_timeout_(watchdog_timeout) {}

Vec2 SimCar::velocity() const { return state_.speed * Vec2(std::cos(state_.heading), std::sin(state_.heading)); }

void SimCar::command(const VehicleControl& control, TimeNs now) {
  control_ = control;
  last_command_ = now;
}

bool SimCar::watchdogBraking(TimeNs now) const {
  return last_command_ < 0 || now - last_command_ > watchdog_timeout_;
}

void SimCar::step(TimeNs now, double dt) {
  if (watchdogBraking(now)) {
    state_ = model_.brake(state_, 0.0, dt);
  } else {
    state_ = model_.propagate(state_, control_, dt);
  }
}

}  // namespace avp::sim
