#pragma once

#include <random>

#include "avp/premises/premises.hpp"
#include "avp/protocol/messages.hpp"
#include "avp/sim/scene.hpp"

namespace avp::sim {

// A fixed sensor of the car park (InfrastructureSensor of the map): it detects
// the cars (moving and parked) and pedestrians whose centre lies in its
// coverage and in its line of sight, each with its detection probability and
// Gaussian position noise, and adds false alarms (a Poisson number per frame,
// uniform over the coverage). Line of sight is blocked by walls, obstacles and
// cars other than the target; pedestrians are too small to hide anything.
class InfrastructureSensorModel {
 public:
  explicit InfrastructureSensorModel(const InfrastructureSensor& sensor);

  const InfrastructureSensor& sensor() const { return sensor_; }
  // Is `target` visible? The target's own shape (a static shape's index, or
  // a moving box) does not hide it.
  bool inLineOfSight(const Scene& scene, const Vec2& target, int static_index = -1,
                     const SceneBox* box = nullptr) const;
  Detections detect(const Scene& scene, std::mt19937_64& rng) const;

 private:
  InfrastructureSensor sensor_;
  Eigen::AlignedBox2d coverage_box_;
};

}  // namespace avp::sim
