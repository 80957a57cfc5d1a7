#include "avp/geometry/pose2.hpp"

#include <cmath>
#include <numbers>

namespace avp {

double normalizeAngle(double angle) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double wrapped = std::fmod(angle + std::numbers::pi, kTwoPi);
  if (wrapped <= 0.0) wrapped += kTwoPi;
  return wrapped - std::numbers::pi;
}

bool isFinite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }

Pose2::Pose2(double x, double y, double heading) : translation_(x, y), heading_(normalizeAngle(heading)) {}

Pose2::Pose2(const Vec2& translation, double heading)
    : translation_(translation), heading_(normalizeAngle(heading)) {}

Vec2 Pose2::direction() const { return {std::cos(heading_), std::sin(heading_)}; }

Vec2 Pose2::transformPoint(const Vec2& local) const {
  return translation_ + Eigen::Rotation2Dd(heading_) * local;
}

Vec2 Pose2::inverseTransformPoint(const Vec2& parent) const {
  return Eigen::Rotation2Dd(-heading_) * (parent - translation_);
}

Pose2 Pose2::operator*(const Pose2& rhs) const {
  return {transformPoint(rhs.translation_), heading_ + rhs.heading_};
}

Pose2 Pose2::inverse() const { return {Eigen::Rotation2Dd(-heading_) * -translation_, -heading_}; }

Eigen::Isometry2d Pose2::toIsometry() const {
  Eigen::Isometry2d iso = Eigen::Isometry2d::Identity();
  iso.linear() = Eigen::Rotation2Dd(heading_).toRotationMatrix();
  iso.translation() = translation_;
  return iso;
}

bool Pose2::isFinite() const { return avp::isFinite(translation_) && std::isfinite(heading_); }

}  // namespace avp
