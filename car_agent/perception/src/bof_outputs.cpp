#include "avp/car/bof_outputs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace avp::car {

namespace {

// Earliest t in [0, horizon] at which p + v t is inside the box, if any (slab method).
double entryTime(const OrientedBox& box, const Vec2& p_world, const Vec2& v_world, double horizon) {
  const Vec2 p = box.pose().inverseTransformPoint(p_world);
  const Vec2 v = box.pose().inverseTransformPoint(box.pose().translation() + v_world);
  const double half[2] = {0.5 * box.length(), 0.5 * box.width()};
  double t0 = 0.0, t1 = horizon;
  for (int a = 0; a < 2; ++a) {
    if (std::abs(v[a]) < 1e-12) {
      if (std::abs(p[a]) > half[a]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double ta = (-half[a] - p[a]) / v[a], tb = (half[a] - p[a]) / v[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return std::numeric_limits<double>::infinity();
  }
  return t0;
}

}  // namespace

DangerMap dangerMap(const BayesianOccupancyFilter& bof, const OrientedBox& footprint, const Vec2& velocity,
                    double horizon_s, double min_mass) {
  const auto& c = bof.config();
  DangerMap out;
  out.probability.assign(static_cast<std::size_t>(bof.cells()), 0.0);
  out.time_to_collision.assign(static_cast<std::size_t>(bof.cells()), std::numeric_limits<double>::infinity());
  // A cell's mass may be anywhere in it: grow the footprint by half a cell.
  const OrientedBox grown(footprint.pose(), footprint.length() + c.resolution, footprint.width() + c.resolution);
  for (int s = 0; s < bof.slices(); ++s) {
    const Vec2 relative = bof.sliceVelocity(s) - velocity;
    for (int iy = 0; iy < c.cells_y; ++iy) {
      for (int ix = 0; ix < c.cells_x; ++ix) {
        const double m = bof.mass(s, ix, iy);
        if (m < min_mass) continue;
        const double t = entryTime(grown, bof.cellCentre(ix, iy), relative, horizon_s);
        if (!std::isfinite(t)) continue;
        const std::size_t i = static_cast<std::size_t>(iy) * c.cells_x + ix;
        out.probability[i] += m;
        out.time_to_collision[i] = std::min(out.time_to_collision[i], t);
      }
    }
  }
  for (double p : out.probability) out.max_probability = std::max(out.max_probability, p);
  return out;
}

double safeSpeed(const BayesianOccupancyFilter& bof, const DangerMap& danger, const OrientedBox& footprint,
                 double deceleration, double max_speed, double threshold, double margin_m) {
  const auto& c = bof.config();
  double speed = max_speed;
  const Polygon body = footprint.toPolygon();
  for (int iy = 0; iy < c.cells_y; ++iy) {
    for (int ix = 0; ix < c.cells_x; ++ix) {
      if (danger.probability[static_cast<std::size_t>(iy) * c.cells_x + ix] < threshold) continue;
      const double gap = std::max(0.0, body.distanceTo(bof.cellCentre(ix, iy)) - 0.5 * c.resolution - margin_m);
      speed = std::min(speed, std::sqrt(2.0 * deceleration * gap));  // v^2 / 2a <= gap
    }
  }
  return speed;
}

std::vector<MovingObstacle> movingObstacles(const BayesianOccupancyFilter& bof, double min_occupancy,
                                            double min_velocity_confidence, double min_speed) {
  const auto& c = bof.config();
  std::vector<MovingObstacle> out;
  for (int iy = 0; iy < c.cells_y; ++iy) {
    for (int ix = 0; ix < c.cells_x; ++ix) {
      const double occ = bof.occupancy(ix, iy);
      if (occ < min_occupancy) continue;
      const auto d = bof.velocityDistribution(ix, iy);
      const auto best = std::max_element(d.begin(), d.end());
      const Vec2 v = bof.sliceVelocity(static_cast<int>(best - d.begin()));
      if (*best < min_velocity_confidence || v.norm() < min_speed) continue;
      out.push_back({bof.cellCentre(ix, iy), v, occ, *best});
    }
  }
  return out;
}

void updateTracked(BayesianOccupancyFilter& bof, const TrackedObservation& z) {
  const auto& c = bof.config();
  const double reach = 3.0 * z.position_sigma + 0.5 * c.resolution;
  // Background: what the observation says of a cell that holds nothing of it.
  const double background = 1.0 - z.existence;
  // The velocity factor depends on the slice only.
  std::vector<double> velocity_factor(static_cast<std::size_t>(bof.slices()));
  for (int s = 0; s < bof.slices(); ++s) {
    const double dv2 = (bof.sliceVelocity(s) - z.velocity).squaredNorm();
    velocity_factor[s] = std::exp(-0.5 * dv2 / (z.velocity_sigma * z.velocity_sigma));
  }
  std::vector<double> likelihood(velocity_factor.size());
  for (int iy = 0; iy < c.cells_y; ++iy) {
    for (int ix = 0; ix < c.cells_x; ++ix) {
      const double dp2 = (bof.cellCentre(ix, iy) - z.position).squaredNorm();
      if (dp2 > reach * reach) continue;
      const double g_position = std::exp(-0.5 * dp2 / (z.position_sigma * z.position_sigma));
      for (int s = 0; s < bof.slices(); ++s) likelihood[s] = background + z.existence * g_position * velocity_factor[s];
      bof.weightCellBySlice(ix, iy, likelihood, background);
    }
  }
}

}  // namespace avp::car
