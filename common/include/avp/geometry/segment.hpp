#pragma once

#include "avp/geometry/pose2.hpp"

namespace avp {

// Twice the signed area of triangle (a, b, c): > 0 when c is left of a->b.
double cross(const Vec2& a, const Vec2& b, const Vec2& c);

// Closed segments: touching end points or collinear overlap count.
bool segmentsIntersect(const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1);

double distancePointToSegment(const Vec2& p, const Vec2& s0, const Vec2& s1);

// Parameter t in [0, 1] of the point of segment s0->s1 closest to p.
double projectOntoSegment(const Vec2& p, const Vec2& s0, const Vec2& s1);

}  // namespace avp
