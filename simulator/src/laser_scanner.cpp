#include "avp/sim/laser_scanner.hpp"

#include <cmath>
#include <numbers>

#include "avp/geometry/ray.hpp"

namespace avp::sim {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

double wrapPositive(double a) {
  a = std::fmod(a, kTwoPi);
  return a < 0.0 ? a + kTwoPi : a;
}

}  // namespace

LaserScanner::LaserScanner(const LaserConfig& config) : config_(config) {
  directions_.reserve(config_.beams);
  for (int i = 0; i < config_.beams; ++i) {
    const double a = angleMin() + i * angleIncrement();
    directions_.emplace_back(std::cos(a), std::sin(a));
  }
}

template <typename F>
void LaserScanner::forBeamsIn(double lo, double span, F&& f) const {
  const double inc = angleIncrement();
  const double rel = wrapPositive(lo - angleMin());
  const auto visit = [&](double from, double to) {
    const int first = std::max(0, static_cast<int>(std::ceil(from / inc - 1e-9)));
    const int last = std::min(config_.beams - 1, static_cast<int>(std::floor(to / inc + 1e-9)));
    for (int i = first; i <= last; ++i) f(i);
  };
  visit(rel, rel + span);
  if (rel + span >= kTwoPi) visit(0.0, rel + span - kTwoPi);
}

std::vector<double> LaserScanner::castExact(const Scene& scene, const Pose2& sensor, std::string_view self_id) const {
  std::vector<double> ranges(config_.beams, config_.range_max);
  const Pose2 inverse = sensor.inverse();
  const double range_max = config_.range_max;
  const auto segment = [&](const Vec2& world_a, const Vec2& world_b) {
    const Vec2 a = inverse.transformPoint(world_a);
    const Vec2 b = inverse.transformPoint(world_b);
    // Skip what is entirely out of range.
    if (a.norm() > range_max + (b - a).norm() && b.norm() > range_max + (b - a).norm()) return;
    const double angle_a = std::atan2(a.y(), a.x());
    const double d = normalizeAngle(std::atan2(b.y(), b.x()) - angle_a);
    const double lo = d >= 0.0 ? angle_a : angle_a + d;
    forBeamsIn(lo, std::abs(d), [&](int i) {
      if (auto t = intersect(Ray{Vec2::Zero(), directions_[i]}, a, b); t && *t < ranges[i]) ranges[i] = *t;
    });
  };
  for (const SceneSegment& s : scene.segments) segment(s.a, s.b);
  for (const SceneBox& box : scene.boxes) {
    if (box.id == self_id) continue;
    const auto c = box.box.corners();
    for (int k = 0; k < 4; ++k) segment(c[k], c[(k + 1) % 4]);
  }
  for (const SceneCircle& circle : scene.circles) {
    const Vec2 c = inverse.transformPoint(circle.centre);
    const double dist = c.norm();
    if (dist - circle.radius > range_max) continue;
    if (dist <= circle.radius) {
      std::fill(ranges.begin(), ranges.end(), 0.0);  // the sensor is inside it
      continue;
    }
    const double half = std::asin(circle.radius / dist);
    forBeamsIn(std::atan2(c.y(), c.x()) - half, 2.0 * half, [&](int i) {
      if (auto t = intersect(Ray{Vec2::Zero(), directions_[i]}, c, circle.radius); t && *t < ranges[i]) {
        ranges[i] = *t;
      }
    });
  }
  return ranges;
}

std::vector<float> LaserScanner::scan(const Scene& scene, const Pose2& sensor, std::string_view self_id,
                                      std::mt19937_64& rng) const {
  const std::vector<double> exact = castExact(scene, sensor, self_id);
  std::normal_distribution<double> noise(0.0, config_.range_sigma);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<float> out(exact.size());
  for (std::size_t i = 0; i < exact.size(); ++i) {
    double r = exact[i];
    if (r < config_.range_max) {
      if (config_.dropout_probability > 0.0 && uniform(rng) < config_.dropout_probability) {
        r = config_.range_max;
      } else if (config_.range_sigma > 0.0) {
        r = std::clamp(r + noise(rng), 0.0, config_.range_max - 1e-3);
      }
    }
    out[i] = static_cast<float>(r);
  }
  return out;
}

}  // namespace avp::sim
