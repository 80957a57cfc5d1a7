#pragma once

#include <functional>
#include <optional>

#include "avp/car/parking_manoeuvre.hpp"
#include "avp/car/partial_motion_planner.hpp"
#include "avp/premises/premises.hpp"

namespace avp::car {

// The gap between the car's cover at a pose and what is around it (now).
using ClearanceAt = std::function<double(const Pose2&)>;

// Into a place, forward: where the car stops (the final goal of the
// planner) and the Reeds-Shepp manoeuvre to it from an approach pose in the
// aisle, chosen among a few (swinging wide over the far side of the aisle,
// a few metres before the place) as the one with the most room along it.
struct PlaceEntry {
  PlanGoal final_goal;
  ParkingManoeuvre manoeuvre;
  double turning_radius = 0.0;  // of the manoeuvre (and of its re-plans from where the car is)
  double room = 0.0;            // the least clearance along the manoeuvre, when it was planned
};

// `aisle_heading`: the direction the car drives along the aisle toward the
// place. `min_room`: the least clearance a manoeuvre must keep to be chosen;
// when none does, a quarter circle into the place is returned.
PlaceEntry planPlaceEntry(const Place& place, double aisle_heading, const VehicleParams& params,
                          const ClearanceAt& clearance, double min_room);

// Out of a place the car stands in (forward in): a Reeds-Shepp path (it
// reverses out) to a pose in the aisle heading `leave_heading`, the one with
// the most room among a few; nothing when none keeps `min_room`.
std::optional<PlaceEntry> planPlaceExit(const Place& place, const Pose2& parked, double leave_heading,
                                        const VehicleParams& params, const ClearanceAt& clearance, double min_room);

}  // namespace avp::car
