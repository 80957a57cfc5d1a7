#include "avp/car/future_sources.hpp"

#include <cmath>

#include <fmt/format.h>

namespace avp::car {
std::size_t updateFutureModel(FutureModel& future, CarPerception& perception, const std::string& self_id,
                              const VehicleParams& params, const Pose2& self, double t,
                              const std::map<std::string, CarStatus>& other_cars, const MovingObjects& tracked,
                              const FutureSourcesConfig& c, BlindSpotMemory* memory, const LaserObservation* scan) {
  const Vec2 middle = params.centreOf(self).translation();
  const OrientedBox body = params.footprint(self);
  const OrientedBox own_body = body.shrunk(-c.own_body_margin_m);
  std::vector<PredictedObstacle> moving;
  std::vector<OrientedBox> cars;
  for (const auto& [id, s] : other_cars) {
    if (id == self_id || t - toSeconds(s.stamp) > c.status_max_age_s) continue;
    // A moving car's trace in the WOG lags behind it and its status says
    // more: those cells are not obstacles. A standing car's are, whatever
    // its status says of where it is (its localisation may be off).
    if (std::abs(s.state.state.speed) > c.standing_speed_mps) cars.push_back(params.footprint(s.state.state.pose()));
    PredictedObstacle p;
    p.id = id;
    p.body = carCover(params, c.other_car_cover_margin_m);
    p.since = t;
    p.spread = s.mission == MissionState::kManoeuvring ? c.manoeuvring_car_spread_m : c.other_car_spread_m;
    p.spread_rate = c.other_car_spread_rate;
    for (const avp::TimedState& ts : s.trajectory) {
      const double at = toSeconds(ts.stamp);
      if (p.path.empty() || at > p.path.back().t + 1e-6) p.path.push_back({at, ts.state.pose()});
    }
    if (p.path.empty()) p.path.push_back({toSeconds(s.stamp), s.state.state.pose()});
    moving.push_back(std::move(p));
  }
  std::vector<std::pair<Vec2, double>> movers;  // where a tracked mover is, and how far its cells reach
  std::vector<BlindSpotMemory::Sighting> people;
  std::vector<Vec2> others;  // where anything else that moves is
  for (const MovingObject& o : tracked.objects) {
    const std::string id = fmt::format("track-{}", o.track_id);
    // A track that was a person a moment ago still is, whatever its vote or
    // name says now: a person beside a car takes in the car's detections,
    // and a person's track dropped as a car (ours, another's, or a standing
    // one left to the WOG) would leave the model of the future at arm's
    // length, where a remedy may reverse into them.
    const bool was_person = memory != nullptr && memory->wasPerson(id, t);
    const bool voted_car = o.object_class == ObjectClass::kCar || o.object_class == ObjectClass::kAvpCar;
    const bool car = !was_person && voted_car;
    const bool vehicle = car || (!was_person && o.object_class == ObjectClass::kUnknown);
    // Ours: named so, a vehicle at our middle, or anything inside our body
    // (own_body_margin_m).
    if ((o.car_id == self_id && !was_person) || (vehicle && (o.pose.translation() - middle).norm() < c.own_track_radius_m) ||
        own_body.contains(o.pose.translation())) {
      continue;
    }
    if (!was_person && !o.car_id.empty() && other_cars.contains(o.car_id)) continue;  // its trajectory says more
    if (car && o.velocity.norm() < c.standing_car_speed) continue;
    PredictedObstacle p;
    p.id = id;
    p.body = car ? DiscCover::ofBox(params.length, params.width, 0.0, c.tracked_car_end_inset_m, 0.0)
                 : DiscCover::ofDisc(c.tracked_person_radius_m);
    p.since = toSeconds(tracked.stamp);
    p.spread = std::sqrt(std::max(0.0, o.covariance.topLeftCorner<2, 2>().trace()));
    p.spread_rate = c.track_spread_rate;
    p.path.push_back({p.since, o.pose});
    for (const PredictedSample& s : o.prediction) {
      const double at = toSeconds(s.stamp);
      if (at > p.path.back().t + 1e-6) p.path.push_back({at, Pose2(s.position.x(), s.position.y(), o.pose.heading())});
    }
    if (o.velocity.norm() > c.tracked_mover_speed) {
      movers.emplace_back(o.pose.translation(), car ? c.tracked_car_reach_m : c.tracked_person_reach_m);
    }
    if (!car) {  // a person, or what the car park cannot tell (near a car, a person's track may be voted so)
      people.push_back({p.id, o.pose.translation(), !voted_car, p.spread});
    } else {
      others.push_back(o.pose.translation());
    }
    moving.push_back(std::move(p));
    if (!car) perception.onTrackedObject(o);
  }
  const auto told_of = [&](const Vec2& q) {
    for (const OrientedBox& b : cars) {
      if (b.shrunk(-c.other_car_body_margin_m).contains(q)) return true;
    }
    for (const auto& [at, r] : movers) {
      if ((q - at).norm() < r) return true;
    }
    return false;
  };
  // (The laser does not see this car: nothing of it to exclude.)
  const auto not_a_mover = [&](const Vec2& q) {
    return future.field().clearance(q) < c.bof_wall_clearance_m || (q - middle).norm() > c.bof_mover_range_m ||
           told_of(q);
  };
  for (PredictedObstacle& p : perception.movingObstacles(t, not_a_mover)) {
    others.push_back(p.positionAt(t));
    moving.push_back(std::move(p));
  }
  if (memory != nullptr) {
    for (PredictedObstacle& p : memory->update(t, people, others, body, scan)) {
      moving.push_back(std::move(p));
    }
  }
  future.setMovingObstacles(std::move(moving));
  const OrientedBox inside_us = body.shrunk(c.own_body_point_inset_m);
  auto points = perception.occupiedPoints(self, [&](const Vec2& q) {
    return told_of(q) || inside_us.contains(q) || future.field().clearance(q) < c.mapped_point_clearance_m;
  });
  const std::size_t n = points.size();
  future.setOccupiedPoints(std::move(points), perception.pointRadius());
  // Where the car stands cannot be an obstacle to it: among perception's
  // points (a fix that moved it, cells the laser saw better, the cover
  // reaching past the body) it may move, but not deeper in. Held there, it
  // stood for good (no plan starts in collision). The 1 um lets the start
  // itself be free. The slack grows only where the car has not moved
  // `slack_grows_within_m` since it was set (the model changed under it),
  // never as it drives: else the estimate's jitter would ratchet it in.
  // (No room for the speed margin on top: with a margin below that
  // distance, a car can creep deeper and deeper, the slack set again each
  // time it stands, into what it stands beside.)
  const double overlap = -future.pointClearance(self);
  const double wanted = overlap > 0.0 ? overlap + 1e-6 : 0.0;
  const double before = future.staticSlack();
  const bool moved_since =
      (self.translation() - future.staticSlackPose().translation()).norm() > c.slack_grows_within_m;
  if (wanted <= before || before == 0.0 || !moved_since) future.setStaticSlack(wanted, self);
  return n;
}

void Standstill::observe(double odometer_m, double now) {
  if (since_ && std::abs(odometer_m - at_) <= within_m_) return;
  at_ = odometer_m;
  since_ = now;
}

double updateFieldSlack(FutureModel& future, const Pose2& self, bool in_place, double stood_still_s,
                        const FieldSlackConfig& c) {
  const double overlap = -future.fieldClearance(self);
  const double wanted = overlap > 0.0 ? overlap + c.extra_m : 0.0;
  const bool stuck = stood_still_s >= c.after_s && overlap <= c.max_overlap_m;
  if (in_place || stuck || wanted < future.fieldSlack()) future.setFieldSlack(wanted);
  return future.fieldSlack();
}

}  // namespace avp::car
