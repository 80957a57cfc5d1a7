#pragma once

#include <optional>

#include "avp/car/future_model.hpp"
#include "avp/car/trajectory.hpp"

namespace avp::car {

struct IcsConfig {
  double step_s = 0.05;  // samples of a braking trajectory
};

// The conservative Inevitable Collision State check (docs/design.md,
// Inevitable Collision States): a state is treated as an ICS when every
// braking trajectory from it — decelerating at |a_min| toward standstill
// (forward or in reverse), with steering rate 0, gamma_max or gamma_min,
// then standing until the horizon — touches a static or moving obstacle.
// The set so found contains the true ICS set; a state with one free braking
// trajectory is safe, and that trajectory is its way out.
class IcsChecker {
 public:
  IcsChecker(const VehicleModel& model, const FutureModel& future, IcsConfig config = {});

  // Standing is checked until `t` (absolute): the predictions' horizon.
  void setHorizonEnd(double t) { horizon_end_ = t; }
  double horizonEnd() const { return horizon_end_; }

  // The first collision-free braking trajectory from `state` at time `t`
  // (ending standing at the horizon), or nothing: an ICS.
  std::optional<Trajectory> escape(const VehicleState& state, double t) const;
  bool isIcs(const VehicleState& state, double t) const;
  // Braking with the steering held, whatever it meets: the last resort.
  Trajectory brakeStraight(const VehicleState& state, double t) const;

  long checks() const { return checks_; }

 private:
  // Samples of braking with `steering_rate`, false at the first collision.
  bool brake(const VehicleState& state, double t, double steering_rate, Trajectory* out, bool check = true) const;

  const VehicleModel& model_;
  const FutureModel& future_;
  IcsConfig config_;
  double horizon_end_ = 5.0;
  mutable long checks_ = 0;
};

}  // namespace avp::car
