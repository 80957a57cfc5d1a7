#include "avp/car/trajectory_tracker.hpp"

#include <algorithm>
#include <cmath>

namespace avp::car {

TrajectoryTracker::TrajectoryTracker(const VehicleModel& model, TrajectoryTrackerConfig config)
    : model_(model), config_(config) {}

VehicleControl TrajectoryTracker::command(const Trajectory& plan, const VehicleState& actual, double t) const {
  const VehicleParams& p = model_.params();
  if (plan.empty()) return model_.clamp({-std::copysign(p.max_deceleration, actual.speed), 0.0}, actual.speed);
  const VehicleState ref = stateAt(plan, t, model_);
  // The control that holds from now on: a sample due within a microsecond
  // counts as now. Sample times are sums of steps (9.900000000000002 for
  // 9.9); taken strictly, a command due on the step would get the sample
  // before it for the whole command period, and where the plan swings the
  // steering from one bound to the other the car would lag behind for
  // seconds (the feedback has nothing left at the bound), off the path that
  // was checked. Pinned by
  // TrajectoryTracker.ASampleDueNowGivesTheControlFromNow.
  const double now = t + 1e-6;
  auto it = std::upper_bound(plan.begin(), plan.end(), now, [](double v, const TimedState& s) { return v < s.t; });
  const VehicleControl feedforward = it == plan.begin() || it == plan.end() ? VehicleControl{} : (it - 1)->control;
  // The reference in the car's frame.
  const double c = std::cos(actual.heading), s = std::sin(actual.heading);
  const double dx = ref.x - actual.x, dy = ref.y - actual.y;
  const double along = c * dx + s * dy, lateral = -s * dx + c * dy;
  const double heading_error = std::remainder(ref.heading - actual.heading, 2.0 * M_PI);
  const double direction = ref.speed < -1e-3 ? -1.0 : 1.0;
  double a = feedforward.acceleration + config_.speed_gain * (ref.speed - actual.speed) + config_.along_gain * along;
  // A plan that stands still is held with the brakes.
  if (std::abs(ref.speed) < 1e-3 && std::abs(feedforward.acceleration) < 1e-9) {
    a = -std::copysign(std::min(p.max_deceleration, config_.speed_gain * std::abs(actual.speed) / 0.1), actual.speed);
  }
  const double steer_target =
      // Forward or in reverse, steering toward a side moves the rear axle
      // toward it (in reverse by turning the heading away); the heading itself
      // turns the other way in reverse.
      std::clamp(ref.steering + config_.lateral_gain * lateral + direction * config_.heading_gain * heading_error,
                 -p.max_steering_angle, p.max_steering_angle);
  const double gamma = feedforward.steering_rate + config_.steering_gain * (steer_target - actual.steering);
  return model_.clamp({a, std::clamp(gamma, -p.max_steering_rate, p.max_steering_rate)}, actual.speed);
}

}  // namespace avp::car
