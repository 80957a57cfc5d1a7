#include "avp/parking/motion_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace avp::parking {

double MotionModel::emission(std::uint32_t i, const Vec2& z) const {
  const double s = sigma[i];
  return std::exp(-0.5 * (z - centroid[i]).squaredNorm() / (s * s)) / (2.0 * M_PI * s * s);
}

std::uint32_t MotionModel::originOf(const Vec2& start) const {
  std::uint32_t best = kNone;
  double nearest = origin_radius;
  for (std::uint32_t g = 0; g < goals(); ++g) {
    if (const double d = (goal_centre[g] - start).norm(); d <= nearest) {
      nearest = d;
      best = g;
    }
  }
  return best;
}

void MotionModel::journeyRow(std::uint32_t origin, std::uint32_t goal, std::uint32_t i, double backoff,
                             std::vector<double>& out) const {
  const auto base = row(goal, i);
  out.assign(base.begin(), base.end());
  const JourneyModel* j = origin == kNone ? nullptr : journey(origin, goal);
  if (j == nullptr) return;
  const auto to = j->targets(state_ids[i]);
  if (to.empty()) return;
  const auto count = j->counts(state_ids[i]);
  const auto next = successors(i);
  double total = 0.0;
  for (std::size_t k = 0; k < next.size(); ++k) {
    double c = 0.0;
    for (std::size_t n = 0; n < to.size(); ++n) {
      if (to[n] == state_ids[next[k]]) c = count[n];
    }
    total += out[k] = c + backoff * base[k];
  }
  if (!(total > 0.0)) {
    out.assign(base.begin(), base.end());
    return;
  }
  for (double& p : out) p /= total;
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
