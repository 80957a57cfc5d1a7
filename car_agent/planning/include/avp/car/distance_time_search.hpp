#pragma once

#include <array>
#include <optional>
#include <vector>

namespace avp::car {

// Where along a path, and when, the car may be (docs/design.md, Lane
// planner): station j (j * ds metres along the path) at time k * dt from
// the plan's start is blocked when the car there then would touch something
// that moves; stations from `static_limit` on are blocked for good (a wall,
// a parked car); each station has its speed limit.
class DistanceTimeMap {
 public:
  DistanceTimeMap(std::size_t times, std::size_t stations, double dt_s, double ds_m);

  std::size_t times() const { return times_; }
  std::size_t stations() const { return stations_; }
  double dt() const { return dt_; }
  double ds() const { return ds_; }

  void block(std::size_t k, std::size_t j) { blocked_[k * stations_ + j] = 1; }
  bool blocked(std::size_t k, std::size_t j) const { return j >= static_limit_ || blocked_[k * stations_ + j] != 0; }
  // Stations from j on can never be driven into.
  void blockFrom(std::size_t j) { static_limit_ = std::min(static_limit_, j); }
  std::size_t staticLimit() const { return static_limit_; }
  double& speedLimit(std::size_t j) { return speed_limit_[j]; }
  double speedLimit(std::size_t j) const { return speed_limit_[j]; }

 private:
  std::size_t times_, stations_;
  double dt_, ds_;
  std::vector<unsigned char> blocked_;
  std::vector<double> speed_limit_;
  std::size_t static_limit_;
};

struct DistanceTimeSearchConfig {
  // Accelerations tried at each step, within the car's bounds (m/s^2).
  std::array<double, 6> accelerations{-2.0, -1.0, -0.5, 0.0, 0.5, 1.0};
  double max_jerk = 5.0;         // m/s^3: |a change| per step at most this x dt
  double speed_bin_mps = 0.1;    // states of one step closer than a station and this are one
  double stop_deceleration = 1.0;  // m/s^2: how a stop is approached (comfort)
  // Cost per second: the square of the speed short of the station's limit,
  // of the acceleration, of the jerk; being within `clearance_m` of a
  // blocked station ahead, per metre inside it squared; and per metre of
  // progress at the end (a reward: negative cost).
  double speed_weight = 1.0;
  double acceleration_weight = 0.3;
  double jerk_weight = 0.02;
  double clearance_weight = 3.0;
  double clearance_m = 1.5;
  double progress_weight = 4.0;
};

// A speed profile along a path: s (m along it) and v at every step.
struct SpeedProfile {
  struct Sample {
    double t = 0.0;  // s from the plan's start
    double s = 0.0;
    double v = 0.0;
    double a = 0.0;  // from this sample to the next
  };
  std::vector<Sample> samples;
  double cost = 0.0;
  // Where and when it stands: its progress waits for something (a yield).
  bool yields = false;
  // It spans the whole map's time; false: every state died at a later step,
  // and this is the best of the last step that had any.
  bool complete = true;

  double sAt(double t) const;
  double vAt(double t) const;
  double aAt(double t) const;  // 0 once it stands
  double endS() const { return samples.empty() ? 0.0 : samples.back().s; }
};

// The least-cost speed profile through `map` by dynamic programming over
// (step, station, speed), from speed v0 and acceleration a0 (clamped to the
// car's bounds; 0 at rest) at s = 0: each step's acceleration is one of the
// config's, within the jerk bound; a step may not pass through a station
// blocked at its start or end, nor end beyond `stop_s` (when given), nor
// exceed the limit of the station it ends at or the speed from which the car
// stops before `stop_s` at `stop_deceleration` — unless it brakes as hard as
// the jerk bound allows. Nothing when no state survives the first step; a
// profile cut short (SpeedProfile::complete) when none survives a later one.
// The same inputs give the same profile. Pinned by the DistanceTimeSearch
// tests (yield and pass by hand).
std::optional<SpeedProfile> searchSpeedProfile(const DistanceTimeMap& map, double v0, double a0,
                                               std::optional<double> stop_s,
                                               const DistanceTimeSearchConfig& config = {},
                                               double max_acceleration = 1.0, double max_deceleration = 2.0);

}  // namespace avp::car
