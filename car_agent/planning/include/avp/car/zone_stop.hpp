#pragma once

#include <vector>

#include "avp/car/partial_motion_planner.hpp"
#include "avp/car/reference_path.hpp"
#include "avp/premises/premises.hpp"

namespace avp::car {

// Where a car stops in a zone (the pick-up): its middle on the zone's centre,
// facing `arrival_heading`, with tolerances tight enough that every pose the
// goal accepts has its middle at least `margin_m` inside the zone. The world
// judges the car by its true middle and the car knows only its estimate: the
// margin is what the localisation may be off by.
PlanGoal zoneStop(const Zone& zone, double arrival_heading, const VehicleParams& params, double margin_m);

// The car whose rear axle is at `rear_axle` has its middle `margin_m` or more
// inside the zone.
bool middleInZone(const Zone& zone, const Pose2& rear_axle, const VehicleParams& params, double margin_m);

// The itinerary into the zone, its points inside the zone dropped: the stop
// (appended by the follower) ends it instead of the lane node, which may lie
// past it.
std::vector<Pose2> itineraryIntoZone(std::vector<Pose2> itinerary, const Zone& zone);
std::vector<LaneWaypoint> itineraryIntoZone(std::vector<LaneWaypoint> itinerary, const Zone& zone);

}  // namespace avp::car
