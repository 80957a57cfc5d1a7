#include "avp/car/bayesian_occupancy_filter.hpp"

#include <algorithm>
#include <cmath>

namespace avp::car {

BayesianOccupancyFilter::BayesianOccupancyFilter(const BofConfig& config, const Vec2& origin)
    : config_(config), origin_(origin) {
  occupied_.assign(static_cast<std::size_t>(slices()) * cells(), config_.prior_occupied / slices());
  offset_x_.assign(slices(), 0.0);
  offset_y_.assign(slices(), 0.0);
}

Vec2 BayesianOccupancyFilter::sliceVelocity(int slice) const {
  const int kx = slice % config_.slices_x - config_.slices_x / 2;
  const int ky = slice / config_.slices_x - config_.slices_y / 2;
  return {kx * config_.velocity_resolution, ky * config_.velocity_resolution};
}

Vec2 BayesianOccupancyFilter::cellCentre(int ix, int iy) const {
  return origin_ + config_.resolution * Vec2(ix + 0.5, iy + 0.5);
}

void BayesianOccupancyFilter::setCell(int ix, int iy, double p, int slice) {
  for (int s = 0; s < slices(); ++s) mass(s, ix, iy) = s == slice ? p : 0.0;
}

void BayesianOccupancyFilter::shiftSlice(int slice, int dx, int dy) {
  const int nx = config_.cells_x, ny = config_.cells_y;
  double* image = occupied_.data() + index(slice, 0, 0);
  const double entry = config_.prior_occupied / slices();
  scratch_.assign(static_cast<std::size_t>(nx) * ny, entry);
  for (int y = 0; y < ny; ++y) {
    const int ty = y + dy;
    if (ty < 0 || ty >= ny) continue;  // leaves the grid
    for (int x = 0; x < nx; ++x) {
      const int tx = x + dx;
      if (tx >= 0 && tx < nx) scratch_[ty * nx + tx] = image[y * nx + x];
    }
  }
  std::copy(scratch_.begin(), scratch_.end(), image);
}

void BayesianOccupancyFilter::spreadVelocities(double dt) {
  // A share epsilon dt of each slice's mass goes equally to its (up to four)
  // neighbouring slices; mass that would leave the velocity grid stays.
  const double share = std::clamp(config_.epsilon * dt, 0.0, 1.0);
  if (share == 0.0) return;
  const int sx = config_.slices_x, sy = config_.slices_y, n = cells();
  spread_.assign(occupied_.size(), 0.0);
  for (int s = 0; s < slices(); ++s) {
    const int kx = s % sx, ky = s / sx;
    const int neighbours[4][2] = {{kx - 1, ky}, {kx + 1, ky}, {kx, ky - 1}, {kx, ky + 1}};
    const double* from = occupied_.data() + static_cast<std::size_t>(s) * n;
    double* keep = spread_.data() + static_cast<std::size_t>(s) * n;
    int staying = 0;
    for (const auto& nb : neighbours) {
      if (nb[0] < 0 || nb[0] >= sx || nb[1] < 0 || nb[1] >= sy) {
        ++staying;
        continue;
      }
      double* to = spread_.data() + static_cast<std::size_t>(nb[1] * sx + nb[0]) * n;
      for (int c = 0; c < n; ++c) to[c] += 0.25 * share * from[c];
    }
    const double stay = 1.0 - share + 0.25 * share * staying;
    for (int c = 0; c < n; ++c) keep[c] += stay * from[c];
  }
  occupied_.swap(spread_);
}

void BayesianOccupancyFilter::occupancySums() {
  const int n = cells();
  sums_.assign(static_cast<std::size_t>(n), 0.0);
  for (int s = 0; s < slices(); ++s) {
    const double* image = occupied_.data() + static_cast<std::size_t>(s) * n;
    for (int c = 0; c < n; ++c) sums_[c] += image[c];
  }
}

void BayesianOccupancyFilter::scaleCells(const std::vector<double>& scale, const std::vector<double>& add) {
  const int n = cells();
  for (int s = 0; s < slices(); ++s) {
    double* image = occupied_.data() + static_cast<std::size_t>(s) * n;
    for (int c = 0; c < n; ++c) image[c] = image[c] * scale[c] + add[c];
  }
}

void BayesianOccupancyFilter::decayTowardPrior(double dt) {
  const double k = 1.0 - std::exp(-config_.decay_rate * dt);
  // Also caps each cell at 1: several slices may bring mass into one cell,
  // and a cell cannot be more than surely occupied.
  occupancySums();
  const int n = cells();
  const double ns = slices();
  scale_.assign(static_cast<std::size_t>(n), 1.0);
  add_.assign(static_cast<std::size_t>(n), 0.0);
  for (int c = 0; c < n; ++c) {
    const double p = sums_[c];
    const double target = std::min(1.0, p + k * (config_.prior_occupied - p));
    if (p > 1e-12) {
      scale_[c] = target / p;
    } else {
      scale_[c] = 0.0;
      add_[c] = target / ns;
    }
  }
  scaleCells(scale_, add_);
}

void BayesianOccupancyFilter::predict(double dt) {
  for (int s = 0; s < slices(); ++s) {
    const Vec2 v = sliceVelocity(s);
    offset_x_[s] += v.x() * dt / config_.resolution;
    offset_y_[s] += v.y() * dt / config_.resolution;
    // Whole cells once the offset passes half a cell.
    const int dx = static_cast<int>(std::round(offset_x_[s]));
    const int dy = static_cast<int>(std::round(offset_y_[s]));
    if (dx != 0 || dy != 0) {
      shiftSlice(s, dx, dy);
      offset_x_[s] -= dx;
      offset_y_[s] -= dy;
    }
  }
  spreadVelocities(dt);
  decayTowardPrior(dt);
}

void BayesianOccupancyFilter::updateLaser(const LaserObservation& scan) {
  const int nx = config_.cells_x, ny = config_.cells_y, n = cells();
  // Per cell, what this scan says: 0 nothing, 1 seen through (empty), 2 a hit.
  std::vector<std::uint8_t> seen(static_cast<std::size_t>(n), 0);
  const double step = 0.5 * config_.resolution;
  const double hit_half_width = std::max(2.0 * config_.range_sigma, 0.5 * config_.resolution);
  const Vec2 from = scan.sensor.translation();
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double angle = scan.sensor.heading() + scan.angle_min + scan.angle_increment * static_cast<double>(i);
    const Vec2 dir(std::cos(angle), std::sin(angle));
    const double r = scan.ranges[i];
    const bool hit = r < scan.range_max;
    const double free_until = hit ? r - hit_half_width : scan.range_max;
    const double end = hit ? r + hit_half_width : scan.range_max;
    for (double d = 0.0; d <= end; d += step) {
      const Vec2 p = from + d * dir;
      const int ix = static_cast<int>(std::floor((p.x() - origin_.x()) / config_.resolution));
      const int iy = static_cast<int>(std::floor((p.y() - origin_.y()) / config_.resolution));
      if (ix < 0 || iy < 0 || ix >= nx || iy >= ny) continue;
      auto& mark = seen[static_cast<std::size_t>(iy) * nx + ix];
      if (d >= free_until && hit) {
        mark = 2;
      } else if (mark == 0) {
        mark = 1;
      }
    }
  }
  const double occ_hit = config_.p_detection, emp_hit = config_.p_false_alarm;
  const double occ_free = 1.0 - config_.p_detection, emp_free = 1.0 - config_.p_false_alarm;
  occupancySums();
  scale_.assign(static_cast<std::size_t>(n), 1.0);
  add_.assign(static_cast<std::size_t>(n), 0.0);
  for (int c = 0; c < n; ++c) {
    if (seen[c] == 0) continue;
    const double l_occ = seen[c] == 2 ? occ_hit : occ_free;
    const double l_emp = seen[c] == 2 ? emp_hit : emp_free;
    const double occ = sums_[c];
    scale_[c] = l_occ / (l_occ * occ + l_emp * std::max(0.0, 1.0 - occ));
  }
  scaleCells(scale_, add_);
}

