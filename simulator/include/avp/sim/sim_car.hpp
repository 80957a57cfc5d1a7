#pragma once

#include <string>

#include "avp/time/clock.hpp"
#include "avp/vehicle/vehicle_model.hpp"

namespace avp::sim {

// An AVP car of the world: the car-like model driven by the last command its
// agent sent. A command older than the watchdog timeout makes the car brake
// to a stop, as a real vehicle's watchdog would.
class SimCar {
 public:
  SimCar(std::string id, const VehicleParams& params, const VehicleState& initial, TimeNs watchdog_timeout);

  const std::string& id() const { return id_; }
  const VehicleState& state() const { return state_; }
  const VehicleModel& model() const { return model_; }
  OrientedBox footprint() const { return model_.params().footprint(state_.pose()); }
  Vec2 velocity() const;

  // Takes the command at time `now` (it is applied from the next step on).
  void command(const VehicleControl& control, TimeNs now);
  // Advances by `dt` seconds at time `now` (the start of the step).
  void step(TimeNs now, double dt);
  bool watchdogBraking(TimeNs now) const;
  TimeNs lastCommandTime() const { return last_command_; }

 private:
  std::string id_;
  VehicleModel model_;
  VehicleState state_;
  TimeNs watchdog_timeout_;
  VehicleControl control_{};
  TimeNs last_command_ = -1;  // none yet
};

}  // namespace avp::sim
