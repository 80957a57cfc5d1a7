#include "avp/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <spdlog/spdlog.h>

namespace avp::sim {

void WorldOutputs::clear() {
  scans.clear();
  odometry.clear();
  detections.clear();
  collisions.clear();
  operator_requests.clear();
  arrivals.clear();
  departures.clear();
}

World::World(const Premises& premises, WorldConfig config, Scenario scenario)
    : premises_(premises),
      config_(std::move(config)),
      scenario_(std::move(scenario)),
      // Separate streams, so that changing one part does not reshuffle the others.
      sensor_rng_(config_.seed * 7 + 1),
      placement_rng_(config_.seed * 7 + 3),
      laser_(config_.laser),
      odometry_(config_.odometry) {
  placeParkedCars();
  scene_.setStatic(premises_, parked_boxes_, parked_ids_);
  walk_planner_ = std::make_unique<WalkPlanner>(premises_, parked_boxes_, config_.pedestrians.radius);
  crowd_ = std::make_unique<PedestrianCrowd>(config_.pedestrians, *walk_planner_, pedestrianGoals(),
                                             config_.seed * 7 + 2);
  if (config_.infrastructure_sensors) {
    for (const auto& s : premises_.sensors) {
      infrastructure_.emplace_back(s);
      next_detection_.push_back(0);
    }
  }
  buildScene();
}

void World::placeParkedCars() {
  std::vector<std::string> chosen = scenario_.parked_places;
  std::vector<std::size_t> free;
  for (std::size_t i = 0; i < premises_.places.size(); ++i) {
    const Place& p = premises_.places[i];
    if (std::find(chosen.begin(), chosen.end(), p.id) == chosen.end()) free.push_back(i);
  }
  std::shuffle(free.begin(), free.end(), placement_rng_);
  for (int k = 0; k < config_.occupied_places && k < static_cast<int>(free.size()); ++k) {
    chosen.push_back(premises_.places[free[k]].id);
  }
  for (const std::string& id : chosen) {
    const Place* place = premises_.findPlace(id);
    if (place == nullptr) continue;
    parked_boxes_.emplace_back(place->pose, config_.vehicle.length, config_.vehicle.width);
    parked_ids_.push_back("parked-" + id);
    occupied_place_ids_.push_back(id);
  }
}

std::vector<PedestrianGoal> World::pedestrianGoals() const {
  std::vector<PedestrianGoal> goals;
  for (const auto& e : premises_.exits) goals.push_back({e.id, e.position});
  // Drivers wait beside the zones (on their left), not where the cars stand.
  for (const Zone* zone : {&premises_.drop_off, &premises_.pick_up}) {
    goals.push_back({zone->id, zone->area.pose().transformPoint({0.0, 0.5 * zone->area.width() + 0.6})});
  }
  for (std::size_t i = 0; i < parked_boxes_.size(); ++i) {
    // The driver's door: beside the car, a little ahead of its centre.
    const OrientedBox& car = parked_boxes_[i];
    goals.push_back({parked_ids_[i] + "/door", car.pose().transformPoint({0.3, 0.5 * car.width() + 0.35})});
  }
  return goals;
}

const SimCar* World::car(const std::string& id) const {
  const auto it = std::find_if(cars_.begin(), cars_.end(), [&](const SimCar& c) { return c.id() == id; });
  return it == cars_.end() ? nullptr : &*it;
}

bool World::spawnCar(const std::string& car_id, const VehicleState& state) {
  if (car(car_id) != nullptr) return false;
  cars_.emplace_back(car_id, config_.vehicle, state, config_.watchdog_timeout);
  CarBook book;
  book.next_laser = book.next_odometry = book.arrived_at = now_;
  books_[car_id] = book;
  arrival_order_.push_back(car_id);
  buildScene();
  return true;
}

bool World::command(const std::string& car_id, const VehicleControl& control) {
  const auto it = std::find_if(cars_.begin(), cars_.end(), [&](const SimCar& c) { return c.id() == car_id; });
  if (it == cars_.end()) return false;
  it->command(control, now_);
  return true;
}

void World::arrivals() {
  if (next_arrival_ >= config_.car_ids.size()) return;
  const TimeNs due = fromSeconds(config_.first_arrival_s + config_.arrival_interval_s * next_arrival_);
  if (now_ < due) return;
  const Zone& zone = premises_.drop_off;
  // The zone is taken, or a car stands just past it: wait. A driver stops
  // some way behind the car ahead: the car agents' disc covers reach 0.56 m
  // past a car's bumpers, margins come on top, and a car that appears nearer
  // puts the one ahead in collision with its model of it, for good. Pinned
  // by World.ACarArrivesOnlyWhenNoCarStandsJustPastTheZone.
  const OrientedBox taken = zone.area.shrunk(-kArrivalHeadroom);
  for (const SimCar& c : cars_) {
    if (c.footprint().intersects(taken)) return;
  }
  const OrientedBox clearance = zone.area.shrunk(-0.5);
  for (const SceneCircle& p : scene_.circles) {
    if (clearance.contains(p.centre)) return;  // nobody is run over by an appearing car
  }
  const VehicleParams& v = config_.vehicle;
  const Pose2 rear_axle = v.rearAxleFor(zone.area.pose());
  const VehicleState initial{rear_axle.x(), rear_axle.y(), rear_axle.heading(), 0.0, 0.0};
  const std::string& id = config_.car_ids[next_arrival_++];
  spawnCar(id, initial);
  outputs_.arrivals.push_back(id);
  spdlog::info("t={:.1f}s {} arrives at the drop-off zone", toSeconds(now_), id);
}

void World::buildScene() {
  scene_.clearDynamic();
  for (const SimCar& c : cars_) scene_.boxes.push_back({c.id(), ShapeKind::kAvpCar, c.footprint(), c.velocity()});
  for (const ScriptedActor& a : scenario_.actors) {
    if (a.kind() == ScriptedActor::Kind::kCar) {
      scene_.boxes.push_back({a.id(), ShapeKind::kCar, a.footprintAt(now_), a.velocityAt(now_)});
    } else {
      scene_.circles.push_back({a.id(), a.poseAt(now_).translation(), a.radius(), a.velocityAt(now_)});
    }
  }
  crowd_->addTo(scene_);
}

std::optional<std::string> World::placeContaining(const Vec2& p) const {
  for (const Place& place : premises_.places) {
    if (place.footprint().contains(p)) return place.id;
  }
  return std::nullopt;
}

std::optional<std::string> World::placeHolding(const OrientedBox& body, double slack) const {
  const auto corners = body.corners();
  for (const Place& place : premises_.places) {
    const OrientedBox around = place.footprint().shrunk(-slack);
    if (std::all_of(corners.begin(), corners.end(), [&](const Vec2& c) { return around.contains(c); })) return place.id;
  }
  return std::nullopt;
}

void World::bookkeeping() {
  for (const SimCar& c : cars_) {
    CarBook& b = books_[c.id()];
    b.distance_since_odometry += c.state().speed * toSeconds(config_.physics_step);
    const bool at_rest = std::abs(c.state().speed) < CollisionMonitor::kRestSpeed;
    const auto place = at_rest ? placeContaining(c.footprint().pose().translation()) : std::nullopt;
    if (place != b.resting_place) {
      b.resting_place = place;
      b.resting_since = now_;
    }
    const bool parked = place && now_ - b.resting_since >= fromSeconds(config_.parked_confirm_s);
    if (!parked) {
      b.parked_since.reset();
    } else if (!b.parked_since || b.parked_place != place) {
      b.parked_since = now_;
    }
    if (parked && (!b.longest_parked_at || now_ - *b.parked_since > b.longest_parked_for)) {
      b.longest_parked_for = now_ - *b.parked_since;
      b.longest_parked_at = b.parked_since;
      b.longest_place = place;
    }
    if (parked && b.parked_place != place) {
      b.parked_place = place;
      b.ever_parked = true;
      spdlog::info("t={:.1f}s {} is parked in {}", toSeconds(now_), c.id(), *place);
      if (config_.retrieve_after_s && !b.summoned) b.summon_at = now_ + fromSeconds(*config_.retrieve_after_s);
    }
    if (!parked && !place) b.parked_place.reset();
    const bool again = b.summoned && parked && now_ - b.last_summon >= fromSeconds(config_.summon_repeat_s);
    if ((b.summon_at && !b.summoned && now_ >= *b.summon_at) || again) {
      if (!b.summoned) b.summoned_at = now_;
      b.summoned = true;
      b.last_summon = now_;
      outputs_.operator_requests.push_back({now_, "avp_world", next_request_id_++, OperatorAction::kSummon, "", c.id(),
                                            again ? "scheduled retrieval, asked again" : "scheduled retrieval"});
      spdlog::info("t={:.1f}s the driver of {} asks for it back{}", toSeconds(now_), c.id(), again ? " again" : "");
    }
    const bool at_pickup = b.summoned && at_rest && premises_.pick_up.area.contains(c.footprint().pose().translation());
    if (!at_pickup) {
      b.at_pickup_since.reset();
    } else if (!b.at_pickup_since) {
      b.at_pickup_since = now_;
    }
  }
  collectRetrievedCars();
}

void World::collectRetrievedCars() {
  if (!config_.collect_after_s) return;
  const TimeNs wait = fromSeconds(*config_.collect_after_s);
  std::erase_if(cars_, [&](const SimCar& c) {
    CarBook& b = books_[c.id()];
    if (!b.at_pickup_since || now_ - *b.at_pickup_since < wait) return false;
    b.retrieved_at = now_;
    outputs_.departures.push_back(c.id());
    spdlog::info("t={:.1f}s the driver of {} drives it away from the pick-up zone", toSeconds(now_), c.id());
    return true;
  });
}

void World::sampleSensors() {
  for (const SimCar& c : cars_) {
    CarBook& b = books_[c.id()];
    if (now_ >= b.next_laser) {
      b.next_laser += fromSeconds(1.0 / config_.laser.rate_hz);
      const Pose2 sensor = c.state().pose() * config_.laser.mount;
      LaserScan scan{now_,
                     c.id(),
                     0,
                     config_.laser.mount,
                     static_cast<float>(laser_.angleMin()),
                     static_cast<float>(laser_.angleIncrement()),
                     static_cast<float>(config_.laser.range_max),
                     laser_.scan(scene_, sensor, c.id(), sensor_rng_)};
      outputs_.scans.push_back(std::move(scan));
    }
    if (now_ >= b.next_odometry) {
      b.next_odometry += fromSeconds(1.0 / config_.odometry.rate_hz);
      Odometry o = odometry_.measure(c.id(), c.state(), config_.vehicle.wheelbase, b.distance_since_odometry,
                                     sensor_rng_);
      o.stamp = now_;
      b.distance_since_odometry = 0.0;
      outputs_.odometry.push_back(std::move(o));
    }
  }
  for (std::size_t i = 0; i < infrastructure_.size(); ++i) {
    if (now_ < next_detection_[i]) continue;
    next_detection_[i] += fromSeconds(1.0 / infrastructure_[i].sensor().rate_hz);
    Detections d = infrastructure_[i].detect(scene_, sensor_rng_);
    d.stamp = now_;
    d.measured = now_;
    outputs_.detections.push_back(std::move(d));
  }
}

void World::step() {
  arrivals();
  const double dt = toSeconds(config_.physics_step);
  for (SimCar& c : cars_) c.step(now_, dt);
  crowd_->step(dt, scene_.boxes);
  now_ += config_.physics_step;
  buildScene();
  for (Collision& c : monitor_.check(now_, scene_)) {
    spdlog::warn("t={:.2f}s COLLISION {} with {} '{}' at {:.2f} m/s{}", toSeconds(now_), c.car_id,
                 toString(c.other_kind), c.other_id, c.relative_speed, c.passive ? " (the car was at rest)" : "");
    outputs_.collisions.push_back(c);
  }
  bookkeeping();
  sampleSensors();
}

void World::advanceTo(TimeNs t) {
  while (now_ < t) step();
}

WorldOutputs World::takeOutputs() {
  WorldOutputs out = std::move(outputs_);
  outputs_.clear();
  return out;
}

std::optional<Pose2> World::scriptedPoseAt(const std::string& id, TimeNs t) const {
  for (const ScriptedActor& a : scenario_.actors) {
    if (a.id() == id) return a.poseAt(t);
  }
  return std::nullopt;
}

std::optional<std::string> World::parkedPlace(const std::string& car_id) const {
  const auto it = books_.find(car_id);
  if (it == books_.end()) return std::nullopt;
  return it->second.parked_place;
}

GroundTruth World::groundTruth(std::uint64_t tick) const {
  GroundTruth truth{now_, tick, {}};
  for (const SimCar& c : cars_) {
    truth.objects.push_back({c.id(), ObjectClass::kAvpCar, c.state().pose(), c.velocity(), c.footprint()});
  }
  for (const SceneBox& b : scene_.boxes) {
    if (b.kind == ShapeKind::kCar) truth.objects.push_back({b.id, ObjectClass::kCar, b.box.pose(), b.velocity, b.box});
  }
  for (std::size_t i = 0; i < parked_boxes_.size(); ++i) {
    truth.objects.push_back({parked_ids_[i], ObjectClass::kCar, parked_boxes_[i].pose(), Vec2::Zero(), parked_boxes_[i]});
  }
  for (const SceneCircle& c : scene_.circles) {
    const double d = 2.0 * c.radius;
    truth.objects.push_back({c.id, ObjectClass::kPedestrian, Pose2(c.centre, std::atan2(c.velocity.y(), c.velocity.x())),
                             c.velocity, OrientedBox(Pose2(c.centre, 0.0), d, d)});
  }
  return truth;
}

WorldSummary World::summary() const {
  WorldSummary s;
  s.sim_time_s = toSeconds(now_);
  s.cars_arrived = static_cast<int>(books_.size());  // collected cars included
  for (const auto& [id, b] : books_) {
    if (b.ever_parked) ++s.cars_parked;
    if (b.summoned) ++s.retrievals_requested;
    if (b.retrieved_at) ++s.cars_retrieved;
  }
  s.collisions = static_cast<int>(monitor_.collisions().size());
  s.passive_collisions = static_cast<int>(
      std::count_if(monitor_.collisions().begin(), monitor_.collisions().end(), [](const Collision& c) { return c.passive; }));
  s.min_pedestrian_distance_m = monitor_.minPedestrianDistanceOverall();
  s.pedestrians_arrived = crowd_->arrived().size();
  return s;
}

std::vector<CarTimeline> World::timelines() const {
  std::vector<CarTimeline> out;
  const auto seconds = [](std::optional<TimeNs> t) { return t ? std::optional(toSeconds(*t)) : std::nullopt; };
  for (const std::string& id : arrival_order_) {
    const CarBook& b = books_.at(id);
    out.push_back({id, toSeconds(b.arrived_at), seconds(b.longest_parked_at), b.longest_place, seconds(b.summoned_at),
                   seconds(b.retrieved_at)});
  }
  return out;
}

bool World::missionDone(const std::string& car_id) const {
  const auto it = books_.find(car_id);
  if (it == books_.end()) return false;
  const CarBook& b = it->second;
  return missionEndsAtPickup() ? b.retrieved_at.has_value() : b.ever_parked;
}

bool World::allMissionsDone() const {
  return std::all_of(config_.car_ids.begin(), config_.car_ids.end(),
                     [&](const std::string& id) { return missionDone(id); });
}

bool World::agentLost(const std::string& car_id) const {
  const SimCar* c = car(car_id);
  return c != nullptr && c->lastCommandTime() >= 0 && now_ - c->lastCommandTime() > config_.agent_lost_after;
}

bool World::allMissionsEnded() const {
  return std::all_of(config_.car_ids.begin(), config_.car_ids.end(),
                     [&](const std::string& id) { return missionDone(id) || agentLost(id); });
}

}  // namespace avp::sim
