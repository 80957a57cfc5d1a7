#pragma once

// Worlds for the planning tests: boxes and walkers, as the planner's model of
// the future sees them and as the simulator's collision monitor judges them.

#include <random>
#include <string>
#include <vector>

#include "avp/car/future_model.hpp"
#include "avp/car/trajectory.hpp"
#include "avp/sim/collision_monitor.hpp"

namespace avp::car::test {

// A walker on a straight line at constant velocity (its future is exact).
struct Walker {
  std::string id;
  Vec2 start;
  Vec2 velocity;
  double radius = 0.25;
  Vec2 at(double t) const { return start + t * velocity; }
};

struct PlanningWorld {
  Eigen::AlignedBox2d bounds;
  std::vector<OrientedBox> boxes;
  std::vector<Walker> walkers;

  std::vector<Polygon> polygons() const;
  // The model of the future with exact predictions of the walkers over
  // [0, horizon], sampled every 0.5 s.
  FutureModel future(const VehicleParams& car, double margin, double horizon) const;
  // Collisions of the car following `trajectory` (re-simulated by the
  // vehicle model at 1 ms from its first state and its controls) with the
  // boxes, the walkers and the bounds, as sim::CollisionMonitor sees them.
  int collisions(const Trajectory& trajectory, const VehicleModel& model, double until) const;

  // A walled rectangle with random boxes and walkers crossing it.
  static PlanningWorld random(std::mt19937_64& rng);
};

}  // namespace avp::car::test
