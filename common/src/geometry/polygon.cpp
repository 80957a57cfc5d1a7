#include "avp/geometry/polygon.hpp"

#include <algorithm>
#include <limits>

#include "avp/geometry/segment.hpp"

namespace avp {

Polygon::Polygon(std::vector<Vec2> vertices) : vertices_(std::move(vertices)) {}

double Polygon::signedArea() const {
  double twice = 0.0;
  for (std::size_t i = 0, n = vertices_.size(); i < n; ++i) {
    const Vec2& a = vertices_[i];
    const Vec2& b = vertices_[(i + 1) % n];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * twice;
}

double Polygon::area() const { return std::abs(signedArea()); }

Eigen::AlignedBox2d Polygon::boundingBox() const {
  Eigen::AlignedBox2d box;
  for (const Vec2& v : vertices_) box.extend(v);
  return box;
}

bool Polygon::isSimple() const {
  const std::size_t n = vertices_.size();
  if (n < 3 || area() <= 0.0) return false;
  for (std::size_t i = 0; i < n; ++i) {
    if (vertices_[i] == vertices_[(i + 1) % n]) return false;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a0 = vertices_[i];
    const Vec2& a1 = vertices_[(i + 1) % n];
    for (std::size_t j = i + 1; j < n; ++j) {
      const bool adjacent = j == i + 1 || (i == 0 && j == n - 1);
      if (adjacent) continue;
      if (segmentsIntersect(a0, a1, vertices_[j], vertices_[(j + 1) % n])) return false;
    }
  }
  return true;
}

double Polygon::boundaryDistanceTo(const Vec2& p) const {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0, n = vertices_.size(); i < n; ++i) {
    best = std::min(best, distancePointToSegment(p, vertices_[i], vertices_[(i + 1) % n]));
  }
  return best;
}

bool Polygon::contains(const Vec2& p) const {
  if (vertices_.size() < 3) return false;
  if (boundaryDistanceTo(p) <= 1e-12) return true;
  // Crossing number: count edges that straddle the horizontal ray from p.
  bool inside = false;
  for (std::size_t i = 0, n = vertices_.size(), j = n - 1; i < n; j = i++) {
    const Vec2& a = vertices_[i];
    const Vec2& b = vertices_[j];
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x_at = a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (p.x() < x_at) inside = !inside;
    }
  }
  return inside;
}

bool Polygon::intersects(const Polygon& other) const {
  if (vertices_.empty() || other.vertices_.empty()) return false;
  if (!boundingBox().intersects(other.boundingBox())) return false;
  for (std::size_t i = 0, n = vertices_.size(); i < n; ++i) {
    for (std::size_t j = 0, m = other.vertices_.size(); j < m; ++j) {
      if (segmentsIntersect(vertices_[i], vertices_[(i + 1) % n], other.vertices_[j],
                            other.vertices_[(j + 1) % m])) {
        return true;
      }
    }
  }
  // No boundary crossing: either disjoint or one lies inside the other.
  return contains(other.vertices_.front()) || other.contains(vertices_.front());
}

double Polygon::distanceTo(const Vec2& p) const { return contains(p) ? 0.0 : boundaryDistanceTo(p); }

Polygon Polygon::transformed(const Pose2& pose) const {
  std::vector<Vec2> out;
  out.reserve(vertices_.size());
  for (const Vec2& v : vertices_) out.push_back(pose.transformPoint(v));
  return Polygon(std::move(out));
}

}  // namespace avp
