#pragma once

#include <random>

#include "avp/protocol/messages.hpp"

namespace avp::sim {

struct OdometryConfig {
  double rate_hz = 50.0;
  double speed_sigma = 0.02;      // m/s
  double speed_scale_bias = 0.0;  // measured = (1 + bias) * true (a worn tyre)
  double steering_sigma = 0.002;  // rad
  double steering_bias = 0.0;     // rad
  double yaw_rate_sigma = 0.005;  // rad/s
};

// Wheel speed, steering angle and gyro of one car, with noise and bias.
class OdometrySensor {
 public:
  explicit OdometrySensor(const OdometryConfig& config) : config_(config) {}
  const OdometryConfig& config() const { return config_; }

  // `distance` is the signed distance the car travelled since the last sample.
  Odometry measure(const std::string& car_id, const VehicleState& state, double wheelbase, double distance,
                   std::mt19937_64& rng) const;

 private:
  OdometryConfig config_;
};

}  // namespace avp::sim
