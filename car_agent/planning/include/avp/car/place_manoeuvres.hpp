#pragma once

#include <functional>
#include <optional>

#include "avp/car/parking_manoeuvre.hpp"
#include "avp/car/partial_motion_planner.hpp"
#include "avp/premises/premises.hpp"

namespace avp::car {

// The gap between the car's cover at a pose and what is around it (now).
using ClearanceAt = std::function<double(const Pose2&)>;

// Into a place: where the car stops (the final goal of the planner) and the
// Reeds-Shepp manoeuvre to it from an approach pose in the aisle, chosen
// among a few as the one with the most room along it. Forward in, swinging
// wide over the far side of the aisle from a few metres before the place;
// where none keeps the room, a quarter circle forward if it is free at all;
// where even that would hit (a narrow aisle with the places beside and
// across taken: the least turn sweeps the car's cover over the neighbour's
// corner), in reverse from a few metres past it, as a driver backs into a
// tight place.
struct PlaceEntry {
  PlanGoal final_goal;
  ParkingManoeuvre manoeuvre;
  double turning_radius = 0.0;  // of the manoeuvre (and of its re-plans from where the car is)
  double room = 0.0;            // the least clearance along the manoeuvre, when it was planned
  bool reverse_in = false;      // tail first: the car ends facing the aisle
};

// `aisle_heading`: the direction the car drives along the aisle toward the
// place. `min_room`: the least clearance a manoeuvre must keep to be chosen;
// the quarter circle is returned with less (its `room` says how much) where
// no forward entry keeps it and it is free, or where no tail-first one does
// either.
PlaceEntry planPlaceEntry(const Place& place, double aisle_heading, const VehicleParams& params,
                          const ClearanceAt& clearance, double min_room);

// Out of a place the car stands in (either way round): a Reeds-Shepp path
// (reversing out of a place it entered forward, forward out of one it backed
// into) to a pose in the aisle heading `leave_heading`, the one with the most
// room among a few; nothing when none keeps `min_room`.
std::optional<PlaceEntry> planPlaceExit(const Place& place, const Pose2& parked, double leave_heading,
                                        const VehicleParams& params, const ClearanceAt& clearance, double min_room);

}  // namespace avp::car
