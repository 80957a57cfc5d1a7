#include "avp/car/place_manoeuvres.hpp"

#include <cmath>
#include <limits>

namespace avp::car {
namespace {

// The direction along the aisle (the place's sideways axis) closest to `heading`.
Vec2 alongAisle(const Place& place, double heading) {
  const Vec2 left(-std::sin(place.pose.heading()), std::cos(place.pose.heading()));
  return left.dot(Vec2(std::cos(heading), std::sin(heading))) >= 0.0 ? left : Vec2(-left);
}

// The least clearance along `path`.
double roomAlong(const std::vector<Pose2>& path, const ClearanceAt& clearance) {
  double least = std::numeric_limits<double>::infinity();
  for (const Pose2& p : path) least = std::min(least, clearance(p));
  return least;
}

// The path with the most room along it, if it keeps at least `min_room`.
struct Best {
  double room = 0.0;
  std::optional<PlaceEntry> entry;
  void consider(const ParkingManoeuvre& m, double radius, const PlanGoal& goal, const ClearanceAt& clearance,
                double min_room, bool reverse_in = false) {
    const double least = roomAlong(m.path, clearance);
    if (least > min_room && least > room) {
      room = least;
      entry = PlaceEntry{
          .final_goal = goal, .manoeuvre = m, .turning_radius = radius, .room = least, .reverse_in = reverse_in};
    }
  }
};

// Where the car stops in `place`, facing into it or (tail first) out of it.
// The car's middle on the place's centre would bring its cover (0.58 m past
// the bumper) beyond the place's far end: the middle stops 0.35 m short of
// the centre, within the 0.4 m that counts as parked. That leaves the cover
// 0.07 m from a wall behind the place, which the laser's points of the wall
// bring under the least room a manoeuvre keeps (the quarter circle then
// parks the car, with less). Tail first, the middle stops 0.5 m short of
// the centre (the cover 0.19 m from that wall): that entry must keep the
// room, and at 0.35 m it would barely (0.043 m). Pinned by
// PlaceEntry.BacksIntoAPlaceNoForwardSwingReachesWithRoom.
PlanGoal stopIn(const Place& place, const VehicleParams& params, bool tail_first) {
  PlanGoal goal;
  const Pose2 facing = tail_first ? place.pose * Pose2(0.0, 0.0, M_PI) : place.pose;
  goal.pose = params.rearAxleFor(facing) * Pose2(tail_first ? 0.5 : -0.35, 0.0, 0.0);
  goal.heading_matters = true;
  goal.tolerance_m = 0.4;
  goal.tolerance_rad = 0.2;
  return goal;
}

}  // namespace

PlaceEntry planPlaceEntry(const Place& place, double aisle_heading, const VehicleParams& params,
                          const ClearanceAt& clearance, double min_room) {
  const PlanGoal goal = stopIn(place, params, false);
  const Vec2 u = alongAisle(place, aisle_heading);
  const double heading = std::atan2(u.y(), u.x());
  Best best;
  // Approach poses 4.7 to 6.7 m out from the place's entrance (in a 6.5 m
  // aisle: over its far side) and 4 to 5.5 m before the place.
  for (double out : {6.7, 6.2, 5.7, 5.2, 4.7}) {
    for (double back : {4.0, 4.5, 5.0, 5.5}) {
      for (double k : {1.02, 1.2}) {
        const Vec2 at = (place.pose * Pose2(-(0.5 * place.length + out), 0.0, 0.0)).translation() - back * u;
        const double radius = k * params.minTurningRadius();
        best.consider(reedsShepp(Pose2(at.x(), at.y(), heading), goal.pose, radius, 0.25), radius, goal, clearance,
                      min_room);
      }
    }
  }
  if (best.entry) return *best.entry;
  // None keeps the least room: the quarter circle forward, where it is free
  // at all (a stop 0.07 m from the wall behind the place, once the laser's
  // points of it are in, is under that room, and the car parks that way).
  const double quarter_radius = 1.25 * params.minTurningRadius();
  const ParkingManoeuvre quarter = forwardIntoPlace(goal.pose, heading, quarter_radius, 6.0);
  const PlaceEntry fallback{goal, quarter, quarter_radius, roomAlong(quarter.path, clearance)};
  if (fallback.room > 0.0) return fallback;
  // Where even that would hit, tail first: past the place, in the aisle's
  // middle to over its near side (the far side is where a place across
  // would be taken), heading on. The widest turn of equal room: in reverse
  // the steering's lag swings the tail wide of a tight turn. (Only after
  // the quarter circle: tail first takes the car past the place, among the
  // people walking to the doors of the cars parked beyond it, and it waits
  // for them there far longer than the quarter circle takes to park.)
  const PlanGoal tail_first = stopIn(place, params, true);
  for (double out : {3.2, 2.7, 3.7, 2.2}) {
    for (double ahead : {3.0, 4.0, 5.0, 6.0}) {
      for (double k : {1.4, 1.2, 1.02}) {
        const Vec2 at = (place.pose * Pose2(-(0.5 * place.length + out), 0.0, 0.0)).translation() + ahead * u;
        const double radius = k * params.minTurningRadius();
        best.consider(reedsShepp(Pose2(at.x(), at.y(), heading), tail_first.pose, radius, 0.25), radius, tail_first,
                      clearance, min_room, true);
      }
    }
  }
  return best.entry ? *best.entry : fallback;
}

std::optional<PlaceEntry> planPlaceExit(const Place& place, const Pose2& parked, double leave_heading,
                                        const VehicleParams& params, const ClearanceAt& clearance, double min_room) {
  const Vec2 u = alongAisle(place, leave_heading);
  const double heading = std::atan2(u.y(), u.x());
  // Out of the place along the car's own axis: in reverse for a car that
  // went in forward. A car that stands close beside something leaves
  // straight, as a driver does, before it turns: turning at once swings its
  // end into what it stands beside.
  const double outward = std::cos(parked.heading() - place.pose.heading()) > 0.0 ? -1.0 : 1.0;
  // Ends in the aisle, facing the way to leave.
  std::vector<PlanGoal> ends;
  for (double out : {2.5, 3.0, 3.5, 4.0}) {
    for (double ahead : {1.0, 2.0, 3.0, 4.0}) {
      const Vec2 at = (place.pose * Pose2(-(0.5 * place.length + out), 0.0, 0.0)).translation() + ahead * u;
      PlanGoal goal;
      goal.pose = Pose2(at.x(), at.y(), heading);
      goal.heading_matters = true;
      goal.tolerance_m = 0.5;
      goal.tolerance_rad = 0.3;
      ends.push_back(goal);
    }
  }
  Best best;
  for (double straight : {0.0, 1.0, 2.0, 3.0, 4.0, 5.0}) {
    std::vector<Pose2> first{parked};
    for (double d = 0.25; d < straight + 1e-9; d += 0.25) first.push_back(parked * Pose2(outward * d, 0.0, 0.0));
    for (const PlanGoal& goal : ends) {
      for (double k : {1.02, 1.2}) {
        const double radius = k * params.minTurningRadius();
        ParkingManoeuvre m = reedsShepp(first.back(), goal.pose, radius, 0.25);
        m.path.insert(m.path.begin(), first.begin(), first.end() - 1);
        m.start = parked;
        m.length += straight;
        best.consider(m, radius, goal, clearance, min_room);
      }
    }
  }
  return best.entry;
}

}  // namespace avp::car
