#include "avp/sim/infrastructure_sensor.hpp"

#include "avp/geometry/segment.hpp"

namespace avp::sim {

InfrastructureSensorModel::InfrastructureSensorModel(const InfrastructureSensor& sensor)
    : sensor_(sensor), coverage_box_(sensor.coverage.boundingBox()) {}

bool InfrastructureSensorModel::inLineOfSight(const Scene& scene, const Vec2& target, int static_index,
                                              const SceneBox* target_box) const {
  const Vec2& from = sensor_.pose.translation();
  Eigen::AlignedBox2d sight(from);
  sight.extend(target);
  for (const SceneSegment& s : scene.segments) {
    if (s.owner == static_index) continue;
    if (!sight.intersects(Eigen::AlignedBox2d(s.a.cwiseMin(s.b), s.a.cwiseMax(s.b)))) continue;
    if (segmentsIntersect(from, target, s.a, s.b)) return false;
  }
  for (const SceneBox& box : scene.boxes) {
    if (&box == target_box) continue;
    const auto c = box.box.corners();
    for (int k = 0; k < 4; ++k) {
      if (segmentsIntersect(from, target, c[k], c[(k + 1) % 4])) return false;
    }
  }
  return true;
}

Detections InfrastructureSensorModel::detect(const Scene& scene, std::mt19937_64& rng) const {
  Detections out;
  out.sensor_id = sensor_.id;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, sensor_.position_sigma_m);
  const double variance = sensor_.position_sigma_m * sensor_.position_sigma_m;
  const auto observe = [&](const Vec2& p, ObjectClass cls, int static_index, const SceneBox* box) {
    if (!sensor_.coverage.contains(p) || !inLineOfSight(scene, p, static_index, box)) return;
    if (uniform(rng) >= sensor_.detection_probability) return;  // missed
    out.detections.push_back({cls, p + Vec2(noise(rng), noise(rng)), variance * Eigen::Matrix2d::Identity()});
  };
  for (const SceneBox& box : scene.boxes) observe(box.box.pose().translation(), ObjectClass::kCar, -1, &box);
  for (std::size_t i = 0; i < scene.statics.size(); ++i) {
    if (scene.statics[i].kind != ShapeKind::kParkedCar) continue;
    observe(scene.statics[i].polygon.boundingBox().center(), ObjectClass::kCar, static_cast<int>(i), nullptr);
  }
  for (const SceneCircle& c : scene.circles) observe(c.centre, ObjectClass::kPedestrian, -1, nullptr);
  // False alarms: Poisson with mean rate / frame rate, uniform over the coverage.
  std::poisson_distribution<int> alarms(sensor_.false_alarm_rate_hz / sensor_.rate_hz);
  const int n = alarms(rng);
  std::uniform_real_distribution<double> ux(coverage_box_.min().x(), coverage_box_.max().x());
  std::uniform_real_distribution<double> uy(coverage_box_.min().y(), coverage_box_.max().y());
  std::uniform_int_distribution<int> cls(1, 2);
  for (int i = 0; i < n; ++i) {
    for (int attempt = 0; attempt < 100; ++attempt) {
      const Vec2 p(ux(rng), uy(rng));
      if (sensor_.coverage.contains(p)) {
        out.detections.push_back({static_cast<ObjectClass>(cls(rng)), p, variance * Eigen::Matrix2d::Identity()});
        break;
      }
    }
  }
  return out;
}

}  // namespace avp::sim
