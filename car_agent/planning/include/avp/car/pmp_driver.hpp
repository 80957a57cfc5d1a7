#pragma once

#include <cstddef>
#include <functional>
#include <optional>

#include "avp/car/lane_planner.hpp"
#include "avp/car/partial_motion_planner.hpp"
#include "avp/car/trajectory_tracker.hpp"

namespace avp::car {

// How a geometric path becomes the trajectory the car will drive
// (PmpDriver::commitPath): the vehicle model from the car's state, steered
// by pure pursuit along each stretch of one direction, the speed eased to
// the path's speed and down to a stop at each stretch's end.
struct PathFollowingConfig {
  double step_s = 0.05;         // of the rollout
  double lookahead_m = 1.5;     // pure pursuit's target ahead along the stretch
  double min_lookahead_m = 0.5; // the circle through the target no tighter than this far
  double projection_window_m = 3.0;  // the car's projection on the stretch moves on at most this far a step
  double steering_gain = 4.0;   // 1/s: steering rate toward the pursuit's steering angle
  double speed_gain = 2.0;      // 1/s: acceleration toward the target speed
  double deceleration_share = 0.5;  // of |a_min|: the stop at each stretch's end
  double end_tolerance_m = 0.05;  // a stretch ends this near its end...
  double end_speed = 0.05;        // ...and slower than this (m/s)
  // Off from rest the wheels are turned first, as a driver does (moving off
  // straight into a full-lock arc, the car lags outside it for good): while
  // slower than this, within the stretch's first metres, and the steering
  // this far from the pursuit's.
  double steer_first_speed = 0.02;
  double steer_first_within_m = 0.3;
  double steer_first_gap_rad = 0.05;
  int max_steps = 4000;  // per stretch
};

// How the driver drives the lane planner's candidates (PmpDriver::cycleOnLane).
struct LaneDrivingConfig {
  LanePlannerConfig planner{};
  // Candidates driven by the model and checked per cycle, best first.
  std::size_t max_rollouts = 3;
  // A candidate is taken when its committed part (free, ending ICS-free)
  // lasts this long, or all of it; else the one whose part lasts longest.
  double min_commit_s = 1.0;
  // 1/s: the rollout's speed is the profile's plus this times how far the
  // car is behind the profile's distance.
  double position_gain = 1.0;
  // With no candidate taken, the control planner (PartialMotionPlanner)
  // plans toward the reference this far ahead (or its stop).
  double fallback_lookahead_m = 8.0;
  // ...its rear axle within the drivable width less the car's half width
  // of the lane's middle, and no less than this.
  double fallback_min_half_width_m = 0.5;
  // At rest, its best candidate getting no farther than this in the whole
  // horizon (and no stop that near): wedged; the control planner first.
  double wedged_within_m = 0.1;
  // A candidate's profile at rest within this of its stop is driven on to
  // the stop at this speed, the rollout braking to end on it.
  double stop_snap_m = 0.75;
  double stop_creep_mps = 0.3;
};

// The PMP cycle around the planner (docs/design.md, PMP driver): the car always
// follows a committed trajectory — a partial motion and its braking escape.
// Every cycle re-checks it against the new model of the future, plans from
// the state it will be in one cycle ahead, and commits the new partial
// motion when it gets closer to the goal than what is committed; when a
// cycle finds nothing better it keeps the committed trajectory, which ends
// in its escape. When the new predictions condemn what is committed, the car
// brakes along the first free escape from where it is (or straight, if none
// is free: the predictions were wrong).
class PmpDriver {
 public:
  PmpDriver(const VehicleModel& model, const FutureModel& future, PmpConfig config = {},
            TrajectoryTrackerConfig tracker = {}, PathFollowingConfig path = {}, LaneDrivingConfig lane = {});

