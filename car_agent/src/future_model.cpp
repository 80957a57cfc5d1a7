#include "avp/car/future_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "avp/geometry/segment.hpp"

namespace avp::car {

namespace {

double angleLerp(double a, double b, double s) { return a + s * std::remainder(b - a, 2.0 * M_PI); }

}  // namespace

DiscCover DiscCover::ofBox(double length, double width, double centre_ahead, double end_inset, double margin) {
  DiscCover c;
  const double half_w = 0.5 * width;
  const double e = std::clamp(end_inset, 1e-3, 0.5 * length);
  const double back = centre_ahead - 0.5 * length;
  const auto add = [&](double x, double r) {
    c.centres.emplace_back(x, 0.0);
    c.radii.push_back(r + margin);
  };
  // The end discs cover the full width over [end - 2e, end] (their chord at
  // the sides is 2e long).
  const double r_end = std::hypot(e, half_w);
  add(back + e, r_end);
  const double gap = length - 4.0 * e;  // left between the end discs' full-width stretches
  if (gap > 0.0) {
    const int k = static_cast<int>(std::ceil(gap / 0.9));
    const double slice = gap / k;
    for (int i = 0; i < k; ++i) add(back + 2.0 * e + (i + 0.5) * slice, std::hypot(0.5 * slice, half_w));
  }
  if (length > 2.0 * e) add(back + length - e, r_end);
  for (std::size_t i = 0; i < c.centres.size(); ++i) c.bound = std::max(c.bound, c.centres[i].norm() + c.radii[i]);
  return c;
}

DiscCover DiscCover::ofDisc(double radius) {
  DiscCover c;
  c.centres.push_back(Vec2::Zero());
  c.radii.push_back(radius);
  c.bound = radius;
  return c;
}

DiscCover carCover(const VehicleParams& params, double margin, double end_inset) {
  return DiscCover::ofBox(params.length, params.width, params.centreAhead(), end_inset, margin);
}

namespace {

// The path samples either side of t and how far t is from the first to the
// second; one sample twice where t is at or beyond an end of the path.
struct Bracket {
  const TimedPose& a;
  const TimedPose& b;
  double s;
};

Bracket bracket(const std::vector<TimedPose>& path, double t) {
  if (t <= path.front().t) return {path.front(), path.front(), 0.0};
  if (t >= path.back().t) return {path.back(), path.back(), 0.0};
  const auto it = std::upper_bound(path.begin(), path.end(), t, [](double v, const TimedPose& p) { return v < p.t; });
  return {*(it - 1), *it, (t - (it - 1)->t) / (it->t - (it - 1)->t)};
}

Vec2 lerp(const Bracket& k) {
  return k.a.pose.translation() + k.s * (k.b.pose.translation() - k.a.pose.translation());
}

}  // namespace

Pose2 PredictedObstacle::poseAt(double t) const {
  if (path.empty()) return Pose2();
  const Bracket k = bracket(path, t);
  if (&k.a == &k.b) return k.a.pose;
  return Pose2(lerp(k), angleLerp(k.a.pose.heading(), k.b.pose.heading(), k.s));
}

Vec2 PredictedObstacle::positionAt(double t) const {
  if (path.empty()) return Vec2::Zero();
  const Bracket k = bracket(path, t);
  return &k.a == &k.b ? k.a.pose.translation() : lerp(k);
}

FutureModel::FutureModel(StaticObstacleField field, DiscCover car) : field_(std::move(field)), car_(std::move(car)) {}

void FutureModel::setMovingObstacles(std::vector<PredictedObstacle> obstacles) { moving_ = std::move(obstacles); }

void FutureModel::setOccupiedPoints(std::vector<Vec2> points, double radius) {
  buckets_ = PointBuckets(points);
  points_ = std::move(points);
  point_radius_ = radius;
}

double FutureModel::fieldClearance(const Pose2& rear_axle) const {
  double gap = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < car_.centres.size(); ++i) {
    gap = std::min(gap, field_.clearance(rear_axle.transformPoint(car_.centres[i])) - car_.radii[i]);
  }
  return gap;
}

double FutureModel::staticClearance(const Pose2& rear_axle) const {
  return lowerByPoints(rear_axle, fieldClearance(rear_axle));
}

double FutureModel::staticClearanceWithSlack(const Pose2& rear_axle) const {
  // min(gap, points' gap + slack), the points searched only as far as they matter.
  return lowerByPoints(rear_axle, fieldClearance(rear_axle) + field_slack_ - static_slack_) + static_slack_;
}

double FutureModel::pointClearance(const Pose2& rear_axle) const {
  return lowerByPoints(rear_axle, 5.0);  // farther does not matter here
}

