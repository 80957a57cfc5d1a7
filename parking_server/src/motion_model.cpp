#include "avp/parking/motion_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace avp::parking {

double MotionModel::emission(std::uint32_t i, const Vec2& z) const {
  const double s = sigma[i];
  return std::exp(-0.5 * (z - centroid[i]).squaredNorm() / (s * s)) / (2.0 * M_PI * s * s);
}

void MotionModel::buildGrid() {
  cell_first.assign(1, 0);
  cell_states.clear();
  if (centroid.empty()) return;
  Vec2 lo = centroid.front(), hi = centroid.front();
  for (const Vec2& c : centroid) {
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  grid_origin = lo;
  grid_cols = static_cast<int>((hi.x() - lo.x()) / grid_cell) + 1;
  grid_rows = static_cast<int>((hi.y() - lo.y()) / grid_cell) + 1;
  std::vector<std::vector<std::uint32_t>> cells(static_cast<std::size_t>(grid_cols * grid_rows));
  for (std::uint32_t i = 0; i < centroid.size(); ++i) {
    const int cx = static_cast<int>((centroid[i].x() - lo.x()) / grid_cell);
    const int cy = static_cast<int>((centroid[i].y() - lo.y()) / grid_cell);
    cells[static_cast<std::size_t>(cy * grid_cols + cx)].push_back(i);
  }
  cell_first.clear();
  for (const auto& c : cells) {
    cell_first.push_back(static_cast<std::uint32_t>(cell_states.size()));
    cell_states.insert(cell_states.end(), c.begin(), c.end());
  }
  cell_first.push_back(static_cast<std::uint32_t>(cell_states.size()));
}

void MotionModel::statesNear(const Vec2& z, double radius, std::vector<std::uint32_t>& out) const {
  out.clear();
  if (centroid.empty()) return;
  const Vec2 p = z - grid_origin;
  const int x0 = std::max(0, static_cast<int>(std::floor((p.x() - radius) / grid_cell)));
  const int x1 = std::min(grid_cols - 1, static_cast<int>(std::floor((p.x() + radius) / grid_cell)));
  const int y0 = std::max(0, static_cast<int>(std::floor((p.y() - radius) / grid_cell)));
  const int y1 = std::min(grid_rows - 1, static_cast<int>(std::floor((p.y() + radius) / grid_cell)));
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const std::size_t c = static_cast<std::size_t>(y * grid_cols + x);
      for (std::uint32_t k = cell_first[c]; k < cell_first[c + 1]; ++k) {
        const std::uint32_t i = cell_states[k];
        if ((centroid[i] - z).squaredNorm() <= radius * radius) out.push_back(i);
      }
    }
  }
  if (!out.empty()) return;
  std::uint32_t best = 0;
  double d = std::numeric_limits<double>::infinity();
  for (std::uint32_t i = 0; i < centroid.size(); ++i) {
    if (const double e = (centroid[i] - z).squaredNorm(); e < d) {
      d = e;
      best = i;
    }
  }
  out.push_back(best);
}

}  // namespace avp::parking
