#include "avp/car/zone_stop.hpp"

#include <algorithm>
#include <cmath>

namespace avp::car {

PlanGoal zoneStop(const Zone& zone, double arrival_heading, const VehicleParams& params, double margin_m) {
  const Vec2 centre = zone.area.pose().translation();
  PlanGoal goal;
  goal.pose = params.rearAxleFor(Pose2(centre.x(), centre.y(), arrival_heading));
  goal.heading_matters = true;
  goal.tolerance_rad = 0.2;
  // The middle is off the centre by at most the rear axle's error plus the
  // chord a heading error swings it through: tolerance_m + 2 c sin(tol / 2).
  const double room = 0.5 * std::min(zone.area.length(), zone.area.width()) - margin_m;
  const double swing = 2.0 * params.centreAhead() * std::sin(0.5 * goal.tolerance_rad);
  goal.tolerance_m = std::clamp(room - swing, 0.1, 0.8);
  return goal;
}

bool middleInZone(const Zone& zone, const Pose2& rear_axle, const VehicleParams& params, double margin_m) {
  return zone.area.shrunk(margin_m).contains(params.centreOf(rear_axle).translation());
}

namespace {

template <class Point, class PoseOf>
std::vector<Point> dropInside(std::vector<Point> itinerary, const Zone& zone, PoseOf pose) {
  while (itinerary.size() > 1 && zone.area.contains(pose(itinerary.back()).translation())) itinerary.pop_back();
  return itinerary;
}

}  // namespace

std::vector<Pose2> itineraryIntoZone(std::vector<Pose2> itinerary, const Zone& zone) {
  return dropInside(std::move(itinerary), zone, [](const Pose2& p) { return p; });
}

std::vector<LaneWaypoint> itineraryIntoZone(std::vector<LaneWaypoint> itinerary, const Zone& zone) {
  return dropInside(std::move(itinerary), zone, [](const LaneWaypoint& w) { return w.pose; });
}

}  // namespace avp::car
