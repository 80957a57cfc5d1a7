#include "avp/sim/walk_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>

namespace avp::sim {

WalkPlanner::WalkPlanner(const Premises& premises, const std::vector<OrientedBox>& parked_cars, double radius,
                         double resolution)
    : origin_(premises.bounds.min()), resolution_(resolution) {
  const Vec2 size = premises.bounds.sizes();
  width_ = static_cast<int>(std::ceil(size.x() / resolution));
  height_ = static_cast<int>(std::ceil(size.y() / resolution));
  free_.assign(static_cast<std::size_t>(width_) * height_, 1);
  std::vector<Polygon> solids = premises.solids();
  for (const OrientedBox& car : parked_cars) solids.push_back(car.toPolygon());
  // A cell is blocked when its centre is within `radius` of a solid.
  for (const Polygon& solid : solids) {
    Eigen::AlignedBox2d box = solid.boundingBox();
    box.min().array() -= radius;
    box.max().array() += radius;
    const int x0 = std::max(0, static_cast<int>((box.min().x() - origin_.x()) / resolution));
    const int y0 = std::max(0, static_cast<int>((box.min().y() - origin_.y()) / resolution));
    const int x1 = std::min(width_ - 1, static_cast<int>((box.max().x() - origin_.x()) / resolution));
    const int y1 = std::min(height_ - 1, static_cast<int>((box.max().y() - origin_.y()) / resolution));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        if (free_[index(x, y)] && solid.distanceTo(centre(x, y)) < radius) free_[index(x, y)] = 0;
      }
    }
  }
  // The border of the grid is not walkable either.
  const int margin = static_cast<int>(std::ceil(radius / resolution));
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      if (x < margin || y < margin || x >= width_ - margin || y >= height_ - margin) free_[index(x, y)] = 0;
    }
  }
}

Vec2 WalkPlanner::centre(int x, int y) const { return origin_ + resolution_ * Vec2(x + 0.5, y + 0.5); }

bool WalkPlanner::isFree(const Vec2& p) const {
  const int x = static_cast<int>(std::floor((p.x() - origin_.x()) / resolution_));
  const int y = static_cast<int>(std::floor((p.y() - origin_.y()) / resolution_));
  return freeCell(x, y);
}

std::optional<Vec2> WalkPlanner::nearestFree(const Vec2& p) const {
  if (isFree(p)) return p;
  const int cx = static_cast<int>(std::floor((p.x() - origin_.x()) / resolution_));
  const int cy = static_cast<int>(std::floor((p.y() - origin_.y()) / resolution_));
  const int reach = static_cast<int>(2.0 / resolution_);
  std::optional<Vec2> best;
  double best_d = std::numeric_limits<double>::infinity();
  for (int y = cy - reach; y <= cy + reach; ++y) {
    for (int x = cx - reach; x <= cx + reach; ++x) {
      if (!freeCell(x, y)) continue;
      const double d = (centre(x, y) - p).squaredNorm();
      if (d < best_d) {
        best_d = d;
        best = centre(x, y);
      }
    }
  }
  return best;
}

bool WalkPlanner::lineOfSight(const Vec2& a, const Vec2& b) const {
  const double length = (b - a).norm();
  const int steps = std::max(1, static_cast<int>(std::ceil(length / (0.5 * resolution_))));
  for (int i = 0; i <= steps; ++i) {
    if (!isFree(a + (b - a) * (static_cast<double>(i) / steps))) return false;
  }
  return true;
}

std::optional<std::vector<Vec2>> WalkPlanner::plan(const Vec2& start_point, const Vec2& goal_point) const {
  const auto start = nearestFree(start_point);
  const auto goal = nearestFree(goal_point);
  if (!start || !goal) return std::nullopt;
  const auto cell = [&](const Vec2& p) {
    return std::pair{static_cast<int>(std::floor((p.x() - origin_.x()) / resolution_)),
                     static_cast<int>(std::floor((p.y() - origin_.y()) / resolution_))};
  };
  const auto [sx, sy] = cell(*start);
  const auto [gx, gy] = cell(*goal);
  const int n = width_ * height_;
  std::vector<double> cost(n, std::numeric_limits<double>::infinity());
  std::vector<int> parent(n, -1);
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  // Octile distance: exact on an empty 8-connected grid, so admissible and consistent.
  const auto heuristic = [&](int x, int y) {
    const int dx = std::abs(x - gx), dy = std::abs(y - gy);
    return std::max(dx, dy) + (std::numbers::sqrt2 - 1.0) * std::min(dx, dy);
  };
  cost[index(sx, sy)] = 0.0;
  open.emplace(heuristic(sx, sy), index(sx, sy));
  const int goal_index = index(gx, gy);
  while (!open.empty()) {
    const auto [f, current] = open.top();
    open.pop();
    if (current == goal_index) break;
    const int x = current % width_, y = current / width_;
    if (f - heuristic(x, y) > cost[current] + 1e-9) continue;  // stale entry
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || !freeCell(x + dx, y + dy)) continue;
        // No cutting corners between two blocked cells.
        if (dx != 0 && dy != 0 && (!freeCell(x + dx, y) || !freeCell(x, y + dy))) continue;
        const int next = index(x + dx, y + dy);
        const double c = cost[current] + ((dx != 0 && dy != 0) ? std::numbers::sqrt2 : 1.0);
        if (c < cost[next]) {
          cost[next] = c;
          parent[next] = current;
          open.emplace(c + heuristic(x + dx, y + dy), next);
        }
      }
    }
  }
  if (parent[goal_index] < 0 && goal_index != index(sx, sy)) return std::nullopt;
  std::vector<Vec2> cells;
  for (int c = goal_index; c >= 0; c = parent[c]) cells.push_back(centre(c % width_, c / width_));
  std::reverse(cells.begin(), cells.end());
  cells.front() = *start;
  cells.back() = *goal;
  // String pulling: keep a waypoint only where the straight line would leave free space.
  std::vector<Vec2> path{cells.front()};
  std::size_t anchor = 0;
  for (std::size_t i = 2; i < cells.size(); ++i) {
    if (!lineOfSight(cells[anchor], cells[i])) {
      path.push_back(cells[i - 1]);
      anchor = i - 1;
    }
  }
  if (cells.size() > 1) path.push_back(cells.back());
  return path;
}

}  // namespace avp::sim
