#include "avp/car/static_obstacle_field.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace avp::car {

namespace {

// Squared Euclidean distance transform of one line (Felzenszwalb and
// Huttenlocher): d[q] = min_p (q - p)^2 + f[p]. Free cells hold a large
// finite value (every line has an obstacle: the ring around the grid).
void distanceTransform1d(const std::vector<double>& f, std::vector<double>& d, std::vector<int>& v,
                         std::vector<double>& z) {
  const int n = static_cast<int>(f.size());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  int k = 0;
  v[0] = 0;
  z[0] = -kInf;
  z[1] = kInf;
  const auto meet = [&](int q, int p) {  // where the parabolas of q and p cross
    return ((f[q] + static_cast<double>(q) * q) - (f[p] + static_cast<double>(p) * p)) / (2.0 * (q - p));
  };
  for (int q = 1; q < n; ++q) {
    double s = meet(q, v[k]);
    while (s <= z[k]) s = meet(q, v[--k]);  // z[0] = -inf ends it
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    d[q] = static_cast<double>(q - v[k]) * (q - v[k]) + f[v[k]];
  }
}

}  // namespace

StaticObstacleField::StaticObstacleField(const Eigen::AlignedBox2d& bounds, const std::vector<Polygon>& obstacles,
                                         double resolution)
    : bounds_(bounds), origin_(bounds.min()), resolution_(resolution), inverse_resolution_(1.0 / resolution) {
  if (!(resolution > 0.0) || bounds.isEmpty()) throw std::invalid_argument("obstacle field: empty bounds or resolution");
  cells_x_ = static_cast<int>(std::ceil(bounds.sizes().x() / resolution));
  cells_y_ = static_cast<int>(std::ceil(bounds.sizes().y() / resolution));
  const double half_diagonal = 0.5 * std::sqrt(2.0) * resolution;
  slack_ = 2.0 * half_diagonal;
  const auto n = static_cast<std::size_t>(cells_x_) * cells_y_;
  constexpr double kFree = 1e12;  // squared cells: farther than any grid is wide
  std::vector<double> f(n, kFree);
  // A cell is an obstacle cell when an obstacle comes within half a diagonal
  // of its centre: no obstacle, however thin, slips between cell centres.
  for (const Polygon& p : obstacles) {
    const auto box = p.boundingBox();
    const int x0 = std::max(0, static_cast<int>(std::floor((box.min().x() - origin_.x()) / resolution)) - 1);
    const int y0 = std::max(0, static_cast<int>(std::floor((box.min().y() - origin_.y()) / resolution)) - 1);
    const int x1 = std::min(cells_x_ - 1, static_cast<int>(std::floor((box.max().x() - origin_.x()) / resolution)) + 1);
    const int y1 = std::min(cells_y_ - 1, static_cast<int>(std::floor((box.max().y() - origin_.y()) / resolution)) + 1);
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const Vec2 c = origin_ + resolution * Vec2(x + 0.5, y + 0.5);
        if (p.distanceTo(c) <= half_diagonal) f[static_cast<std::size_t>(y) * cells_x_ + x] = 0.0;
      }
    }
  }
  // Outside the bounds is an obstacle: the border cells' neighbours beyond it.
  // Columns, then rows, of the squared transform, with a ring of obstacle
  // cells around the grid.
  std::vector<double> line, out;
  std::vector<int> v;
  std::vector<double> z;
  auto transform = [&](int count, auto get, auto set) {
    line.assign(static_cast<std::size_t>(count) + 2, 0.0);
    for (int i = 0; i < count; ++i) line[i + 1] = get(i);
    out.resize(line.size());
    v.resize(line.size());
    z.resize(line.size() + 1);
    distanceTransform1d(line, out, v, z);
    for (int i = 0; i < count; ++i) set(i, out[i + 1]);
  };
  std::vector<double> g(n);
  for (int x = 0; x < cells_x_; ++x) {
    transform(
        cells_y_, [&](int y) { return f[static_cast<std::size_t>(y) * cells_x_ + x]; },
        [&](int y, double d) { g[static_cast<std::size_t>(y) * cells_x_ + x] = d; });
  }
  distance_.resize(n);
  for (int y = 0; y < cells_y_; ++y) {
    transform(
        cells_x_, [&](int x) { return g[static_cast<std::size_t>(y) * cells_x_ + x]; },
        [&](int x, double d) {
          distance_[static_cast<std::size_t>(y) * cells_x_ + x] = static_cast<float>(std::sqrt(d) * resolution);
        });
  }
}

}  // namespace avp::car