void BayesianOccupancyFilter::scrollTo(const Vec2& origin) {
  const int dx = static_cast<int>(std::round((origin.x() - origin_.x()) / config_.resolution));
  const int dy = static_cast<int>(std::round((origin.y() - origin_.y()) / config_.resolution));
  if (dx == 0 && dy == 0) return;
  // The world stands still while the grid moves: contents shift the other way.
  for (int s = 0; s < slices(); ++s) shiftSlice(s, -dx, -dy);
  origin_ += config_.resolution * Vec2(dx, dy);
}

double BayesianOccupancyFilter::occupancy(int ix, int iy) const {
  double p = 0.0;
  for (int s = 0; s < slices(); ++s) p += mass(s, ix, iy);
  return p;
}

double BayesianOccupancyFilter::occupancyAt(const Vec2& world) const {
  const int ix = static_cast<int>(std::floor((world.x() - origin_.x()) / config_.resolution));
  const int iy = static_cast<int>(std::floor((world.y() - origin_.y()) / config_.resolution));
  if (ix < 0 || iy < 0 || ix >= config_.cells_x || iy >= config_.cells_y) return config_.prior_occupied;
  return occupancy(ix, iy);
}

std::vector<double> BayesianOccupancyFilter::velocityDistribution(int ix, int iy) const {
  std::vector<double> out(slices());
  double total = 0.0;
  for (int s = 0; s < slices(); ++s) total += out[s] = mass(s, ix, iy);
  if (total > 0.0) {
    for (double& v : out) v /= total;
  }
  return out;
}

Vec2 BayesianOccupancyFilter::velocityMode(int ix, int iy) const {
  const auto d = velocityDistribution(ix, iy);
  return sliceVelocity(static_cast<int>(std::max_element(d.begin(), d.end()) - d.begin()));
}

double BayesianOccupancyFilter::totalOccupiedMass() const {
  double total = 0.0;
  for (double m : occupied_) total += m;
  return total;
}

}  // namespace avp::car
