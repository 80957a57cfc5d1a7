#include "avp/sim/scene.hpp"

namespace avp::sim {

std::string_view toString(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::kAvpCar: return "car";
    case ShapeKind::kCar: return "car";
    case ShapeKind::kParkedCar: return "parked_car";
    case ShapeKind::kPedestrian: return "pedestrian";
    case ShapeKind::kObstacle: return "obstacle";
    case ShapeKind::kWall: return "wall";
  }
  return "unknown";
}

void Scene::setStatic(const Premises& premises, const std::vector<OrientedBox>& parked_cars,
                      const std::vector<std::string>& parked_ids) {
  statics.clear();
  segments.clear();
  const auto add = [&](std::string id, ShapeKind kind, Polygon polygon) {
    const int owner = static_cast<int>(statics.size());
    const auto& v = polygon.vertices();
    for (std::size_t i = 0; i < v.size(); ++i) segments.push_back({v[i], v[(i + 1) % v.size()], owner});
    statics.push_back({std::move(id), kind, std::move(polygon)});
  };
  for (const Wall& wall : premises.walls) {
    for (const OrientedBox& segment : wall.segments()) add(wall.id, ShapeKind::kWall, segment.toPolygon());
  }
  for (const Obstacle& o : premises.obstacles) add(o.id, ShapeKind::kObstacle, o.shape);
  for (std::size_t i = 0; i < parked_cars.size(); ++i) {
    add(parked_ids[i], ShapeKind::kParkedCar, parked_cars[i].toPolygon());
  }
}

void Scene::clearDynamic() {
  boxes.clear();
  circles.clear();
}

}  // namespace avp::sim
