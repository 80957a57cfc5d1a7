#pragma once

#include <optional>

#include "avp/geometry/pose2.hpp"

namespace avp {

// A half-line from `origin` along the unit vector `direction`.
struct Ray {
  Vec2 origin;
  Vec2 direction;
};

// Distance along the ray to the closed segment a-b, if the ray meets it
// (a ray running along a collinear segment meets it at its nearer end).
std::optional<double> intersect(const Ray& ray, const Vec2& a, const Vec2& b);

// Distance along the ray to the circle's boundary where the ray enters it; 0
// when the origin is inside.
std::optional<double> intersect(const Ray& ray, const Vec2& centre, double radius);

}  // namespace avp