  // One planning cycle at time t (the car's state measured now), by the
  // control planner toward `goal` (off the lanes).
  void cycle(const VehicleState& actual, double t, const PlanGoal& goal);
  // One planning cycle along `reference` (from about `from_s`, to `stop`
  // when given) by the lane planner: the same re-check of what is
  // committed, the same partial commitment ending in an escape.
  void cycleOnLane(const VehicleState& actual, double t, const ReferencePath& reference, double from_s,
                   std::optional<LaneStop> stop);
  // Follows a geometric path (a parking manoeuvre: parking_manoeuvre.hpp)
  // driven at `speed` from now, as the planner would a tree of one branch:
  // every cycle commits the longest prefix of what is left of it that is
  // free and ends in an ICS-free state, followed by that state's escape.
  // A path with cusps (reverse stretches) is driven stretch by stretch,
  // stopping at each cusp, only if `reverse_allowed`: into a place the car
  // goes forward (its tracking errors in reverse are larger, and parked cars
  // are near), out of one it reverses.
  // False: its first cycle found no such prefix (the caller plans instead).
  bool commitPath(const std::vector<Pose2>& path, double speed, const VehicleState& actual, double t,
                  bool reverse_allowed = false);
  bool followingPath() const { return following_path_; }
  // What the last commitPath (or the re-check of the path it follows) found:
  // how far along the path its samples were free, what stopped them, and
  // whether a prefix had an escape. For the logs: why a car stands.
  struct PathCheck {
    enum class Stop { kNone, kHorizon, kStatic, kMoving, kReverse };  // kReverse: a cusp where none is allowed
    std::size_t samples = 0;  // from now to the path's end
    std::size_t free = 0;     // of them, free before the first that is not (or the horizon)
    Stop stopped_by = Stop::kNone;
    bool committed = false;   // a prefix with an escape was found
    double length_m = 0.0;    // of the geometric path
  };
  const PathCheck& lastPathCheck() const { return last_check_; }
  // Commits the first free escape from `actual` (or plain braking): a stop.
  void brake(const VehicleState& actual, double t);

  // The command for now, from the committed trajectory.
  VehicleControl command(const VehicleState& actual, double t) const;

  const Trajectory& committed() const { return committed_; }
  PartialMotionPlanner& planner() { return planner_; }
  LanePlanner& lanePlanner() { return lane_; }
  const PartialMotionPlanner& planner() const { return planner_; }

  struct Stats {
    long cycles = 0;
    long lane_cycles = 0;     // of them, along a lane (the rest by the control planner)
    long lane_fallbacks = 0;  // lane cycles whose plan came from the control planner
    long replaced = 0;     // cycles whose plan was committed
    long kept = 0;         // cycles that kept what was committed
    long emergencies = 0;  // committed trajectories condemned by new predictions
    long off_track = 0;    // the car so far from what was committed that it was started again from where it is
    long nodes = 0;
    std::vector<double> cycle_s;  // wall time per cycle
  };
  const Stats& stats() const { return stats_; }

 private:
  bool stillFree(double from) const;
  // What is committed before `from`, then `tail`; its partial motion ends at `partial_end`.
  void commitFrom(double from, Trajectory tail, double partial_end);
  // Each cycle's start: what is committed is still free and the car on it, or it brakes.
  void recheck(const VehicleState& actual, double t);
  // The path being followed, committed on as far as it is free (false: none is).
  bool followPath(double t);
  void planOnLane(double t0, const ReferencePath& reference, double from_s, std::optional<LaneStop> stop);
  // A candidate as the car would drive it from `from` at t0, until `until`.
  Trajectory rollOut(const LaneCandidate& candidate, const VehicleState& from, double t0, double until) const;
  // What a stretch's driver asks for at a time and arc: a speed (a
  // magnitude) and the acceleration it is changing at (fed forward).
  struct SpeedTarget {
    double speed;
    double acceleration;
    bool feeds_forward = false;  // the braking to a stretch's end is fed forward too
  };
  // The model driven along one stretch of `points` (direction +1 forward,
  // -1 reverse) by pure pursuit at speed(time, arc along it),
  // braking to stop at its end when `stop_at_end`, until `until`; its
  // samples appended to `out`, `s` and `time` left where it ends.
  void driveStretch(const std::vector<Vec2>& points, double direction, bool stop_at_end,
                    const std::function<SpeedTarget(double, double)>& speed, VehicleState& s, double& time, double until,
                    Trajectory& out) const;
  // A body corner, or the heading, farther from where the committed
  // trajectory puts it at t than the tracker's off-track bounds.
  bool offTrack(const VehicleState& actual, double t) const;
  // The escape from `actual` (the first free braking trajectory), or plain
  // braking when there is none or the ICS check is off.
  Trajectory brakeFrom(const VehicleState& actual, double t) const;

  const VehicleModel& model_;
  const FutureModel& future_;
  PartialMotionPlanner planner_;
  LanePlanner lane_;
  LaneDrivingConfig lane_config_;
  TrajectoryTracker tracker_;
  PathFollowingConfig path_config_;
  Trajectory committed_;
  double partial_end_ = 0.0;
  bool following_path_ = false;
  Trajectory path_;  // the geometric path being followed, as a trajectory
  // `from_the_car`: path_ starts at the car's measured state (a new path).
  bool commitPathPrefix(double t0, bool from_the_car = false);
  Stats stats_;
  PathCheck last_check_;
};

}  // namespace avp::car
