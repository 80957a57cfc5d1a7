#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "avp/premises/premises.hpp"

namespace avp::sim {

// Paths for pedestrians through the space that is free of walls, obstacles
// and parked cars (aisles, crossings, the gaps between parked cars), on a grid
// inflated by the walker's radius: A* over 8-connected cells, then shortened
// by line of sight.
class WalkPlanner {
 public:
  WalkPlanner(const Premises& premises, const std::vector<OrientedBox>& parked_cars, double walker_radius,
              double resolution = 0.1);

  bool isFree(const Vec2& p) const;
  // The free cell centre nearest to `p` (within 2 m), if any.
  std::optional<Vec2> nearestFree(const Vec2& p) const;
  // Waypoints from start to goal (both snapped to free space), or nothing.
  std::optional<std::vector<Vec2>> plan(const Vec2& start, const Vec2& goal) const;

 private:
  int index(int x, int y) const { return y * width_ + x; }
  bool freeCell(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_ && free_[index(x, y)]; }
  Vec2 centre(int x, int y) const;
  bool lineOfSight(const Vec2& a, const Vec2& b) const;

  Vec2 origin_;
  double resolution_;
  int width_ = 0;
  int height_ = 0;
  std::vector<std::uint8_t> free_;  // bytes, not vector<bool>: read in the A* inner loop
};

}  // namespace avp::sim
