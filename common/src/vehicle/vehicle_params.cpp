#include "avp/vehicle/vehicle_params.hpp"

#include <cmath>
#include <fmt/format.h>
#include <numbers>

namespace avp {

double VehicleParams::minTurningRadius() const { return wheelbase / std::tan(max_steering_angle); }

OrientedBox VehicleParams::footprint(const Pose2& rear_axle) const {
  return {centreOf(rear_axle), length, width};
}

std::expected<void, std::string> VehicleParams::validate() const {
  const struct {
    const char* name;
    double value;
  } fields[] = {{"length", length},
                {"width", width},
                {"wheelbase", wheelbase},
                {"max_steering_angle", max_steering_angle},
                {"max_steering_rate", max_steering_rate},
                {"max_speed", max_speed},
                {"max_reverse_speed", max_reverse_speed},
                {"max_acceleration", max_acceleration},
                {"max_deceleration", max_deceleration}};
  for (const auto& f : fields) {
    if (!std::isfinite(f.value) || f.value <= 0.0) {
      return std::unexpected(fmt::format("vehicle {} must be a finite positive number, got {}", f.name, f.value));
    }
  }
  if (!std::isfinite(rear_overhang) || rear_overhang < 0.0) {
    return std::unexpected(fmt::format("vehicle rear_overhang must be finite and >= 0, got {}", rear_overhang));
  }
  if (wheelbase + rear_overhang > length) {
    return std::unexpected(fmt::format("vehicle wheelbase {} plus rear_overhang {} exceeds its length {}", wheelbase,
                                       rear_overhang, length));
  }
  if (max_steering_angle >= 0.5 * std::numbers::pi) {
    return std::unexpected(
        fmt::format("vehicle max_steering_angle {} rad must be below pi/2", max_steering_angle));
  }
  return {};
}

}  // namespace avp
