#include "avp/parking/car_fixes.hpp"

#include <cmath>
#include <numbers>

#include "avp/geometry/pose2.hpp"
#include "avp/vehicle/vehicle_params.hpp"

namespace avp::parking {

std::map<std::uint32_t, std::string> carTracks(const MultiTargetTracker& tracker,
                                               const std::map<std::string, CarStatus>& statuses, TimeNs now,
                                               const std::map<std::string, std::uint32_t>& previous) {
  constexpr double kReach = 2.5;  // m
  std::map<std::uint32_t, std::string> out;
  const VehicleParams params;
  const auto candidate = [&](const Track& t, const Vec2& middle) {
    if (!t.confirmed || t.objectClass() == ObjectClass::kPedestrian || out.contains(t.id)) return false;
    return (t.position() - middle).norm() < kReach;
  };
  for (const auto& [car, status] : statuses) {
    if (now - status.stamp > fromSeconds(1.0)) continue;
    const Vec2 middle = params.centreOf(status.state.state.pose()).translation();
    const auto last = previous.find(car);
    const Track* best = nullptr;
    double best_d = kReach;
    const bool driving = std::abs(status.state.state.speed) > kFixMovingSpeed;
    for (const Track& t : tracker.tracks()) {
      if (!candidate(t, middle)) continue;
      if (last != previous.end() && t.id == last->second) {
        best = &t;  // its track still: kept
        break;
      }
      if (driving && t.standing) continue;
      const double d = (t.position() - middle).norm();
      if (d < best_d) {
        best_d = d;
        best = &t;
      }
    }
    if (best != nullptr) out[best->id] = car;
  }
  return out;
}

LocalisationFix fixOf(const Track& t, const std::string& car, const CarStatus* status, TimeNs now) {
  LocalisationFix f;
  f.stamp = now;
  f.car_id = car;
  f.measured = t.time;
  const Vec2 v = t.velocity();
  double heading = 0.0;
  bool with_heading = false;
  if (status != nullptr && v.norm() > kFixMovingSpeed && std::abs(status->state.state.speed) > kFixMovingSpeed) {
    const double of_motion = std::atan2(v.y(), v.x());
    heading = normalizeAngle(status->state.state.speed < 0.0 ? of_motion + std::numbers::pi : of_motion);
    with_heading = std::abs(normalizeAngle(heading - status->state.state.heading)) <= kFixHeadingAgreement;
  }
  f.pose = Pose2(t.position().x(), t.position().y(), with_heading ? heading : 0.0);
  f.covariance.setZero();
  // The track's own covariance, and a floor for what a constant-velocity
  // track gets wrong about a car that turns or brakes (it lags).
  f.covariance.topLeftCorner<2, 2>() = t.P.topLeftCorner<2, 2>() + Eigen::Matrix2d::Identity() * 0.15 * 0.15;
  // The velocity's direction lags in turns: at least 0.2 rad of doubt.
  f.covariance(2, 2) = with_heading ? std::max(0.04, t.P.bottomRightCorner<2, 2>().trace() / v.squaredNorm()) : 1e4;
  f.source = "infrastructure";
  return f;
}

}  // namespace avp::parking
