#pragma once

#include <vector>

#include "avp/geometry/pose2.hpp"

namespace avp::car {

// The geometric manoeuvre into a place (docs/design.md, Navigator): where
// to stand in the aisle to start it, and the shortest Reeds-Shepp path
// (OMPL's state space, forward and reverse, turning radius `radius`) from
// there to the final pose, sampled every `spacing` m with the heading of
// the car.
struct ParkingManoeuvre {
  Pose2 start;              // rear axle, in the aisle
  std::vector<Pose2> path;  // from start to the final pose, inclusive
  double length = 0.0;      // m
};

// Forward into a place whose final rear-axle pose is `final_pose`, turning
// into it from an aisle driven in the direction `aisle_heading` (rad): one
// quarter circle of `radius` preceded by `straight_m` of straight line.
ParkingManoeuvre forwardIntoPlace(const Pose2& final_pose, double aisle_heading, double radius, double straight_m = 2.0,
                                  double spacing = 0.5);

// The shortest Reeds-Shepp path between two poses (reverse where shorter),
// sampled every `spacing` m.
ParkingManoeuvre reedsShepp(const Pose2& from, const Pose2& to, double radius, double spacing = 0.5);

// The length of the polyline through `path`'s positions.
double pathLength(const std::vector<Pose2>& path);

// The shortest forward-only (Dubins) path between two poses, sampled every
// `spacing` m.
ParkingManoeuvre dubins(const Pose2& from, const Pose2& to, double radius, double spacing = 0.5);

}  // namespace avp::car