double FutureModel::lowerByPoints(const Pose2& rear_axle, double gap) const {
  // Only points nearer than the gap found so far can lower it.
  for (std::size_t i = 0; i < car_.centres.size() && !buckets_.empty(); ++i) {
    const double reach = gap + car_.radii[i] + point_radius_;
    if (reach <= 0.0) continue;
    gap = std::min(gap, buckets_.nearestWithin(rear_axle.transformPoint(car_.centres[i]), reach) - car_.radii[i] -
                            point_radius_);
  }
  return gap;
}

bool FutureModel::collidesStatic(const Pose2& rear_axle, double speed) const {
  const double extra = speed_margin_ * std::abs(speed);
  for (std::size_t i = 0; i < car_.centres.size(); ++i) {
    if (field_.clearance(rear_axle.transformPoint(car_.centres[i])) <= car_.radii[i] + extra - field_slack_) return true;
  }
  for (std::size_t i = 0; i < car_.centres.size() && !buckets_.empty(); ++i) {
    const double reach = car_.radii[i] + point_radius_ + extra - static_slack_;
    if (reach > 0.0 && buckets_.anyWithin(rear_axle.transformPoint(car_.centres[i]), reach)) return true;
  }
  return false;
}

double FutureModel::movingClearance(const Pose2& rear_axle, double t) const {
  return closestMovingObstacle(rear_axle, t).second;
}

std::pair<const PredictedObstacle*, double> FutureModel::closestMovingObstacle(const Pose2& rear_axle,
                                                                               double t) const {
  double gap = std::numeric_limits<double>::infinity();
  const PredictedObstacle* closest = nullptr;
  const Vec2 o = rear_axle.translation();
  for (const PredictedObstacle& m : moving_) {
    const double spread = m.spreadAt(t);
    const double centres = (m.positionAt(t) - o).norm();
    if (centres - car_.bound - m.body.bound - spread > gap) continue;
    const Pose2 pose = m.poseAt(t);
    for (std::size_t j = 0; j < m.body.centres.size(); ++j) {
      const Vec2 q = pose.transformPoint(m.body.centres[j]);
      for (std::size_t i = 0; i < car_.centres.size(); ++i) {
        const double g = (rear_axle.transformPoint(car_.centres[i]) - q).norm() - car_.radii[i] - m.body.radii[j] - spread;
        if (g < gap) {
          gap = g;
          closest = &m;
        }
      }
    }
  }
  return {closest, gap};
}

bool FutureModel::collidesMoving(const Pose2& rear_axle, double t, double speed) const {
  const Vec2 o = rear_axle.translation();
  for (const PredictedObstacle& m : moving_) {
    const double spread = m.spreadAt(t) + speed_margin_ * std::abs(speed);
    if ((m.positionAt(t) - o).squaredNorm() > std::pow(car_.bound + m.body.bound + spread, 2)) continue;
    const Pose2 pose = m.poseAt(t);
    for (std::size_t j = 0; j < m.body.centres.size(); ++j) {
      const Vec2 q = pose.transformPoint(m.body.centres[j]);
      for (std::size_t i = 0; i < car_.centres.size(); ++i) {
        const double reach = car_.radii[i] + m.body.radii[j] + spread;
        if ((rear_axle.transformPoint(car_.centres[i]) - q).squaredNorm() < reach * reach) return true;
      }
    }
  }
  return false;
}

bool FutureModel::collidesStanding(const Pose2& rear_axle, double t0, double t1) const {
  std::vector<Vec2> discs;
  discs.reserve(car_.centres.size());
  for (const Vec2& c : car_.centres) discs.push_back(rear_axle.transformPoint(c));
  const Vec2 o = rear_axle.translation();
  for (const PredictedObstacle& m : moving_) {
    const double spread = m.spreadAt(t1);  // the largest over [t0, t1]
    // Pieces of the path over [t0, t1]: from the pose at t0, through every
    // sample inside, to the pose at t1; each piece moves the body's discs on
    // straight lines (exact for walkers; the chord of a turn for cars).
    std::vector<Pose2> corners{m.poseAt(t0)};
    for (const TimedPose& p : m.path) {
      if (p.t > t0 && p.t < t1) corners.push_back(p.pose);
    }
    corners.push_back(m.poseAt(t1));
    for (std::size_t i = 0; i + 1 < corners.size(); ++i) {
      const Vec2 a0 = corners[i].translation(), a1 = corners[i + 1].translation();
      if (distancePointToSegment(o, a0, a1) > car_.bound + m.body.bound + spread) continue;
      for (std::size_t j = 0; j < m.body.centres.size(); ++j) {
        const Vec2 q0 = corners[i].transformPoint(m.body.centres[j]), q1 = corners[i + 1].transformPoint(m.body.centres[j]);
        for (std::size_t k = 0; k < discs.size(); ++k) {
          if (distancePointToSegment(discs[k], q0, q1) < car_.radii[k] + m.body.radii[j] + spread) return true;
        }
      }
    }
  }
  return false;
}

double FutureModel::clearance(const Pose2& rear_axle, double t) const {
  return std::min(staticClearance(rear_axle), movingClearance(rear_axle, t));
}

}  // namespace avp::car
