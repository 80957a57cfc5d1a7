#pragma once

#include <array>

#include "avp/geometry/polygon.hpp"
#include "avp/geometry/pose2.hpp"

namespace avp {

// A rectangle of `length` along its pose's heading and `width` across,
// centred on the pose.
class OrientedBox {
 public:
  OrientedBox() = default;
  OrientedBox(const Pose2& centre, double length, double width);

  const Pose2& pose() const { return pose_; }
  double length() const { return length_; }
  double width() const { return width_; }
  double area() const { return length_ * width_; }

  // Counter-clockwise, starting at the rear right corner.
  std::array<Vec2, 4> corners() const;
  Polygon toPolygon() const;

  bool contains(const Vec2& p) const;
  // Separating-axis test; boxes that only touch intersect.
  bool intersects(const OrientedBox& other) const;
  bool intersects(const Polygon& polygon) const;

  // The same box with `margin` removed from every side (negative grows it).
  OrientedBox shrunk(double margin) const;

 private:
  Pose2 pose_;
  double length_ = 0.0;
  double width_ = 0.0;
};

}  // namespace avp
