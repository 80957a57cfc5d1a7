#include "avp/car/premises_obstacles.hpp"

namespace avp::car {

std::vector<Polygon> premisesObstacles(const Premises& premises) {
  std::vector<Polygon> out;
  for (const Wall& wall : premises.walls) {
    for (const OrientedBox& segment : wall.segments()) out.push_back(segment.toPolygon());
  }
  for (const Obstacle& obstacle : premises.obstacles) out.push_back(obstacle.shape);
  return out;
}

}  // namespace avp::car
