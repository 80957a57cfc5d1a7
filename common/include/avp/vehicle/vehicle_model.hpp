#pragma once

#include "avp/geometry/pose2.hpp"
#include "avp/vehicle/vehicle_params.hpp"

namespace avp {

// s = (x, y, theta, v, xi): rear-axle position, heading, speed (negative when
// reversing) and front-wheel steering angle.
struct VehicleState {
  double x = 0.0;
  double y = 0.0;
  double heading = 0.0;
  double speed = 0.0;
  double steering = 0.0;

  Pose2 pose() const { return {x, y, heading}; }
  bool isFinite() const;
};

// u = (a, gamma): longitudinal acceleration and steering rate.
struct VehicleControl {
  double acceleration = 0.0;
  double steering_rate = 0.0;
};

// The car-like model of docs/design.md, Partial Motion Planning:
//   x' = v cos(theta), y' = v sin(theta), theta' = v tan(xi) / L, v' = a, xi' = gamma
// with gamma in [-gamma_max, gamma_max], |xi| <= xi_max, v in [-v_reverse_max,
// v_max], and a in [a_min, a_max] = [-|a_min|, a_max] when moving forward
// (mirrored in reverse: braking is always up to |a_min|).
class VehicleModel {
 public:
  explicit VehicleModel(const VehicleParams& params);

  const VehicleParams& params() const { return params_; }

  // The control the actuators can deliver at `speed`: braking (against the
  // motion) up to |a_min|, accelerating up to a_max, in either direction.
  VehicleControl clamp(const VehicleControl& control, double speed) const;

  // The right-hand side of the ODE, without saturation.
  VehicleState derivative(const VehicleState& state, const VehicleControl& control) const;

  // Applies `control` (clamped) for `duration` seconds with classical RK4 in
  // steps of at most `max_step`. The moments at which speed or steering reach
  // their bounds are computed exactly and split the integration there, so the
  // right-hand side is smooth on every piece and RK4 keeps its fourth order.
  VehicleState propagate(const VehicleState& state, const VehicleControl& control, double duration,
                         double max_step = 0.01) const;

  // One short step for planners that take many: the speed and steering move
  // linearly (clamped to their bounds, split where the speed passes zero),
  // and the car follows the arc of the midpoint speed and steering. One
  // sine, cosine and tangent per piece where RK4 needs four; the error
  // against propagate() is O(h^3) (about 1e-5 m for h = 0.05 s here).
  VehicleState stepMidpoint(const VehicleState& state, const VehicleControl& control, double h) const;

  // Closed form for zero controls: a straight line or an arc of radius
  // L / tan(xi) at constant speed.
  VehicleState propagateArc(const VehicleState& state, double duration) const;

  // Braking toward standstill at |a_min| (reducing |v| whether forward or in
  // reverse, never speeding the car up), steering at `steering_rate`, then
  // standing still until `duration` is over.
  VehicleState brake(const VehicleState& state, double steering_rate, double duration,
                     double max_step = 0.01) const;

  double brakingTime(double speed) const;
  // v^2 / (2 |a_min|).
  double brakingDistance(double speed) const;

 private:
  VehicleState rk4Step(const VehicleState& state, const VehicleControl& control, double h) const;
  // Integrates with a constant control on an interval where no bound is hit.
  VehicleState integrateSmooth(VehicleState state, const VehicleControl& control, double duration,
                               double max_step) const;

  VehicleParams params_;
};

}  // namespace avp
