#pragma once

#include <Eigen/Geometry>

namespace avp {

using Vec2 = Eigen::Vector2d;

// Wraps an angle to (-pi, pi].
double normalizeAngle(double angle);

// A rigid transform of the plane (SE(2)): the pose of a frame in its parent.
// Composition reads left to right: world_T_car * car_T_sensor = world_T_sensor.
class Pose2 {
 public:
  Pose2() = default;
  Pose2(double x, double y, double heading);
  Pose2(const Vec2& translation, double heading);

  double x() const { return translation_.x(); }
  double y() const { return translation_.y(); }
  const Vec2& translation() const { return translation_; }
  // Radians in (-pi, pi].
  double heading() const { return heading_; }
  // Unit vector along the heading.
  Vec2 direction() const;

  // Maps a point given in this frame to the parent frame.
  Vec2 transformPoint(const Vec2& local) const;
  // Maps a point given in the parent frame to this frame.
  Vec2 inverseTransformPoint(const Vec2& parent) const;

  Pose2 operator*(const Pose2& rhs) const;
  Pose2 inverse() const;

  Eigen::Isometry2d toIsometry() const;
  bool isFinite() const;

 private:
  Vec2 translation_ = Vec2::Zero();
  double heading_ = 0.0;
  // Kept with the heading: transforms are far more frequent than poses.
  double cos_ = 1.0;
  double sin_ = 0.0;
};

bool isFinite(const Vec2& v);

}  // namespace avp
