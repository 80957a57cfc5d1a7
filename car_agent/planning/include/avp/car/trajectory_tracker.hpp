#pragma once

#include "avp/car/trajectory.hpp"

namespace avp::car {

struct TrajectoryTrackerConfig {
  double speed_gain = 1.5;     // 1/s: acceleration per m/s of speed error
  double along_gain = 0.8;     // 1/s^2: acceleration per m behind the reference
  double lateral_gain = 0.6;   // rad per m of lateral error
  double heading_gain = 1.2;   // rad per rad of heading error
  double steering_gain = 4.0;  // 1/s: steering rate per rad of steering error
  // A corner of the body farther than this from where the committed
  // trajectory puts it (or the heading farther than off_track_rad): the car
  // is off it, what was checked is not what is driven, and the driver
  // starts again from the car's real state.
  double off_track_m = 0.5;
  double off_track_rad = 0.3;
};

// Turns a planned trajectory into vehicle commands: the plan's own control
// (feedforward) plus feedback on where the car is against where the plan
// says it should be at this time — along-track and speed error into the
// acceleration, lateral and heading error into the steering (the heading
// term mirrored when reversing).
class TrajectoryTracker {
 public:
  TrajectoryTracker(const VehicleModel& model, TrajectoryTrackerConfig config = {});

  VehicleControl command(const Trajectory& plan, const VehicleState& actual, double t) const;
  const TrajectoryTrackerConfig& config() const { return config_; }

 private:
  const VehicleModel& model_;
  TrajectoryTrackerConfig config_;
};

}  // namespace avp::car
