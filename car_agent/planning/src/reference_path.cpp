#include "avp/car/reference_path.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace avp::car {
namespace {

struct Corner {
  Vec2 p;
  std::size_t waypoint;  // whose lane attributes the point carries
};

// Each corner replaced by a circular arc of `radius` tangent to both
// segments, where half of each segment leaves room for its tangents
// (otherwise the corner stays: the rest is the car's steering).
std::vector<Corner> rounded(const std::vector<Corner>& in, double radius, double spacing) {
  if (in.size() < 3) return in;
  std::vector<Corner> out{in.front()};
  for (std::size_t i = 1; i + 1 < in.size(); ++i) {
    const Vec2 a = in[i - 1].p, c = in[i].p, b = in[i + 1].p;
    const double la = (c - a).norm(), lb = (b - c).norm();
    if (la < 1e-9 || lb < 1e-9) continue;
    const Vec2 u = (c - a) / la, w = (b - c) / lb;
    const double turn = std::acos(std::clamp(u.dot(w), -1.0, 1.0));
    const double tangent = radius * std::tan(0.5 * turn);
    if (turn < 1e-4 || turn > M_PI - 1e-3 || tangent > 0.5 * std::min(la, lb)) {
      out.push_back(in[i]);
      continue;
    }
    const Vec2 start = c - u * tangent;
    const double side = u.x() * w.y() - u.y() * w.x() > 0.0 ? 1.0 : -1.0;  // left turn: +1
    const Vec2 centre = start + side * radius * Vec2(-u.y(), u.x());
    const double a0 = std::atan2(start.y() - centre.y(), start.x() - centre.x());
    const int n = std::max(2, static_cast<int>(std::ceil(radius * turn / spacing)));
    for (int k = 0; k <= n; ++k) {
      const double angle = a0 + side * turn * k / n;
      out.push_back({centre + radius * Vec2(std::cos(angle), std::sin(angle)), k * 2 < n ? in[i - 1].waypoint : in[i].waypoint});
    }
  }
  out.push_back(in.back());
  return out;
}

}  // namespace

ReferencePath::ReferencePath(const std::vector<LaneWaypoint>& waypoints, double min_radius, double step_m)
    : step_(step_m) {
  // The lane's centre line where the car keeps, without repeated points.
  std::vector<Corner> corners;
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const Pose2& w = waypoints[i].pose;
    const Vec2 p = w.translation() + waypoints[i].keep_right_m * Vec2(std::sin(w.heading()), -std::cos(w.heading()));
    if (!corners.empty() && (p - corners.back().p).norm() < 1e-3) continue;
    corners.push_back({p, i});
  }
  if (corners.size() < 2) return;
  corners = rounded(corners, min_radius, std::min(step_m, 0.5));
  // Resampled every step_m along the rounded chain.
  std::vector<double> chain_s{0.0};
  for (std::size_t i = 1; i < corners.size(); ++i) chain_s.push_back(chain_s.back() + (corners[i].p - corners[i - 1].p).norm());
  const double total = chain_s.back();
  const int n = std::max(1, static_cast<int>(std::ceil(total / step_m)));
  std::size_t seg = 0;
  for (int k = 0; k <= n; ++k) {
    const double s = total * k / n;
    while (seg + 2 < corners.size() && chain_s[seg + 1] < s) ++seg;
    while (seg + 1 < corners.size() && chain_s[seg + 1] - chain_s[seg] < 1e-12) ++seg;
    const double len = std::max(1e-12, chain_s[seg + 1] - chain_s[seg]);
    const double u = std::clamp((s - chain_s[seg]) / len, 0.0, 1.0);
    const Vec2 p = corners[seg].p + u * (corners[seg + 1].p - corners[seg].p);
    const LaneWaypoint& lane = waypoints[u < 0.5 ? corners[seg].waypoint : corners[seg + 1].waypoint];
    Point point;
    point.position = p;
    point.speed_limit = lane.speed_limit;
    point.left_m = 0.5 * lane.width + lane.keep_right_m;
    point.right_m = 0.5 * lane.width - lane.keep_right_m;
    points_.push_back(point);
    s_.push_back(s);
  }
  // Headings from the resampled chain, curvature from their change.
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = std::min(points_.size() - 1, i + 1);
    const Vec2 d = points_[b].position - points_[a].position;
    points_[i].heading = std::atan2(d.y(), d.x());
  }
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = std::min(points_.size() - 1, i + 1);
    if (b > a) points_[i].curvature = normalizeAngle(points_[b].heading - points_[a].heading) / (s_[b] - s_[a]);
  }
}

ReferencePath::Point ReferencePath::at(double s) const {
  if (points_.empty()) return {};
  s = std::clamp(s, 0.0, length());
  const std::size_t i = std::min(points_.size() - 2, static_cast<std::size_t>(std::upper_bound(s_.begin(), s_.end(), s) - s_.begin()) - 1);
  const double u = (s - s_[i]) / std::max(1e-12, s_[i + 1] - s_[i]);
  const Point& a = points_[i];
  const Point& b = points_[i + 1];
  Point p = u < 0.5 ? a : b;
  p.position = a.position + u * (b.position - a.position);
  p.heading = a.heading + u * normalizeAngle(b.heading - a.heading);
  p.curvature = a.curvature + u * (b.curvature - a.curvature);
  return p;
}

Pose2 ReferencePath::offsetPose(double s, double d) const {
  const Point p = at(s);
  return Pose2(p.position + d * Vec2(-std::sin(p.heading), std::cos(p.heading)), p.heading);
}

Polyline ReferencePath::drivableMiddle() const {
  std::vector<Vec2> points;
  for (const Point& p : points_) {
    points.push_back(p.position + 0.5 * (p.left_m - p.right_m) * Vec2(-std::sin(p.heading), std::cos(p.heading)));
  }
  return Polyline(std::move(points));
}

double ReferencePath::drivableHalfWidth() const {
  double least = std::numeric_limits<double>::infinity();
  for (const Point& p : points_) least = std::min(least, 0.5 * (p.left_m + p.right_m));
  return points_.empty() ? 0.0 : least;
}

ReferencePath::Frenet ReferencePath::project(const Pose2& pose, double from_s, double window_m) const {
  Frenet best;
  double best_d2 = std::numeric_limits<double>::infinity();
  const Vec2 q = pose.translation();
  const auto first = std::upper_bound(s_.begin(), s_.end(), from_s);
  for (std::size_t i = first == s_.begin() ? 0 : static_cast<std::size_t>(first - s_.begin()) - 1; i + 1 < points_.size(); ++i) {
    if (s_[i] > from_s + window_m) break;
    const Vec2 a = points_[i].position, ab = points_[i + 1].position - a;
    const double u = std::clamp((q - a).dot(ab) / std::max(1e-12, ab.squaredNorm()), 0.0, 1.0);
    const Vec2 foot = a + u * ab;
    const double d2 = (q - foot).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best.s = s_[i] + u * (s_[i + 1] - s_[i]);
      const Vec2 t = ab.normalized();
      best.d = t.x() * (q - foot).y() - t.y() * (q - foot).x();
    }
  }
  best.heading_error = normalizeAngle(pose.heading() - at(best.s).heading);
  return best;
}

}  // namespace avp::car
