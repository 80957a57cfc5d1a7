#pragma once

// A snapshot of every shape in the world at one instant: what the sensors
// see and what the collision monitor checks. Built once per step.

#include <string>
#include <vector>

#include "avp/geometry/oriented_box.hpp"
#include "avp/premises/premises.hpp"

namespace avp::sim {

enum class ShapeKind { kAvpCar, kCar, kParkedCar, kPedestrian, kObstacle, kWall };

std::string_view toString(ShapeKind kind);

struct SceneSegment {
  Vec2 a;
  Vec2 b;
  int owner;  // index into Scene::statics
};

struct StaticShape {
  std::string id;
  ShapeKind kind;  // kObstacle, kWall or kParkedCar
  Polygon polygon;
};

struct SceneBox {
  std::string id;
  ShapeKind kind;  // kAvpCar or kCar
  OrientedBox box;
  Vec2 velocity;
};

struct SceneCircle {
  std::string id;
  Vec2 centre;
  double radius;
  Vec2 velocity;
};

struct Scene {
  std::vector<StaticShape> statics;     // walls, obstacles, parked cars: fixed for a run
  std::vector<SceneSegment> segments;   // their edges
  std::vector<SceneBox> boxes;          // moving cars
  std::vector<SceneCircle> circles;     // pedestrians

  // The static part from the premises and the parked cars' footprints.
  void setStatic(const Premises& premises, const std::vector<OrientedBox>& parked_cars,
                 const std::vector<std::string>& parked_ids);
  void clearDynamic();
};

}  // namespace avp::sim
