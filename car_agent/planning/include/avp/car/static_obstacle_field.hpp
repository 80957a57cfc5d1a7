#pragma once

#include <vector>

#include <Eigen/Geometry>

#include "avp/geometry/polygon.hpp"

namespace avp::car {

// The distance to the nearest static obstacle, sampled on a fine grid: what
// makes a collision check of the car a handful of lookups. Built once from
// polygons (walls, pillars, parked cars); everything outside `bounds` is an
// obstacle. Distances are conservative: the rasterisation and the lookup
// each lose at most half a cell diagonal, and `clearance` subtracts both.
class StaticObstacleField {
 public:
  StaticObstacleField() = default;
  StaticObstacleField(const Eigen::AlignedBox2d& bounds, const std::vector<Polygon>& obstacles,
                      double resolution = 0.05);

  // A lower bound of the distance from `p` to every obstacle (<= 0: touching
  // or inside, or outside the bounds).
  double clearance(const Vec2& p) const {
    const double fx = (p.x() - origin_.x()) * inverse_resolution_;
    const double fy = (p.y() - origin_.y()) * inverse_resolution_;
    if (!(fx >= 0.0 && fy >= 0.0 && fx < cells_x_ && fy < cells_y_)) return -1.0;  // NaN too
    return distance_[static_cast<std::size_t>(static_cast<int>(fy)) * cells_x_ + static_cast<int>(fx)] - slack_;
  }

  double resolution() const { return resolution_; }
  const Eigen::AlignedBox2d& bounds() const { return bounds_; }

 private:
  Eigen::AlignedBox2d bounds_;
  Vec2 origin_ = Vec2::Zero();
  double resolution_ = 0.05;
  double inverse_resolution_ = 20.0;
  double slack_ = 0.0;
  int cells_x_ = 0;
  int cells_y_ = 0;
  std::vector<float> distance_;  // metres from each cell centre to the nearest obstacle cell centre
};

}  // namespace avp::car
