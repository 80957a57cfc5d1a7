#include "avp/geometry/polyline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "avp/geometry/segment.hpp"

namespace avp {

Polyline::Polyline(std::vector<Vec2> points) : points_(std::move(points)) {
  cumulative_.reserve(points_.size());
  double s = 0.0;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (i > 0) s += (points_[i] - points_[i - 1]).norm();
    cumulative_.push_back(s);
  }
}

std::size_t Polyline::segmentAt(double s) const {
  // Index i of the segment [i, i + 1] that holds s.
  const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), s);
  const std::size_t after = static_cast<std::size_t>(it - cumulative_.begin());
  return std::clamp<std::size_t>(after == 0 ? 0 : after - 1, 0, points_.size() - 2);
}

Vec2 Polyline::pointAt(double s) const {
  if (points_.empty()) return Vec2::Zero();
  if (points_.size() == 1) return points_.front();
  s = std::clamp(s, 0.0, length());
  const std::size_t i = segmentAt(s);
  const double seg = cumulative_[i + 1] - cumulative_[i];
  const double t = seg > 0.0 ? (s - cumulative_[i]) / seg : 0.0;
  return points_[i] + t * (points_[i + 1] - points_[i]);
}

double Polyline::headingAt(double s) const {
  if (points_.size() < 2) return 0.0;
  std::size_t i = segmentAt(std::clamp(s, 0.0, length()));
  // Skip zero-length segments, which have no direction.
  while (i + 2 < points_.size() && points_[i + 1] == points_[i]) ++i;
  const Vec2 d = points_[i + 1] - points_[i];
  return std::atan2(d.y(), d.x());
}

Polyline::Projection Polyline::project(const Vec2& p) const {
  if (points_.empty()) return {0.0, std::numeric_limits<double>::infinity(), Vec2::Zero()};
  Projection best{0.0, (p - points_.front()).norm(), points_.front()};
  for (std::size_t i = 0; i + 1 < points_.size(); ++i) {
    const double t = projectOntoSegment(p, points_[i], points_[i + 1]);
    const Vec2 q = points_[i] + t * (points_[i + 1] - points_[i]);
    const double d = (p - q).norm();
    if (d < best.distance) best = {cumulative_[i] + t * (cumulative_[i + 1] - cumulative_[i]), d, q};
  }
  return best;
}

}  // namespace avp
