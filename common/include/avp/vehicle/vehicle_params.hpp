#pragma once

#include <expected>
#include <string>

#include "avp/geometry/oriented_box.hpp"

namespace avp {

// The physical limits of one car, as the car sends them with its request.
// The reference point of the car-like model is the middle of the rear axle.
struct VehicleParams {
  double length = 4.5;               // m, bumper to bumper
  double width = 1.8;                // m, without mirrors
  double wheelbase = 2.7;            // m, L
  double rear_overhang = 0.9;        // m, rear axle to rear bumper
  double max_steering_angle = 0.6;   // rad, |xi| <= xi_max (front wheels)
  double max_steering_rate = 0.6;    // rad/s, gamma in [-gamma_max, gamma_max]
  double max_speed = 3.0;            // m/s forward
  double max_reverse_speed = 1.0;    // m/s backward (a positive number)
  double max_acceleration = 1.0;     // m/s^2, a_max
  double max_deceleration = 2.0;     // m/s^2, |a_min| (a positive number)

  // Radius of the tightest circle the rear axle can follow: L / tan(xi_max).
  double minTurningRadius() const;
  // How far the middle of the car is ahead of its rear axle.
  double centreAhead() const { return 0.5 * length - rear_overhang; }
  // The rear axle of the car whose middle is at `centre`, facing its heading,
  // and the other way round.
  Pose2 rearAxleFor(const Pose2& centre) const { return centre * Pose2(-centreAhead(), 0.0, 0.0); }
  Pose2 centreOf(const Pose2& rear_axle) const { return rear_axle * Pose2(centreAhead(), 0.0, 0.0); }
  // Footprint of the car whose rear axle is at `rear_axle`.
  OrientedBox footprint(const Pose2& rear_axle) const;
  // Every value finite and positive, and the car's geometry consistent.
  std::expected<void, std::string> validate() const;
};

}  // namespace avp
