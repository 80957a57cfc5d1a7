#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "avp/protocol/messages.hpp"
#include "avp/sim/scene.hpp"

namespace avp::sim {

// One collision of an AVP car, counted once at its onset.
struct Collision {
  TimeNs onset = 0;
  std::string car_id;
  std::string other_id;
  ShapeKind other_kind = ShapeKind::kObstacle;
  Vec2 position = Vec2::Zero();
  double relative_speed = 0.0;  // m/s at the onset
  bool passive = false;         // the AVP car was at rest: the other one hit it
};

// The safety referee: at every step, every AVP car's exact footprint against
// pedestrians (circles), other cars, parked cars, obstacles and walls. A
// contact that lasts over many steps is one collision. It also keeps each AVP
// car's minimum distance to every pedestrian.
class CollisionMonitor {
 public:
  // A car slower than this is at rest (a passive collision).
  static constexpr double kRestSpeed = 0.05;  // m/s
  // Car-pedestrian distances are recorded when below this (farther ones do
  // not matter for safety, and skipping them keeps the check cheap).
  static constexpr double kDistanceRecorded = 15.0;  // m

  // Checks the scene at time `now`; returns the collisions that start now.
  std::vector<Collision> check(TimeNs now, const Scene& scene);

  const std::vector<Collision>& collisions() const { return collisions_; }
  // Min over time of the distance between car and pedestrian footprints (0 on
  // contact), for the pairs that came closer than kDistanceRecorded.
  const std::map<std::pair<std::string, std::string>, double>& minPedestrianDistance() const {
    return min_distance_;
  }
  double minPedestrianDistanceOverall() const;

 private:
  std::vector<Collision> collisions_;
  std::set<std::pair<std::string, std::string>> in_contact_;
  std::map<std::pair<std::string, std::string>, double> min_distance_;
};

// Distance from a point to a box (0 inside).
double distanceToBox(const OrientedBox& box, const Vec2& p);

}  // namespace avp::sim

namespace avp::sim {

// The protocol's form of a collision (sim/collision).
CollisionEvent toEvent(const Collision& collision);

}  // namespace avp::sim
