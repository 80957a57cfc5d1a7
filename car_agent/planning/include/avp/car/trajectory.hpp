#pragma once

#include <vector>

#include "avp/vehicle/vehicle_model.hpp"

namespace avp::car {

// A state at an absolute time and the control applied from then until the
// next sample.
struct TimedState {
  double t = 0.0;  // s
  VehicleState state;
  VehicleControl control;
};

// A motion as time-ordered samples; between two samples the car follows
// the first one's control.
using Trajectory = std::vector<TimedState>;

// The state at time t, by the model from the sample before it (the first
// sample before the start, the last one standing after the end).
VehicleState stateAt(const Trajectory& trajectory, double t, const VehicleModel& model);

}  // namespace avp::car
