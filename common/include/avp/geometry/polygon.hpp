#pragma once

#include <vector>

#include "avp/geometry/pose2.hpp"

namespace avp {

// A simple polygon; the last vertex joins the first. Either orientation.
class Polygon {
 public:
  Polygon() = default;
  explicit Polygon(std::vector<Vec2> vertices);

  const std::vector<Vec2>& vertices() const { return vertices_; }
  std::size_t size() const { return vertices_.size(); }

  // Positive when counter-clockwise.
  double signedArea() const;
  double area() const;
  Eigen::AlignedBox2d boundingBox() const;

  // No two non-adjacent edges touch and adjacent ones meet only at their
  // shared vertex; at least three vertices and a non-zero area.
  bool isSimple() const;

  // Points on the boundary count as inside.
  bool contains(const Vec2& p) const;
  // Closed sets: polygons that only touch intersect.
  bool intersects(const Polygon& other) const;
  // 0 inside, else the distance to the boundary.
  double distanceTo(const Vec2& p) const;
  double boundaryDistanceTo(const Vec2& p) const;

  Polygon transformed(const Pose2& pose) const;

 private:
  std::vector<Vec2> vertices_;
};

}  // namespace avp
