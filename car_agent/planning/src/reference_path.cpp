#include "avp/car/reference_path.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace avp::car {
namespace {

struct Corner {
  Vec2 p;
  std::size_t waypoint;  // the waypoint it came from
};

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// The chain from in[from] to in[to] turns `turn` radians over a length
// tighter than `radius` would.
bool tighterThan(const std::vector<Corner>& in, std::size_t from, std::size_t to, double turn, double radius) {
  double length = 0.0;
  for (std::size_t i = from; i < to; ++i) length += (in[i + 1].p - in[i].p).norm();
  return length < radius * turn;
}

// The chain as its straight runs: consecutive segments within `run_tol`
// of one heading form a run, and a run of at least `min_run_m` (or the
// first or last) is straight. What lies between two straight runs (the
// server's arc of waypoints round a corner, a lane's side changing at a
// corner) is replaced by the point where the runs' lines meet, when they
// meet ahead of the first and behind the second within `max_reach_m`, and
// when it turns tighter than `radius` (its length over its turn); else it
// stays as it is (a wide curve is the lane's own). Returns the chain's
// start, those corners and its end (collinear points dropped).
std::vector<Corner> straightened(const std::vector<Corner>& in, double radius, double max_reach_m) {
  constexpr double run_tol = 1.0 * M_PI / 180.0;
  constexpr double min_run_m = 1.5;
  if (in.size() < 3) return in;
  struct Run {
    std::size_t first, last;  // points: the run goes from in[first] to in[last]
    double length;
  };
  std::vector<Run> runs;
  for (std::size_t i = 0; i + 1 < in.size(); ++i) {
    const Vec2 seg = in[i + 1].p - in[i].p;
    const double heading = std::atan2(seg.y(), seg.x());
    if (!runs.empty()) {
      Run& r = runs.back();
      const Vec2 first = in[r.first + 1].p - in[r.first].p;
      if (std::abs(normalizeAngle(heading - std::atan2(first.y(), first.x()))) < run_tol) {
        r.last = i + 1;
        r.length += seg.norm();
        continue;
      }
    }
    runs.push_back({i, i + 1, seg.norm()});
  }
  std::vector<Corner> out{in.front()};
  std::size_t previous = 0;  // the last straight run
  for (std::size_t k = 1; k < runs.size(); ++k) {
    const bool straight = runs[k].length >= min_run_m || k + 1 == runs.size();
    if (!straight) continue;
    const Run& a = runs[previous];
    const Run& b = runs[k];
    const Vec2 pa = in[a.last].p, pb = in[b.first].p;
    const Vec2 ua = (in[a.last].p - in[a.first].p).normalized(), ub = (in[b.last].p - in[b.first].p).normalized();
    const double sin_turn = cross(ua, ub);
    bool joined = false;
    if (b.first == a.last) {
      out.push_back(in[b.first]);  // the runs meet at a point: that is the corner
      joined = true;
    } else if (std::abs(sin_turn) > std::sin(5.0 * M_PI / 180.0) && ua.dot(ub) > -0.9 &&
               tighterThan(in, a.last, b.first, std::acos(std::clamp(ua.dot(ub), -1.0, 1.0)), radius)) {
      const double ta = cross(pb - pa, ub) / sin_turn;  // pa + ta ua = pb + tb ub
      const double tb = cross(pb - pa, ua) / sin_turn;
      if (ta >= -0.05 && tb <= 0.05 && ta <= max_reach_m && -tb <= max_reach_m) {
        out.push_back({pa + ta * ua, in[b.first].waypoint});
        joined = true;
      }
    }
    if (!joined) {
      for (std::size_t i = a.last; i <= b.first; ++i) out.push_back(in[i]);
    }
    previous = k;
  }
  if ((out.back().p - in.back().p).norm() > 1e-9) out.push_back(in.back());
  return out;
}

// Each corner replaced by a circular arc tangent to both segments: of
// `radius`, or as large as the segments leave room for (half of a segment
// between two corners, all of one that ends the chain); a corner with no
// room stays (the rest is the car's steering).
std::vector<Corner> rounded(const std::vector<Corner>& in, double radius, double spacing) {
  if (in.size() < 3) return in;
  std::vector<Corner> out{in.front()};
  for (std::size_t i = 1; i + 1 < in.size(); ++i) {
    const Vec2 a = in[i - 1].p, c = in[i].p, b = in[i + 1].p;
    const double la = (c - a).norm(), lb = (b - c).norm();
    if (la < 1e-9 || lb < 1e-9) continue;
    const Vec2 u = (c - a) / la, w = (b - c) / lb;
    const double turn = std::acos(std::clamp(u.dot(w), -1.0, 1.0));
    const double room = std::min(i == 1 ? la : 0.5 * la, i + 2 == in.size() ? lb : 0.5 * lb);
    const double half_tan = std::tan(0.5 * turn);
    const double r = turn < 1e-4 ? 0.0 : std::min(radius, room / std::max(half_tan, 1e-9));
    const double tangent = r * half_tan;
    if (turn < 1e-4 || turn > M_PI - 1e-3 || tangent < 1e-3) {
      out.push_back(in[i]);
      continue;
    }
    const Vec2 start = c - u * tangent;
    const double side = cross(u, w) > 0.0 ? 1.0 : -1.0;  // left turn: +1
    const Vec2 centre = start + side * r * Vec2(-u.y(), u.x());
    const double a0 = std::atan2(start.y() - centre.y(), start.x() - centre.x());
    const int n = std::max(2, static_cast<int>(std::ceil(r * turn / spacing)));
    for (int k = 0; k <= n; ++k) {
      const double angle = a0 + side * turn * k / n;
      out.push_back({centre + r * Vec2(std::cos(angle), std::sin(angle)), k * 2 < n ? in[i - 1].waypoint : in[i].waypoint});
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
  // The lane's side moved inward shrinks an itinerary's arc round a corner
  // below the car's turning radius: the corners are the runs' meeting
  // points, rounded again (ReferencePath.TurnsAtTheLeastRadiusWhereTheItinerarysArcIsTighter).
  const std::vector<Corner> lane_points = corners;
  corners = rounded(straightened(corners, min_radius, 4.0 * min_radius), min_radius, std::min(step_m, 0.5));
  // Resampled every step_m along the rounded chain; each point takes the
  // lane attributes of the nearest lane point (found going forward).
  std::vector<double> chain_s{0.0};
  for (std::size_t i = 1; i < corners.size(); ++i) chain_s.push_back(chain_s.back() + (corners[i].p - corners[i - 1].p).norm());
  const double total = chain_s.back();
  const int n = std::max(1, static_cast<int>(std::ceil(total / step_m)));
  std::size_t seg = 0, nearest = 0;
  for (int k = 0; k <= n; ++k) {
    const double s = total * k / n;
    while (seg + 2 < corners.size() && chain_s[seg + 1] < s) ++seg;
    while (seg + 1 < corners.size() && chain_s[seg + 1] - chain_s[seg] < 1e-12) ++seg;
    const double len = std::max(1e-12, chain_s[seg + 1] - chain_s[seg]);
    const double u = std::clamp((s - chain_s[seg]) / len, 0.0, 1.0);
    const Vec2 p = corners[seg].p + u * (corners[seg + 1].p - corners[seg].p);
    // The nearest within the next few (the chain goes forward; a local
    // minimum of one step does not hold it).
    for (std::size_t j = nearest + 1; j < std::min(lane_points.size(), nearest + 16); ++j) {
      if ((lane_points[j].p - p).norm() < (lane_points[nearest].p - p).norm()) nearest = j;
    }
    const LaneWaypoint& lane = waypoints[lane_points[nearest].waypoint];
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
