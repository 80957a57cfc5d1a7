#pragma once

#include <cstdint>
#include <vector>

#include "avp/geometry/pose2.hpp"

namespace avp::car {

// Points sorted into square buckets, for "is any point within r of c"
// without visiting the points far from c: the occupied cells the car's
// perception reports, queried by every collision check of the planner.
class PointBuckets {
 public:
  PointBuckets() = default;
  PointBuckets(const std::vector<Vec2>& points, double bucket_m = 1.0);

  bool empty() const { return points_.empty(); }
  // Some point within `r` of `c` (inclusive).
  bool anyWithin(const Vec2& c, double r) const;
  // Min over the points within `r` of c of their distance to c; `r` when none is.
  double nearestWithin(const Vec2& c, double r) const;

 private:
  template <typename Visit>
  void visit(const Vec2& c, double r, Visit&& f) const;

  Vec2 origin_ = Vec2::Zero();
  double bucket_ = 1.0;
  int nx_ = 0;
  int ny_ = 0;
  std::vector<std::uint32_t> start_;  // bucket b holds points_[start_[b], start_[b + 1])
  std::vector<Vec2> points_;          // by bucket
};

}  // namespace avp::car
