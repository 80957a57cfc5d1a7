#include "avp/geometry/oriented_box.hpp"

#include <cmath>

namespace avp {

OrientedBox::OrientedBox(const Pose2& centre, double length, double width)
    : pose_(centre), length_(length), width_(width) {}

std::array<Vec2, 4> OrientedBox::corners() const {
  const double hl = 0.5 * length_;
  const double hw = 0.5 * width_;
  const Vec2 along = hl * pose_.direction();
  const Vec2 across = hw * Vec2(-pose_.direction().y(), pose_.direction().x());
  const Vec2& c = pose_.translation();
  return {c - along - across, c + along - across, c + along + across, c - along + across};
}

Polygon OrientedBox::toPolygon() const {
  const auto c = corners();
  return Polygon({c.begin(), c.end()});
}

bool OrientedBox::contains(const Vec2& p) const {
  const Vec2 local = pose_.inverseTransformPoint(p);
  constexpr double kEps = 1e-12;
  return std::abs(local.x()) <= 0.5 * length_ + kEps && std::abs(local.y()) <= 0.5 * width_ + kEps;
}

bool OrientedBox::intersects(const OrientedBox& other) const {
  // Separating axis theorem: for two rectangles the candidate axes are the
  // four edge normals.
  const auto a = corners();
  const auto b = other.corners();
  const Vec2 axes[4] = {pose_.direction(), Vec2(-pose_.direction().y(), pose_.direction().x()),
                        other.pose_.direction(), Vec2(-other.pose_.direction().y(), other.pose_.direction().x())};
  for (const Vec2& axis : axes) {
    double a_min = a[0].dot(axis), a_max = a_min;
    double b_min = b[0].dot(axis), b_max = b_min;
    for (int i = 1; i < 4; ++i) {
      a_min = std::min(a_min, a[i].dot(axis));
      a_max = std::max(a_max, a[i].dot(axis));
      b_min = std::min(b_min, b[i].dot(axis));
      b_max = std::max(b_max, b[i].dot(axis));
    }
    constexpr double kEps = 1e-12;
    if (a_max < b_min - kEps || b_max < a_min - kEps) return false;
  }
  return true;
}

bool OrientedBox::intersects(const Polygon& polygon) const { return toPolygon().intersects(polygon); }

OrientedBox OrientedBox::shrunk(double margin) const {
  return {pose_, std::max(0.0, length_ - 2.0 * margin), std::max(0.0, width_ - 2.0 * margin)};
}

}  // namespace avp
