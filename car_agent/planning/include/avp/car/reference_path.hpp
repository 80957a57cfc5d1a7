#pragma once

#include <vector>

#include "avp/geometry/polyline.hpp"
#include "avp/geometry/pose2.hpp"

namespace avp::car {

// One pose of an itinerary with what the lane it lies on allows: the speed
// limit, the drivable width about the lane's centre line, and how far right
// of it a car keeps (a quarter of the width on a two-way aisle: its own half).
struct LaneWaypoint {
  Pose2 pose;  // heading: direction of travel
  double speed_limit = 1.0;
  double width = 3.0;
  double keep_right_m = 0.0;
};

// The line a car follows along its itinerary (docs/design.md, Lane planner):
// the waypoints moved to the side the car keeps, their corners rounded by
// circular arcs of at least `min_radius` where the segments leave room for
// them (curvature at most 1 / min_radius there), resampled every `step_m`.
// A car's place along it is its arc length s; d is its offset, left positive.
class ReferencePath {
 public:
  struct Point {
    Vec2 position;
    double heading = 0.0;
    double curvature = 0.0;    // 1/m, left positive
    double speed_limit = 1.0;  // m/s
    double left_m = 1.5;       // drivable room left of the line
    double right_m = 1.5;      // and right of it
  };
  struct Frenet {
    double s = 0.0;
    double d = 0.0;              // left positive
    double heading_error = 0.0;  // the pose's heading less the line's
  };

  ReferencePath() = default;
  ReferencePath(const std::vector<LaneWaypoint>& waypoints, double min_radius, double step_m = 0.25);

  bool empty() const { return points_.size() < 2; }
  double length() const { return s_.empty() ? 0.0 : s_.back(); }
  double step() const { return step_; }
  // Interpolated at s (clamped to the path).
  Point at(double s) const;
  // The pose `d` left of the line at s, on the line's heading.
  Pose2 offsetPose(double s, double d) const;
  // The middle of the drivable width along the path, and the least half
  // width about it: where the car's rear axle may go off the line.
  Polyline drivableMiddle() const;
  double drivableHalfWidth() const;
  // The nearest point of the line to `pose` with s in [from_s, from_s + window_m].
  Frenet project(const Pose2& pose, double from_s = 0.0, double window_m = 1e9) const;

 private:
  std::vector<Point> points_;
  std::vector<double> s_;
  double step_ = 0.25;
};

}  // namespace avp::car
