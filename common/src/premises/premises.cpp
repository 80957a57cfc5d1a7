#include "avp/premises/premises.hpp"

#include <algorithm>
#include <cmath>

namespace avp {

std::vector<OrientedBox> Wall::segments() const {
  std::vector<OrientedBox> out;
  const auto& p = line.points();
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    const Vec2 d = p[i + 1] - p[i];
    const Vec2 mid = 0.5 * (p[i] + p[i + 1]);
    // Extended by half the thickness at both ends so that corners close.
    out.emplace_back(Pose2(mid, std::atan2(d.y(), d.x())), d.norm() + thickness, thickness);
  }
  return out;
}

std::vector<Polygon> Premises::solids() const {
  std::vector<Polygon> out;
  for (const Wall& wall : walls) {
    for (const OrientedBox& segment : wall.segments()) out.push_back(segment.toPolygon());
  }
  for (const Obstacle& obstacle : obstacles) out.push_back(obstacle.shape);
  return out;
}

const Place* Premises::findPlace(std::string_view place_id) const {
  const auto it = std::find_if(places.begin(), places.end(), [&](const Place& p) { return p.id == place_id; });
  return it == places.end() ? nullptr : &*it;
}

std::string_view toString(PlaceKind kind) {
  switch (kind) {
    case PlaceKind::kStandard: return "standard";
    case PlaceKind::kWide: return "wide";
    case PlaceKind::kAccessible: return "accessible";
    case PlaceKind::kEv: return "ev";
  }
  return "unknown";
}

std::string_view toString(ObstacleKind kind) {
  switch (kind) {
    case ObstacleKind::kPillar: return "pillar";
    case ObstacleKind::kKerb: return "kerb";
    case ObstacleKind::kFixture: return "fixture";
  }
  return "unknown";
}

std::string_view toString(ExitKind kind) {
  switch (kind) {
    case ExitKind::kDoor: return "door";
    case ExitKind::kLift: return "lift";
    case ExitKind::kStairs: return "stairs";
  }
  return "unknown";
}

}  // namespace avp
