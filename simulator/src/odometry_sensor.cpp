#include "avp/sim/odometry_sensor.hpp"

#include <cmath>

namespace avp::sim {

Odometry OdometrySensor::measure(const std::string& car_id, const VehicleState& s, double wheelbase, double distance,
                                 std::mt19937_64& rng) const {
  std::normal_distribution<double> n(0.0, 1.0);
  Odometry o;
  o.car_id = car_id;
  const double scale = 1.0 + config_.speed_scale_bias;
  o.speed = scale * s.speed + config_.speed_sigma * n(rng);
  o.steering = s.steering + config_.steering_bias + config_.steering_sigma * n(rng);
  o.yaw_rate = s.speed * std::tan(s.steering) / wheelbase + config_.yaw_rate_sigma * n(rng);
  o.distance = scale * distance;
  return o;
}

}  // namespace avp::sim
