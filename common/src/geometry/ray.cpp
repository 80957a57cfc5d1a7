#include "avp/geometry/ray.hpp"

#include <cmath>

namespace avp {

std::optional<double> intersect(const Ray& ray, const Vec2& a, const Vec2& b) {
  // Solve origin + t d = a + s (b - a), t >= 0, s in [0, 1].
  const Vec2 e = b - a;
  const Vec2 w = a - ray.origin;
  const double denom = ray.direction.x() * e.y() - ray.direction.y() * e.x();
  if (std::abs(denom) < 1e-12) {
    // Parallel: only a collinear segment can be met, at its nearer end point.
    if (std::abs(w.x() * ray.direction.y() - w.y() * ray.direction.x()) > 1e-12) return std::nullopt;
    const double ta = w.dot(ray.direction);
    const double tb = (b - ray.origin).dot(ray.direction);
    if (ta < 0.0 && tb < 0.0) return std::nullopt;
    if (ta < 0.0 || tb < 0.0) return 0.0;  // the origin lies on the segment
    return std::min(ta, tb);
  }
  const double t = (w.x() * e.y() - w.y() * e.x()) / denom;
  const double s = (w.x() * ray.direction.y() - w.y() * ray.direction.x()) / denom;
  if (t < 0.0 || s < 0.0 || s > 1.0) return std::nullopt;
  return t;
}

std::optional<double> intersect(const Ray& ray, const Vec2& centre, double radius) {
  const Vec2 oc = ray.origin - centre;
  const double c = oc.squaredNorm() - radius * radius;
  if (c <= 0.0) return 0.0;
  const double b = oc.dot(ray.direction);
  if (b > 0.0) return std::nullopt;  // pointing away and outside
  const double disc = b * b - c;
  if (disc < 0.0) return std::nullopt;
  return -b - std::sqrt(disc);
}

}  // namespace avp
