#include "avp/car/laser_marking.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace avp::car {

void markLaserBeams(const LaserObservation& scan, const GridWindow& grid, double hit_half_width,
                    std::vector<std::uint8_t>& marks) {
  const int n[2] = {grid.cells_x, grid.cells_y};
  const double res = grid.resolution;
  marks.assign(static_cast<std::size_t>(n[0]) * n[1], kBeamUnseen);
  const double half_width = hit_half_width;
  // The beam in grid units (cells): o + t d, t in cells along the beam. The
  // directions by rotation from the first one (one sincos per scan).
  const Vec2 o = (scan.sensor.translation() - grid.origin) / res;
  const double first = scan.sensor.heading() + scan.angle_min;
  const Vec2 turn(std::cos(scan.angle_increment), std::sin(scan.angle_increment));
  Vec2 d(std::cos(first), std::sin(first));
  for (std::size_t i = 0; i < scan.ranges.size(); ++i, d = Vec2(d.x() * turn.x() - d.y() * turn.y(),
                                                                   d.x() * turn.y() + d.y() * turn.x())) {
    const double r = scan.ranges[i];
    if (!(r > 0.0)) continue;  // NaN or nonsense: the beam says nothing
    const bool hit = r < scan.range_max;
    const double hit_from = hit ? (r - half_width) / res : std::numeric_limits<double>::infinity();
    const double end = hit ? (r + half_width) / res : scan.range_max / res;
    // Clip [0, end] to the grid (slab method).
    double t0 = 0.0, t1 = end;
    bool misses = false;
    for (int a = 0; a < 2 && !misses; ++a) {
      if (std::abs(d[a]) < 1e-12) {
        misses = o[a] < 0.0 || o[a] >= n[a];
        continue;
      }
      double ta = -o[a] / d[a], tb = (n[a] - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      misses = t0 >= t1;
    }
    if (misses) continue;
    // A cell is free if the beam's stretch in it starts before the hit
    // region, hit if it reaches the region: so the cells of [t0, hit_from]
    // are free and those of [hit_from, t1] hit (the cell holding hit_from is
    // in both; hit wins). Each part is walked column by column along the
    // beam's major axis m, where the minor coordinate changes by at most one
    // cell: the cells at a column's entry and exit are all it crosses. No
    // step waits on the one before, and nothing but the loop branches.
    const int m = std::abs(d.x()) >= std::abs(d.y()) ? 0 : 1, k = 1 - m;
    const double ratio = d[k] / d[m];
    const long stride_m = m == 0 ? 1 : n[0], stride_k = m == 0 ? n[0] : 1;
    std::uint8_t* seen = marks.data();
    // Inside the clipped beam coordinates are >= 0 up to rounding, where
    // truncation is the floor (and std::floor a library call on baseline x86-64).
    auto walk = [&](double ta, double tb, std::uint8_t value) {
      if (!(tb > ta)) return;
      const double ua = o[m] + ta * d[m], ub = o[m] + tb * d[m];
      const int ca = std::clamp(static_cast<int>(ua), 0, n[m] - 1), cb = std::clamp(static_cast<int>(ub), 0, n[m] - 1);
      const int step = cb >= ca ? 1 : -1;
      auto minor = [&](double u) {
        return std::clamp(static_cast<int>(o[k] + (u - o[m]) * ratio), 0, n[k] - 1);
      };
      int q = minor(ua);
      for (int c = ca;; c += step) {
        const bool last = c == cb;
        const int q_exit = minor(last ? ub : (step > 0 ? c + 1 : c));
        std::uint8_t* column = seen + c * stride_m;
        column[q * stride_k] = std::max(column[q * stride_k], value);
        column[q_exit * stride_k] = std::max(column[q_exit * stride_k], value);
        if (last) break;
        q = q_exit;
      }
    };
    walk(t0, std::min(t1, hit_from), kBeamFree);
    walk(std::max(t0, hit_from), t1, kBeamHit);
  }
}

}  // namespace avp::car
