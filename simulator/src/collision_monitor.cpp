#include "avp/sim/collision_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace avp::sim {

double distanceToBox(const OrientedBox& box, const Vec2& p) {
  const Vec2 local = box.pose().inverseTransformPoint(p);
  const double dx = std::max(0.0, std::abs(local.x()) - 0.5 * box.length());
  const double dy = std::max(0.0, std::abs(local.y()) - 0.5 * box.width());
  return std::hypot(dx, dy);
}

double CollisionMonitor::minPedestrianDistanceOverall() const {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& [pair, d] : min_distance_) best = std::min(best, d);
  return best;
}

std::vector<Collision> CollisionMonitor::check(TimeNs now, const Scene& scene) {
  std::set<std::pair<std::string, std::string>> contacts;
  std::vector<Collision> started;
  const auto contact = [&](const SceneBox& car, const std::string& other, ShapeKind kind, const Vec2& where,
                           const Vec2& other_velocity) {
    const auto key = std::pair{car.id, other};
    if (!contacts.insert(key).second) return;
    if (in_contact_.contains(key)) return;  // the same contact as before
    Collision c{now, car.id, other, kind, where, (car.velocity - other_velocity).norm(),
                car.velocity.norm() < kRestSpeed};
    started.push_back(c);
    collisions_.push_back(c);
  };
  for (const SceneBox& car : scene.boxes) {
    if (car.kind != ShapeKind::kAvpCar) continue;
    const Polygon footprint = car.box.toPolygon();
    const Eigen::AlignedBox2d bounds = footprint.boundingBox();
    const double reach = kDistanceRecorded + 0.5 * std::hypot(car.box.length(), car.box.width());
    for (const SceneCircle& ped : scene.circles) {
      if ((ped.centre - car.box.pose().translation()).squaredNorm() > reach * reach) continue;
      const double d = std::max(0.0, distanceToBox(car.box, ped.centre) - ped.radius);
      auto [it, fresh] = min_distance_.emplace(std::pair{car.id, ped.id}, d);
      if (!fresh) it->second = std::min(it->second, d);
      if (d <= 0.0) contact(car, ped.id, ShapeKind::kPedestrian, ped.centre, ped.velocity);
    }
    for (const SceneBox& other : scene.boxes) {
      if (&other == &car) continue;
      // Two AVP cars touching is one collision, reported for each of them.
      if (car.box.intersects(other.box)) {
        contact(car, other.id, other.kind, 0.5 * (car.box.pose().translation() + other.box.pose().translation()),
                other.velocity);
      }
    }
    for (const StaticShape& s : scene.statics) {
      if (!bounds.intersects(s.polygon.boundingBox())) continue;
      if (footprint.intersects(s.polygon)) {
        contact(car, s.id, s.kind, s.polygon.boundingBox().center(), Vec2::Zero());
      }
    }
  }
  in_contact_ = std::move(contacts);
  return started;
}

}  // namespace avp::sim

namespace avp::sim {

CollisionEvent toEvent(const Collision& c) {
  return {c.onset, c.car_id, c.other_id, std::string(toString(c.other_kind)), c.position, c.relative_speed, c.passive};
}

}  // namespace avp::sim
