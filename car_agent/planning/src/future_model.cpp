#include "avp/car/future_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "avp/geometry/segment.hpp"

namespace avp::car {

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
