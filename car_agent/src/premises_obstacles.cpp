#include "avp/car/premises_obstacles.hpp"

#include <cmath>

namespace avp::car {

std::vector<Polygon> premisesObstacles(const Premises& premises, double footpath_edge_m, double cell_m) {
  std::vector<Polygon> out;
  for (const Wall& wall : premises.walls) {
    for (const OrientedBox& segment : wall.segments()) out.push_back(segment.toPolygon());
  }
  for (const Obstacle& obstacle : premises.obstacles) out.push_back(obstacle.shape);
  // A square's corners are half its diagonal from its centre.
  const double keep_off = footpath_edge_m + 0.5 * std::sqrt(2.0) * cell_m;
  const double h = 0.5 * cell_m;
  for (const WalkableArea& walk : premises.walkable) {
    const Eigen::AlignedBox2d box = walk.area.boundingBox();
    for (double y = box.min().y() + h; y < box.max().y(); y += cell_m) {
      for (double x = box.min().x() + h; x < box.max().x(); x += cell_m) {
        const Vec2 c(x, y);
        if (!walk.area.contains(c) || walk.area.boundaryDistanceTo(c) < keep_off) continue;
        out.emplace_back(std::vector<Vec2>{{x - h, y - h}, {x + h, y - h}, {x + h, y + h}, {x - h, y + h}});
      }
    }
  }
  return out;
}

}  // namespace avp::car
