#pragma once

#include <functional>
#include <vector>

#include "avp/car/bayesian_occupancy_filter.hpp"
#include "avp/car/bof_outputs.hpp"
#include "avp/car/predicted_obstacle.hpp"
#include "avp/car/wavelet_occupancy_grid.hpp"
#include "avp/protocol/messages.hpp"

namespace avp::car {

struct PerceptionConfig {
  WogConfig wog;
  BofConfig bof;
  // Static obstacles for the planner: map cells of at least this log-odds
  // (1.0: p = 0.73), pooled into blocks of `point_cells` cells a side,
  // within `window_m` of the car.
  double occupied_log_odds = 1.0;
  int point_cells = 2;
  double window_m = 12.0;
  // The BOF's moving cells, extrapolated at their velocity this long.
  double moving_horizon_s = 3.0;
  double moving_spread_rate = 0.3;  // m/s
  // What counts as moving in the BOF (bof_outputs.hpp): stricter than its
  // defaults, a false mover makes the car brake for nothing.
  double moving_min_occupancy = 0.85;
  double moving_min_confidence = 0.6;
  double moving_min_speed = 0.5;
  // A laser hit this near a person the car park tracks is not marked in
  // the WOG (the BOF has it): a person who stands by the car and walks off
  // leaves cells there that the laser, blind behind its mount, never
  // clears, and the car stands in collision with its own model. Pinned by
  // FutureSources.APersonTheCarParkTracksLeavesNothingInTheWog.
  double wog_person_clearance_m = 0.6;
};

// What the car's own laser says of the world (docs/design.md, Bayesian
// Occupancy Filter and Wavelet Occupancy Grid): the wavelet occupancy grid
// holds what stands still (the planner's static obstacles besides the
// map's), the Bayesian occupancy filter around the car holds what moves
// (short-horizon predictions), and is also told of the car park's tracked
// objects.
class CarPerception {
 public:
  explicit CarPerception(PerceptionConfig config = {});

  // A scan in world coordinates, at time t (s); `people`: where the car
  // park's tracked pedestrians are (not marked in the WOG).
  void onScan(const LaserObservation& scan, double t, const std::vector<Vec2>& people = {});
  void onTrackedObject(const MovingObject& object);

  // Occupied points near `car`, each with `pointRadius()`, except those for
  // which `excluded` says true (other cars and tracked movers: they are
  // moving obstacles of their own).
  std::vector<Vec2> occupiedPoints(const Pose2& car, const std::function<bool(const Vec2&)>& excluded) const;
  double pointRadius() const;
  // The BOF's confidently moving cells, as predicted obstacles from time t,
  // but those `excluded` (e.g. hugging the map's walls, where a wall being
  // uncovered as the car drives by looks like motion).
  std::vector<PredictedObstacle> movingObstacles(double t, const std::function<bool(const Vec2&)>& excluded) const;

  const WaveletOccupancyGrid& wog() const { return wog_; }
  const BayesianOccupancyFilter& bof() const { return bof_; }
  std::uint64_t scans() const { return scans_; }

 private:
  PerceptionConfig config_;
  WaveletOccupancyGrid wog_;
  BayesianOccupancyFilter bof_;
  double last_scan_t_ = -1.0;
  std::uint64_t scans_ = 0;
};

}  // namespace avp::car
