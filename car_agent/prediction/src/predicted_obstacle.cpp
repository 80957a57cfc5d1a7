#include "avp/car/predicted_obstacle.hpp"

#include <algorithm>
#include <cmath>

namespace avp::car {

namespace {

double angleLerp(double a, double b, double s) { return a + s * std::remainder(b - a, 2.0 * M_PI); }

}  // namespace

DiscCover DiscCover::ofBox(double length, double width, double centre_ahead, double end_inset, double margin) {
  DiscCover c;
  const double half_w = 0.5 * width;
  const double e = std::clamp(end_inset, 1e-3, 0.5 * length);
  const double back = centre_ahead - 0.5 * length;
  const auto add = [&](double x, double r) {
    c.centres.emplace_back(x, 0.0);
    c.radii.push_back(r + margin);
  };
  // The end discs cover the full width over [end - 2e, end] (their chord at
  // the sides is 2e long).
  const double r_end = std::hypot(e, half_w);
  add(back + e, r_end);
  const double gap = length - 4.0 * e;  // left between the end discs' full-width stretches
  if (gap > 0.0) {
    const int k = static_cast<int>(std::ceil(gap / 0.9));
    const double slice = gap / k;
    for (int i = 0; i < k; ++i) add(back + 2.0 * e + (i + 0.5) * slice, std::hypot(0.5 * slice, half_w));
  }
  if (length > 2.0 * e) add(back + length - e, r_end);
  for (std::size_t i = 0; i < c.centres.size(); ++i) c.bound = std::max(c.bound, c.centres[i].norm() + c.radii[i]);
  return c;
}

DiscCover DiscCover::ofDisc(double radius) {
  DiscCover c;
  c.centres.push_back(Vec2::Zero());
  c.radii.push_back(radius);
  c.bound = radius;
  return c;
}

DiscCover carCover(const VehicleParams& params, double margin, double end_inset) {
  return DiscCover::ofBox(params.length, params.width, params.centreAhead(), end_inset, margin);
}

namespace {

// The path samples either side of t and how far t is from the first to the
// second; one sample twice where t is at or beyond an end of the path.
struct Bracket {
  const TimedPose& a;
  const TimedPose& b;
  double s;
};

Bracket bracket(const std::vector<TimedPose>& path, double t) {
  if (t <= path.front().t) return {path.front(), path.front(), 0.0};
  if (t >= path.back().t) return {path.back(), path.back(), 0.0};
  const auto it = std::upper_bound(path.begin(), path.end(), t, [](double v, const TimedPose& p) { return v < p.t; });
  return {*(it - 1), *it, (t - (it - 1)->t) / (it->t - (it - 1)->t)};
}

Vec2 lerp(const Bracket& k) {
  return k.a.pose.translation() + k.s * (k.b.pose.translation() - k.a.pose.translation());
}

}  // namespace

Pose2 PredictedObstacle::poseAt(double t) const {
  if (path.empty()) return Pose2();
  const Bracket k = bracket(path, t);
  if (&k.a == &k.b) return k.a.pose;
  return Pose2(lerp(k), angleLerp(k.a.pose.heading(), k.b.pose.heading(), k.s));
}

Vec2 PredictedObstacle::positionAt(double t) const {
  if (path.empty()) return Vec2::Zero();
  const Bracket k = bracket(path, t);
  return &k.a == &k.b ? k.a.pose.translation() : lerp(k);
}

}  // namespace avp::car
