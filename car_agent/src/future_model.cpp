#include "avp/car/future_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace avp::car {

namespace {

double segmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

double angleLerp(double a, double b, double s) { return a + s * std::remainder(b - a, 2.0 * M_PI); }

}  // namespace

DiscCover DiscCover::ofBox(double length, double width, double centre_ahead, int discs, double margin) {
  DiscCover c;
  discs = std::max(1, discs);
  const double slice = length / discs;
  c.radius = std::hypot(0.5 * slice, 0.5 * width) + margin;
  for (int i = 0; i < discs; ++i) c.centres.emplace_back(centre_ahead - 0.5 * length + (i + 0.5) * slice, 0.0);
  for (const Vec2& p : c.centres) c.bound = std::max(c.bound, p.norm() + c.radius);
  return c;
}

DiscCover DiscCover::ofDisc(double radius) {
  DiscCover c;
  c.centres.push_back(Vec2::Zero());
  c.radius = radius;
  c.bound = radius;
  return c;
}

DiscCover carCover(const VehicleParams& params, double margin, int discs) {
  return DiscCover::ofBox(params.length, params.width, 0.5 * params.length - params.rear_overhang, discs, margin);
}

Pose2 PredictedObstacle::poseAt(double t) const {
  if (path.empty()) return Pose2();
  if (t <= path.front().t) return path.front().pose;
  if (t >= path.back().t) return path.back().pose;
  const auto it = std::upper_bound(path.begin(), path.end(), t, [](double v, const TimedPose& p) { return v < p.t; });
  const TimedPose& b = *it;
  const TimedPose& a = *(it - 1);
  const double s = (t - a.t) / (b.t - a.t);
  const Vec2 p = a.pose.translation() + s * (b.pose.translation() - a.pose.translation());
  return Pose2(p.x(), p.y(), angleLerp(a.pose.heading(), b.pose.heading(), s));
}

FutureModel::FutureModel(StaticObstacleField field, DiscCover car) : field_(std::move(field)), car_(std::move(car)) {}

void FutureModel::setMovingObstacles(std::vector<PredictedObstacle> obstacles) { moving_ = std::move(obstacles); }

void FutureModel::setOccupiedPoints(std::vector<Vec2> points, double radius) {
  points_ = std::move(points);
  point_radius_ = radius;
}

double FutureModel::staticClearance(const Pose2& rear_axle) const {
  ++static_checks;
  double gap = std::numeric_limits<double>::infinity();
  for (const Vec2& c : car_.centres) gap = std::min(gap, field_.clearance(rear_axle.transformPoint(c)) - car_.radius);
  if (!points_.empty()) {
    const Vec2 o = rear_axle.translation();
    for (const Vec2& p : points_) {
      if ((p - o).norm() > car_.bound + point_radius_ + gap) continue;
      for (const Vec2& c : car_.centres) {
        gap = std::min(gap, (rear_axle.transformPoint(c) - p).norm() - car_.radius - point_radius_);
      }
    }
  }
  return gap;
}

bool FutureModel::collidesStatic(const Pose2& rear_axle) const {
  ++static_checks;
  for (const Vec2& c : car_.centres) {
    if (field_.clearance(rear_axle.transformPoint(c)) <= car_.radius) return true;
  }
  if (!points_.empty()) return staticClearance(rear_axle) <= 0.0;
  return false;
}

double FutureModel::movingClearance(const Pose2& rear_axle, double t) const {
  double gap = std::numeric_limits<double>::infinity();
  const Vec2 o = rear_axle.translation();
  for (const PredictedObstacle& m : moving_) {
    ++moving_checks;
    const Pose2 pose = m.poseAt(t);
    const double reach = car_.radius + m.body.radius + m.spreadAt(t);
    const double centres = (pose.translation() - o).norm();
    if (centres - car_.bound - m.body.bound - m.spreadAt(t) > gap) continue;
    for (const Vec2& b : m.body.centres) {
      const Vec2 q = pose.transformPoint(b);
      for (const Vec2& c : car_.centres) gap = std::min(gap, (rear_axle.transformPoint(c) - q).norm() - reach);
    }
  }
  return gap;
}

bool FutureModel::collidesMoving(const Pose2& rear_axle, double t) const {
  const Vec2 o = rear_axle.translation();
  for (const PredictedObstacle& m : moving_) {
    ++moving_checks;
    const Pose2 pose = m.poseAt(t);
    const double spread = m.spreadAt(t);
    if ((pose.translation() - o).squaredNorm() > std::pow(car_.bound + m.body.bound + spread, 2)) continue;
    const double reach2 = std::pow(car_.radius + m.body.radius + spread, 2);
    for (const Vec2& b : m.body.centres) {
      const Vec2 q = pose.transformPoint(b);
      for (const Vec2& c : car_.centres) {
        if ((rear_axle.transformPoint(c) - q).squaredNorm() < reach2) return true;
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
    ++moving_checks;
    const double spread = m.spreadAt(t1);  // the largest over [t0, t1]
    const double reach = car_.radius + m.body.radius + spread;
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
      if (segmentDistance(o, a0, a1) > car_.bound + m.body.bound + spread) continue;
      for (const Vec2& b : m.body.centres) {
        const Vec2 q0 = corners[i].transformPoint(b), q1 = corners[i + 1].transformPoint(b);
        for (const Vec2& d : discs) {
          if (segmentDistance(d, q0, q1) < reach) return true;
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
