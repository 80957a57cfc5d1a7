#pragma once

#include <vector>

#include "avp/geometry/pose2.hpp"

namespace avp {

// An open chain of segments, parameterised by arc length s from its start.
class Polyline {
 public:
  struct Projection {
    double arc_length;  // s of the closest point
    double distance;    // from the query point to it
    Vec2 point;
  };

  Polyline() = default;
  explicit Polyline(std::vector<Vec2> points);

  const std::vector<Vec2>& points() const { return points_; }
  std::size_t size() const { return points_.size(); }
  double length() const { return cumulative_.empty() ? 0.0 : cumulative_.back(); }

  // s is clamped to [0, length()].
  Vec2 pointAt(double s) const;
  // Heading of the segment that holds s; a polyline of one point has none (0).
  double headingAt(double s) const;
  Projection project(const Vec2& p) const;

 private:
  std::size_t segmentAt(double s) const;

  std::vector<Vec2> points_;
  std::vector<double> cumulative_;  // arc length at each point
};

}  // namespace avp
