#include "avp/car/trajectory.hpp"

#include <algorithm>

namespace avp::car {

VehicleState stateAt(const Trajectory& trajectory, double t, const VehicleModel& model) {
  if (trajectory.empty()) return {};
  if (t <= trajectory.front().t) return trajectory.front().state;
  auto it = std::upper_bound(trajectory.begin(), trajectory.end(), t,
                             [](double v, const TimedState& s) { return v < s.t; });
  const TimedState& from = *(it - 1);
  if (it == trajectory.end()) {
    VehicleState s = from.state;  // after the end: standing where it ended
    s.speed = 0.0;
    return s;
  }
  return model.propagate(from.state, from.control, t - from.t, 0.02);
}

}  // namespace avp::car
