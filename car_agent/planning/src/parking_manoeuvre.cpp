#include "avp/car/parking_manoeuvre.hpp"

#include <cmath>

#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>

namespace avp::car {

namespace ob = ompl::base;

namespace {

// The shortest path of `Space` (an OMPL SE(2) space of paths for a car:
// Reeds-Shepp or Dubins) from `from` to `to`, sampled every `spacing` m.
template <typename Space>
ParkingManoeuvre shortestPath(const Pose2& from, const Pose2& to, double radius, double spacing) {
  auto space = std::make_shared<Space>(radius);
  ob::RealVectorBounds bounds(2);
  bounds.setLow(-1e6);
  bounds.setHigh(1e6);
  space->setBounds(bounds);
  ob::ScopedState<Space> a(space), b(space), at(space);
  a->setXY(from.x(), from.y());
  a->setYaw(from.heading());
  b->setXY(to.x(), to.y());
  b->setYaw(to.heading());
  ParkingManoeuvre out;
  out.start = from;
  out.length = space->distance(a.get(), b.get());
  const int samples = std::max(1, static_cast<int>(std::ceil(out.length / spacing)));
  for (int i = 0; i <= samples; ++i) {
    space->interpolate(a.get(), b.get(), static_cast<double>(i) / samples, at.get());
    out.path.emplace_back(at->getX(), at->getY(), at->getYaw());
  }
  return out;
}

}  // namespace

ParkingManoeuvre reedsShepp(const Pose2& from, const Pose2& to, double radius, double spacing) {
  return shortestPath<ob::ReedsSheppStateSpace>(from, to, radius, spacing);
}

ParkingManoeuvre dubins(const Pose2& from, const Pose2& to, double radius, double spacing) {
  return shortestPath<ob::DubinsStateSpace>(from, to, radius, spacing);
}

ParkingManoeuvre forwardIntoPlace(const Pose2& final_pose, double aisle_heading, double radius, double straight_m,
                                  double spacing) {
  // The quarter circle ends at the final pose; it starts `radius` back along
  // the place's axis and `radius` sideways, toward where the car comes from.
  const Vec2 into(std::cos(final_pose.heading()), std::sin(final_pose.heading()));
  const Vec2 along(std::cos(aisle_heading), std::sin(aisle_heading));
  const Vec2 arc_start = final_pose.translation() - radius * into - radius * along;
  const Vec2 begin = arc_start - straight_m * along;
  return reedsShepp(Pose2(begin.x(), begin.y(), aisle_heading), final_pose, radius, spacing);
}

double pathLength(const std::vector<Pose2>& path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i].translation() - path[i - 1].translation()).norm();
  return length;
}

}  // namespace avp::car
