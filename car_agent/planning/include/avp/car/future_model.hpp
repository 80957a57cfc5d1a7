#pragma once

#include <string>
#include <vector>

#include "avp/car/point_buckets.hpp"
#include "avp/car/predicted_obstacle.hpp"
#include "avp/car/static_obstacle_field.hpp"
#include "avp/vehicle/vehicle_params.hpp"

namespace avp::car {

// The model of the future (docs/design.md, Model of the future): static obstacles and
// moving ones with their predictions. One question, asked by the ICS checker
// and the planner alike: does the car (its disc cover) at this pose at this
// time touch anything?
class FutureModel {
 public:
  FutureModel(StaticObstacleField field, DiscCover car);

  void setMovingObstacles(std::vector<PredictedObstacle> obstacles);
  const std::vector<PredictedObstacle>& movingObstacles() const { return moving_; }
  // Extra static obstacle points (occupied cells from perception), each
  // with its radius.
  void setOccupiedPoints(std::vector<Vec2> points, double radius);
  const std::vector<Vec2>& occupiedPoints() const { return points_; }

  const DiscCover& car() const { return car_; }
  const StaticObstacleField& field() const { return field_; }

  // Tracking errors grow with speed: the cover grows by `per_mps` for every
  // m/s of the car's speed where a check is given one.
  void setSpeedMargin(double per_mps) { speed_margin_ = per_mps; }
  double speedMargin() const { return speed_margin_; }

  // Perception's occupied points may be nearer than the cover's reach by
  // this much (m, 0 by default): where the car stands among them, it may
  // move but not deeper in (updateFutureModel). Not the map's walls and
  // pillars: those are where the map says, and a car in them in its model
  // is off in its localisation (with slack there, a car can creep along a
  // pillar into it).
  void setStaticSlack(double m, const Pose2& at = Pose2()) {
    static_slack_ = std::max(0.0, m);
    slack_pose_ = at;
  }
  double staticSlack() const { return static_slack_; }
  const Pose2& staticSlackPose() const { return slack_pose_; }  // where the car was when it was set
  // The same for the map's walls and pillars, for a car that stands in its
  // place (parked, or leaving it), where the stop may leave the cover a few
  // centimetres from a wall's margin and the estimate of a car at rest
  // wanders by 0.1 m, so that in its model it would stand in the margin
  // with every way out refused; and for a car that has stood still on its
  // way (an emergency brake's stop). Set only so (updateFieldSlack,
  // future_sources.hpp).
  void setFieldSlack(double m) { field_slack_ = std::max(0.0, m); }
  double fieldSlack() const { return field_slack_; }
  // The gap between the cover and the map's walls and pillars only (no slack).
  double fieldClearance(const Pose2& rear_axle) const;
  // The gap between the cover and perception's points only (no slack; at most 5 m).
  double pointClearance(const Pose2& rear_axle) const;

  bool collidesStatic(const Pose2& rear_axle, double speed = 0.0) const;
  bool collidesMoving(const Pose2& rear_axle, double t, double speed = 0.0) const;
  bool collides(const Pose2& rear_axle, double t, double speed = 0.0) const {
    return collidesStatic(rear_axle, speed) || collidesMoving(rear_axle, t, speed);
  }
  // The car standing at `rear_axle` from t0 to t1: does anything moving reach
  // it? Exact for the linear interpolation of the paths (no sampling).
  bool collidesStanding(const Pose2& rear_axle, double t0, double t1) const;
  // A lower bound of the gap between the car's cover and everything.
  double clearance(const Pose2& rear_axle, double t) const;
  // The same, to moving obstacles only.
  double movingClearance(const Pose2& rear_axle, double t) const;
  // The moving obstacle that sets movingClearance (null when there is none), and its gap.
  std::pair<const PredictedObstacle*, double> closestMovingObstacle(const Pose2& rear_axle, double t) const;
  // The same, to the map's and perception's static obstacles only.
  double staticClearance(const Pose2& rear_axle) const;
  // staticClearance with the static slacks (perception's points', and the
  // map's where the car stands in its place), as collidesStatic judges at
  // rest: where the car stands it is >= 0.
  double staticClearanceWithSlack(const Pose2& rear_axle) const;

 private:
  // `gap` lowered to the gap between the cover and perception's points, where they are nearer.
  double lowerByPoints(const Pose2& rear_axle, double gap) const;

  StaticObstacleField field_;
  DiscCover car_;
  std::vector<PredictedObstacle> moving_;
  std::vector<Vec2> points_;
  PointBuckets buckets_;  // the same, in buckets of 1 m
  double point_radius_ = 0.0;
  double speed_margin_ = 0.0;
  double static_slack_ = 0.0;
  double field_slack_ = 0.0;
  Pose2 slack_pose_;
};

}  // namespace avp::car
