#include "avp/parking/car_park_tracking.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <fmt/format.h>

#include "avp/parking/car_fixes.hpp"

namespace avp::parking {

CarParkTracking::CarParkTracking(const Premises& premises, MotionPatterns& motion, CarParkTrackingConfig config)
    : premises_(premises),
      motion_(motion),
      config_(config),
      // A track out of a sensor's coverage has no chance in that sensor's frames.
      tracker_(config.tracker, premises.bounds,
               [this](const std::string& sensor, const Vec2& p) {
                 for (const InfrastructureSensor& s : premises_.sensors) {
                   if (s.id == sensor) return s.coverage.contains(p);
                 }
                 return false;
               }),
      last_moving_(std::numeric_limits<TimeNs>::min() / 2) {}

void CarParkTracking::onCarStatus(const CarStatus& status) { statuses_[status.car_id] = status; }

void CarParkTracking::onDetections(const Detections& frame) {
  tracker_.update(frame);
  tracked_ = true;
}

TrackingOutputs CarParkTracking::publish(TimeNs now) {
  TrackingOutputs out;
  // Only after a batch that brought frames, as the tracks change only then.
  if (!std::exchange(tracked_, false) || now - last_moving_ < fromSeconds(config_.publish_period_s)) return out;
  last_moving_ = now;
  const auto cars = carTracks(tracker_, statuses_, now, track_of_car_);
  track_of_car_.clear();
  for (const auto& [track_id, car] : cars) track_of_car_[car] = track_id;
  for (const auto& [track_id, car] : cars) avp_car_tracks_.insert(track_id);
  for (const FinishedTrajectory& f : tracker_.takeFinished()) {
    if (avp_car_tracks_.erase(f.track_id) > 0) continue;
    if (motion_.learn(f)) ++learnt_;
  }
  motion_.observe(tracker_.tracks());
  out.moving = movingObjects(tracker_, motion_, cars, now);
  for (const auto& [track_id, car] : cars) {
    TimeNs& last = last_fix_[car];
    if (now - last < fromSeconds(config_.fix_period_s)) continue;
    last = now;
    for (const Track& t : tracker_.tracks()) {
      if (t.id == track_id) out.fixes.push_back(fixOf(t, car, &statuses_.at(car), now));
    }
  }
  return out;
}

std::size_t CarParkTracking::takeLearnt() { return std::exchange(learnt_, 0); }

MovingObjects movingObjects(const MultiTargetTracker& tracker, const MotionPatterns& motion,
                            const std::map<std::uint32_t, std::string>& car_of_track, TimeNs now) {
  MovingObjects out;
  out.stamp = now;
  for (const Track& t : tracker.tracks()) {
    if (!t.confirmed) continue;
    MovingObject o;
    o.track_id = t.id;
    o.object_class = t.objectClass();
    if (const auto car = car_of_track.find(t.id); car != car_of_track.end()) {
      o.object_class = ObjectClass::kAvpCar;
      o.car_id = car->second;
    }
    const Vec2 v = t.velocity();
    o.pose = Pose2(t.position().x(), t.position().y(), v.norm() > 0.2 ? std::atan2(v.y(), v.x()) : 0.0);
    o.velocity = v;
    o.covariance.setZero();
    o.covariance.topLeftCorner<2, 2>() = t.P.topLeftCorner<2, 2>();
    o.covariance(2, 2) = v.norm() > 0.2 ? std::min(10.0, t.P.bottomRightCorner<2, 2>().trace() / v.squaredNorm()) : 10.0;
    const auto forecast = o.object_class == ObjectClass::kAvpCar ? std::nullopt : motion.forecast(t);
    if (forecast) {
      o.prediction = forecast->prediction;
      const char* prefix = t.objectClass() == ObjectClass::kPedestrian ? "pedestrian-goal-" : "vehicle-goal-";
      for (const auto& [goal, p] : forecast->goals) o.goals.emplace_back(fmt::format("{}{}", prefix, goal), p);
      out.objects.push_back(std::move(o));
      continue;
    }
    for (int k = 1; k <= 10; ++k) {
      const double dt = 0.5 * k;
      Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
      F(0, 2) = F(1, 3) = dt;
      const Eigen::Matrix4d P = F * t.P * F.transpose();
      o.prediction.push_back({t.time + fromSeconds(dt), t.position() + dt * v,
                              std::sqrt(std::max(0.0, P.topLeftCorner<2, 2>().trace()))});
    }
    out.objects.push_back(std::move(o));
  }
  return out;
}

}  // namespace avp::parking
