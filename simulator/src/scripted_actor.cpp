#include "avp/sim/scripted_actor.hpp"

#include <algorithm>
#include <cmath>

namespace avp::sim {

ScriptedActor::ScriptedActor(std::string id, Kind kind, std::vector<Waypoint> waypoints, double length, double width,
                             double radius)
    : id_(std::move(id)), kind_(kind), waypoints_(std::move(waypoints)), length_(length), width_(width),
      radius_(radius) {}

std::size_t ScriptedActor::segmentAt(TimeNs t) const {
  // Index i with waypoints_[i].t <= t < waypoints_[i + 1].t, clamped.
  const auto it = std::upper_bound(waypoints_.begin(), waypoints_.end(), t,
                                   [](TimeNs value, const Waypoint& w) { return value < w.t; });
  const std::size_t after = static_cast<std::size_t>(it - waypoints_.begin());
  return after == 0 ? 0 : std::min(after - 1, waypoints_.size() - 1);
}

Pose2 ScriptedActor::poseAt(TimeNs t) const {
  const std::size_t i = segmentAt(t);
  if (i + 1 >= waypoints_.size() || t <= waypoints_.front().t) {
    const Waypoint& w = t <= waypoints_.front().t ? waypoints_.front() : waypoints_.back();
    double heading = w.heading.value_or(0.0);
    if (!w.heading && waypoints_.size() > 1) {
      const std::size_t k = (&w == &waypoints_.front()) ? 0 : waypoints_.size() - 2;
      const Vec2 d = waypoints_[k + 1].position - waypoints_[k].position;
      heading = std::atan2(d.y(), d.x());
    }
    return {w.position, heading};
  }
  const Waypoint& a = waypoints_[i];
  const Waypoint& b = waypoints_[i + 1];
  const double s = static_cast<double>(t - a.t) / static_cast<double>(b.t - a.t);
  const Vec2 d = b.position - a.position;
  double heading = std::atan2(d.y(), d.x());
  if (a.heading && b.heading) heading = *a.heading + s * normalizeAngle(*b.heading - *a.heading);
  else if (a.heading) heading = *a.heading;
  return {a.position + s * d, heading};
}

Vec2 ScriptedActor::velocityAt(TimeNs t) const {
  const std::size_t i = segmentAt(t);
  if (i + 1 >= waypoints_.size() || t < waypoints_.front().t) return Vec2::Zero();
  const Waypoint& a = waypoints_[i];
  const Waypoint& b = waypoints_[i + 1];
  return (b.position - a.position) / toSeconds(b.t - a.t);
}

OrientedBox ScriptedActor::footprintAt(TimeNs t) const { return {poseAt(t), length_, width_}; }

}  // namespace avp::sim
