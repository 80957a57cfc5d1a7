#include "bof_reference.hpp"

#include <algorithm>
#include <cmath>

namespace avp::car::test {

ReferenceBof::ReferenceBof(const BayesianOccupancyFilter& start) : c_(start.config()), origin_(start.origin()) {
  m_.resize(static_cast<std::size_t>(c_.cells_x) * c_.cells_y * c_.slices_x * c_.slices_y);
  for (int x = 0; x < c_.cells_x; ++x)
    for (int y = 0; y < c_.cells_y; ++y)
      for (int kx = 0; kx < c_.slices_x; ++kx)
        for (int ky = 0; ky < c_.slices_y; ++ky) m_[at(x, y, kx, ky)] = start.mass(ky * c_.slices_x + kx, x, y);
  off_x_.assign(static_cast<std::size_t>(c_.slices_x) * c_.slices_y, 0.0);
  off_y_ = off_x_;
}

void ReferenceBof::predict(double dt) {
  const int nsx = c_.slices_x, nsy = c_.slices_y;
  const double prior = c_.prior_occupied / (nsx * nsy);
  // Constant velocity: each element takes its antecedent's mass.
  std::vector<double> moved(m_.size());
  for (int kx = 0; kx < nsx; ++kx) {
    for (int ky = 0; ky < nsy; ++ky) {
      const std::size_t k = static_cast<std::size_t>(kx) * nsy + ky;
      off_x_[k] += (kx - nsx / 2) * c_.velocity_resolution * dt / c_.resolution;
      off_y_[k] += (ky - nsy / 2) * c_.velocity_resolution * dt / c_.resolution;
      const int dx = static_cast<int>(std::round(off_x_[k]));
      const int dy = static_cast<int>(std::round(off_y_[k]));
      off_x_[k] -= dx;
      off_y_[k] -= dy;
      for (int x = 0; x < c_.cells_x; ++x) {
        for (int y = 0; y < c_.cells_y; ++y) {
          const int ax = x - dx, ay = y - dy;
          const bool inside = ax >= 0 && ay >= 0 && ax < c_.cells_x && ay < c_.cells_y;
          moved[at(x, y, kx, ky)] = inside ? m_[at(ax, ay, kx, ky)] : prior;
        }
      }
    }
  }
  // Velocity changes: gather from the four neighbouring slices.
  const double share = std::clamp(c_.epsilon * dt, 0.0, 1.0);
  for (int x = 0; x < c_.cells_x; ++x) {
    for (int y = 0; y < c_.cells_y; ++y) {
      for (int kx = 0; kx < nsx; ++kx) {
        for (int ky = 0; ky < nsy; ++ky) {
          double v = 0.0;
          int outside = 0;
          const int nb[4][2] = {{kx - 1, ky}, {kx + 1, ky}, {kx, ky - 1}, {kx, ky + 1}};
          for (const auto& n : nb) {
            if (n[0] < 0 || n[0] >= nsx || n[1] < 0 || n[1] >= nsy) {
              ++outside;
            } else {
              v += 0.25 * share * moved[at(x, y, n[0], n[1])];
            }
          }
          m_[at(x, y, kx, ky)] = v + (1.0 - share + 0.25 * share * outside) * moved[at(x, y, kx, ky)];
        }
      }
    }
  }
  // Decay toward the prior, capped at 1.
  const double k = 1.0 - std::exp(-c_.decay_rate * dt);
  for (int x = 0; x < c_.cells_x; ++x) {
    for (int y = 0; y < c_.cells_y; ++y) {
      double p = 0.0;
      for (int kx = 0; kx < nsx; ++kx)
        for (int ky = 0; ky < nsy; ++ky) p += m_[at(x, y, kx, ky)];
      const double target = std::min(1.0, p + k * (c_.prior_occupied - p));
      for (int kx = 0; kx < nsx; ++kx)
        for (int ky = 0; ky < nsy; ++ky) {
          double& e = m_[at(x, y, kx, ky)];
          e = p > 1e-12 ? e * target / p : target / (nsx * nsy);
        }
    }
  }
}

void ReferenceBof::updateLaser(const LaserObservation& scan) {
  // Every beam against every cell: the stretch [a, b] of the beam inside the
  // cell by the slab method (the filter walks the cells instead).
  std::vector<int> seen(static_cast<std::size_t>(c_.cells_x) * c_.cells_y, 0);
  const double half = 2.0 * c_.range_sigma;
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double a = scan.sensor.heading() + scan.angle_min + scan.angle_increment * static_cast<double>(i);
    const double r = scan.ranges[i];
    if (!(r > 0.0)) continue;
    const bool hit = r < scan.range_max;
    const double end = hit ? r + half : scan.range_max;
    const double free_until = hit ? r - half : scan.range_max;
    const double d[2] = {std::cos(a), std::sin(a)};
    const double o[2] = {scan.sensor.x(), scan.sensor.y()};
    for (int x = 0; x < c_.cells_x; ++x) {
      for (int y = 0; y < c_.cells_y; ++y) {
        const double lo[2] = {origin_.x() + x * c_.resolution, origin_.y() + y * c_.resolution};
        double t0 = 0.0, t1 = end;
        for (int k = 0; k < 2; ++k) {
          if (std::abs(d[k]) < 1e-12) {
            if (o[k] < lo[k] || o[k] >= lo[k] + c_.resolution) t1 = -1.0;
            continue;
          }
          double ta = (lo[k] - o[k]) / d[k], tb = (lo[k] + c_.resolution - o[k]) / d[k];
          if (ta > tb) std::swap(ta, tb);
          t0 = std::max(t0, ta);
          t1 = std::min(t1, tb);
        }
        if (t1 <= t0) continue;
        int& s = seen[static_cast<std::size_t>(y) * c_.cells_x + x];
        if (hit && t1 >= r - half) s = 2;
        else if (t0 < free_until && s == 0) s = 1;
      }
    }
  }
  for (int x = 0; x < c_.cells_x; ++x) {
    for (int y = 0; y < c_.cells_y; ++y) {
      const int s = seen[static_cast<std::size_t>(y) * c_.cells_x + x];
      if (s == 0) continue;
      const double lo = s == 2 ? c_.p_detection : 1.0 - c_.p_detection;
      const double le = s == 2 ? c_.p_false_alarm : 1.0 - c_.p_false_alarm;
      double p = 0.0;
      for (int kx = 0; kx < c_.slices_x; ++kx)
        for (int ky = 0; ky < c_.slices_y; ++ky) p += m_[at(x, y, kx, ky)];
      const double norm = lo * p + le * std::max(0.0, 1.0 - p);
      for (int kx = 0; kx < c_.slices_x; ++kx)
        for (int ky = 0; ky < c_.slices_y; ++ky) m_[at(x, y, kx, ky)] *= lo / norm;
    }
  }
}

}  // namespace avp::car::test
