#include "avp/car/point_buckets.hpp"

#include <algorithm>
#include <cmath>

namespace avp::car {

PointBuckets::PointBuckets(const std::vector<Vec2>& points, double bucket_m) : bucket_(bucket_m) {
  if (points.empty()) return;
  Eigen::AlignedBox2d box;
  for (const Vec2& p : points) box.extend(p);
  origin_ = box.min();
  nx_ = static_cast<int>(std::floor(box.sizes().x() / bucket_)) + 1;
  ny_ = static_cast<int>(std::floor(box.sizes().y() / bucket_)) + 1;
  const auto bucketOf = [&](const Vec2& p) {
    const int x = std::min(nx_ - 1, static_cast<int>((p.x() - origin_.x()) / bucket_));
    const int y = std::min(ny_ - 1, static_cast<int>((p.y() - origin_.y()) / bucket_));
    return static_cast<std::size_t>(y) * nx_ + x;
  };
  // A counting sort into the buckets.
  start_.assign(static_cast<std::size_t>(nx_) * ny_ + 1, 0);
  for (const Vec2& p : points) ++start_[bucketOf(p) + 1];
  for (std::size_t b = 1; b < start_.size(); ++b) start_[b] += start_[b - 1];
  std::vector<std::uint32_t> next(start_.begin(), start_.end() - 1);
  points_.resize(points.size());
  for (const Vec2& p : points) points_[next[bucketOf(p)]++] = p;
}

template <typename Visit>
void PointBuckets::visit(const Vec2& c, double r, Visit&& f) const {
  if (points_.empty() || !(r >= 0.0)) return;
  const int x0 = std::max(0, static_cast<int>(std::floor((c.x() - r - origin_.x()) / bucket_)));
  const int y0 = std::max(0, static_cast<int>(std::floor((c.y() - r - origin_.y()) / bucket_)));
  const int x1 = std::min(nx_ - 1, static_cast<int>(std::floor((c.x() + r - origin_.x()) / bucket_)));
  const int y1 = std::min(ny_ - 1, static_cast<int>(std::floor((c.y() + r - origin_.y()) / bucket_)));
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const std::size_t b = static_cast<std::size_t>(y) * nx_ + x;
      for (std::uint32_t i = start_[b]; i < start_[b + 1]; ++i) {
        if (!f(points_[i])) return;
      }
    }
  }
}

bool PointBuckets::anyWithin(const Vec2& c, double r) const {
  bool found = false;
  visit(c, r, [&](const Vec2& p) {
    found = (p - c).squaredNorm() <= r * r;
    return !found;
  });
  return found;
}

double PointBuckets::nearestWithin(const Vec2& c, double r) const {
  double best = r;
  visit(c, r, [&](const Vec2& p) {
    best = std::min(best, (p - c).norm());
    return true;
  });
  return best;
}

}  // namespace avp::car
