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

Pose2::Pose2(double x, double y, double heading)
    : translation_(x, y), heading_(normalizeAngle(heading)), cos_(std::cos(heading_)), sin_(std::sin(heading_)) {}

Pose2::Pose2(const Vec2& translation, double heading)
    : translation_(translation), heading_(normalizeAngle(heading)), cos_(std::cos(heading_)), sin_(std::sin(heading_)) {}

Vec2 Pose2::direction() const { return {cos_, sin_}; }

Vec2 Pose2::transformPoint(const Vec2& local) const {
  return translation_ + Vec2(cos_ * local.x() - sin_ * local.y(), sin_ * local.x() + cos_ * local.y());
}

Vec2 Pose2::inverseTransformPoint(const Vec2& parent) const {
  const Vec2 d = parent - translation_;
  return {cos_ * d.x() + sin_ * d.y(), -sin_ * d.x() + cos_ * d.y()};
}

Pose2 Pose2::operator*(const Pose2& rhs) const {
  return {transformPoint(rhs.translation_), heading_ + rhs.heading_};
}

Pose2 Pose2::inverse() const { return {inverseTransformPoint(Vec2::Zero()), -heading_}; }

Eigen::Isometry2d Pose2::toIsometry() const {
  Eigen::Isometry2d iso = Eigen::Isometry2d::Identity();
  iso.linear() << cos_, -sin_, sin_, cos_;
  iso.translation() = translation_;
  return iso;
}

bool Pose2::isFinite() const { return avp::isFinite(translation_) && std::isfinite(heading_); }

}  // namespace avp
