#pragma once

#include <random>
#include <string_view>
#include <vector>

#include "avp/sim/scene.hpp"

namespace avp::sim {

struct LaserConfig {
  int beams = 361;
  double field_of_view = 270.0 * 3.14159265358979323846 / 180.0;  // rad, centred on the heading
  double range_max = 30.0;          // m; nothing seen reads range_max
  double range_sigma = 0.02;        // m, Gaussian range noise
  double dropout_probability = 0.0; // a beam that returns nothing (reads range_max)
  double rate_hz = 10.0;
  Pose2 mount{1.5, 0.0, 0.0};       // on the car, rear-axle frame (front of a 4.5 m car)
};

// A 2-D laser range finder ray-cast exactly against a Scene: segments of the
// static shapes, the moving cars' boxes and the pedestrians' circles. Each
// shape is visited once and only the beams inside its angular extent are
// intersected with it, so a scan costs about (shapes + beams hit), not
// shapes x beams.
class LaserScanner {
 public:
  explicit LaserScanner(const LaserConfig& config);

  const LaserConfig& config() const { return config_; }
  double angleMin() const { return -0.5 * config_.field_of_view; }
  double angleIncrement() const { return config_.field_of_view / (config_.beams - 1); }

  // Exact ranges from the sensor at `sensor_pose` (world frame); the shapes
  // named `self_id` (the carrying car) are ignored.
  std::vector<double> castExact(const Scene& scene, const Pose2& sensor_pose, std::string_view self_id) const;
  // With noise and dropouts, as floats for the wire.
  std::vector<float> scan(const Scene& scene, const Pose2& sensor_pose, std::string_view self_id,
                          std::mt19937_64& rng) const;

 private:
  // Calls f(beam) for every beam whose direction lies in [lo, lo + span] (sensor frame).
  template <typename F>
  void forBeamsIn(double lo, double span, F&& f) const;

  LaserConfig config_;
  std::vector<Vec2> directions_;  // per beam, sensor frame
};

}  // namespace avp::sim
