#pragma once

#include <vector>

#include "avp/car/bayesian_occupancy_filter.hpp"
#include "avp/geometry/oriented_box.hpp"

namespace avp::car {

// Danger (docs/design.md, Bayesian Occupancy Filter): per cell, the
// probability that its mass, moving at its velocity relative to the car,
// enters the car's footprint within the horizon, summed over the velocity
// distribution; and the earliest such entry (time to collision).
struct DangerMap {
  std::vector<double> probability;  // per cell, row-major like the grid
  std::vector<double> time_to_collision;  // s; infinity where none
  double max_probability = 0.0;
};

// `footprint` and `velocity` are the car's, in the world frame. Velocity
// slices holding less than `min_mass` are skipped (they cannot add up to
// anything that matters).
DangerMap dangerMap(const BayesianOccupancyFilter& bof, const OrientedBox& footprint, const Vec2& velocity,
                    double horizon_s, double min_mass = 1e-4);

// The highest speed from which the car can still stop, at `deceleration`,
// before reaching any cell whose danger exceeds `threshold`; `max_speed`
// when there is none.
double safeSpeed(const BayesianOccupancyFilter& bof, const DangerMap& danger, const OrientedBox& footprint,
                 double deceleration, double max_speed, double threshold = 0.3, double margin_m = 0.5);

// Cells that are confidently occupied and confidently moving, for the
// planner's short-horizon predictions: positions extrapolated at that velocity.
struct MovingObstacle {
  Vec2 position;
  Vec2 velocity;
  double occupancy;
  double velocity_confidence;  // P(V = mode | occupied)
  Vec2 positionAt(double t) const { return position + t * velocity; }
};

std::vector<MovingObstacle> movingObstacles(const BayesianOccupancyFilter& bof, double min_occupancy = 0.6,
                                            double min_velocity_confidence = 0.4, double min_speed = 0.2);

// A velocity-bearing observation (the server's tracked moving object): the
// cells within 3 sigma of `position` are weighted by how well their position
// and each velocity slice agree with it; others learn nothing.
struct TrackedObservation {
  Vec2 position;
  Vec2 velocity;
  double position_sigma = 0.3;  // m
  double velocity_sigma = 0.3;  // m/s
  double existence = 0.9;       // probability that the track is a real object
};

void updateTracked(BayesianOccupancyFilter& bof, const TrackedObservation& observation);

}  // namespace avp::car
