#include "avp/geometry/segment.hpp"

#include <algorithm>

namespace avp {

double cross(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

namespace {

int orientation(const Vec2& a, const Vec2& b, const Vec2& c) {
  // A relative tolerance keeps collinear map coordinates (integers, halves)
  // collinear despite rounding.
  const double scale = std::max({(b - a).squaredNorm(), (c - a).squaredNorm(), 1.0});
  const double value = cross(a, b, c);
  if (std::abs(value) <= 1e-12 * scale) return 0;
  return value > 0 ? 1 : -1;
}

bool onSegment(const Vec2& p, const Vec2& s0, const Vec2& s1) {
  return p.x() >= std::min(s0.x(), s1.x()) - 1e-12 && p.x() <= std::max(s0.x(), s1.x()) + 1e-12 &&
         p.y() >= std::min(s0.y(), s1.y()) - 1e-12 && p.y() <= std::max(s0.y(), s1.y()) + 1e-12;
}

}  // namespace

bool segmentsIntersect(const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1) {
  const int o1 = orientation(a0, a1, b0);
  const int o2 = orientation(a0, a1, b1);
  const int o3 = orientation(b0, b1, a0);
  const int o4 = orientation(b0, b1, a1);
  if (o1 != o2 && o3 != o4) return true;
  if (o1 == 0 && onSegment(b0, a0, a1)) return true;
  if (o2 == 0 && onSegment(b1, a0, a1)) return true;
  if (o3 == 0 && onSegment(a0, b0, b1)) return true;
  if (o4 == 0 && onSegment(a1, b0, b1)) return true;
  return false;
}

double projectOntoSegment(const Vec2& p, const Vec2& s0, const Vec2& s1) {
  const Vec2 d = s1 - s0;
  const double len2 = d.squaredNorm();
  if (len2 == 0.0) return 0.0;
  return std::clamp((p - s0).dot(d) / len2, 0.0, 1.0);
}

double distancePointToSegment(const Vec2& p, const Vec2& s0, const Vec2& s1) {
  const double t = projectOntoSegment(p, s0, s1);
  return (p - (s0 + t * (s1 - s0))).norm();
}

}  // namespace avp
