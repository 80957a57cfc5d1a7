#include "avp/car/car_perception.hpp"

#include <cmath>
#include <limits>

namespace avp::car {

CarPerception::CarPerception(PerceptionConfig config)
    : config_(config), wog_(config.wog), bof_(config.bof) {}

void CarPerception::onScan(const LaserObservation& scan, double t, const std::vector<Vec2>& people) {
  if (people.empty()) {
    wog_.update(scan);
  } else {
    // A beam that hit a person says nothing to the WOG (NaN), rather than
    // free space up to a point: what is behind the person is unseen.
    LaserObservation standing = scan;
    const double r2 = config_.wog_person_clearance_m * config_.wog_person_clearance_m;
    for (std::size_t i = 0; i < standing.ranges.size(); ++i) {
      const double range = standing.ranges[i];
      if (!(range > 0.0) || range >= standing.range_max) continue;
      const double a = standing.angle_min + static_cast<double>(i) * standing.angle_increment;
      const Vec2 hit = standing.sensor.transformPoint(range * Vec2(std::cos(a), std::sin(a)));
      for (const Vec2& p : people) {
        if ((hit - p).squaredNorm() < r2) {
          standing.ranges[i] = std::numeric_limits<float>::quiet_NaN();
          break;
        }
      }
    }
    wog_.update(standing);
  }
  // The BOF's window follows the car (whole cells: docs/design.md, Bayesian
  // Occupancy Filter).
  const BofConfig& b = config_.bof;
  const Vec2 half(0.5 * b.cells_x * b.resolution, 0.5 * b.cells_y * b.resolution);
  const Vec2 origin = ((scan.sensor.translation() - half) / b.resolution).array().floor().matrix() * b.resolution;
  bof_.scrollTo(origin);
  if (last_scan_t_ >= 0.0 && t > last_scan_t_) bof_.predict(t - last_scan_t_);
  bof_.updateLaser(scan);
  last_scan_t_ = t;
  ++scans_;
}

void CarPerception::onTrackedObject(const MovingObject& o) {
  TrackedObservation obs;
  obs.position = o.pose.translation();
  obs.velocity = o.velocity;
  obs.position_sigma = std::clamp(std::sqrt(std::max(0.0, 0.5 * o.covariance.topLeftCorner<2, 2>().trace())), 0.1, 2.0);
  updateTracked(bof_, obs);
}

double CarPerception::pointRadius() const {
  // Half the diagonal of a pooled block: the block is inside the disc.
  return std::sqrt(0.5) * config_.point_cells * config_.wog.resolution;
}

std::vector<Vec2> CarPerception::occupiedPoints(const Pose2& car,
                                                const std::function<bool(const Vec2&)>& excluded) const {
  const double r = config_.wog.resolution;
  const int n = static_cast<int>(std::ceil(2.0 * config_.window_m / r));
  GridWindow window;
  window.resolution = r;
  window.origin = ((car.translation() - Vec2::Constant(config_.window_m)) / r).array().floor().matrix() * r;
  window.cells_x = window.cells_y = n;
  const std::vector<double> fine = wog_.reconstruct(window);
  std::vector<Vec2> points;
  const int k = config_.point_cells;
  for (int by = 0; by + k <= n; by += k) {
    for (int bx = 0; bx + k <= n; bx += k) {
      double best = -1e9;
      for (int y = by; y < by + k; ++y) {
        for (int x = bx; x < bx + k; ++x) best = std::max(best, fine[static_cast<std::size_t>(y) * n + x]);
      }
      if (best < config_.occupied_log_odds) continue;
      const Vec2 centre = window.origin + r * Vec2(bx + 0.5 * k, by + 0.5 * k);
      if (!excluded || !excluded(centre)) points.push_back(centre);
    }
  }
  return points;
}

std::vector<PredictedObstacle> CarPerception::movingObstacles(double t,
                                                             const std::function<bool(const Vec2&)>& excluded) const {
  std::vector<PredictedObstacle> out;
  int i = 0;
  for (const MovingObstacle& m : car::movingObstacles(bof_, config_.moving_min_occupancy, config_.moving_min_confidence,
                                                      config_.moving_min_speed)) {
    if (excluded && excluded(m.position)) continue;
    PredictedObstacle p;
    p.id = "bof-" + std::to_string(i++);
    p.body = DiscCover::ofDisc(std::sqrt(0.5) * config_.bof.resolution);
    p.since = t;
    p.spread_rate = config_.moving_spread_rate;
    for (double k = 0.0; k <= config_.moving_horizon_s + 1e-9; k += 0.5) {
      const Vec2 at = m.positionAt(k);
      p.path.push_back({t + k, Pose2(at.x(), at.y(), std::atan2(m.velocity.y(), m.velocity.x()))});
    }
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace avp::car
