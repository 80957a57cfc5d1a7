#include "avp/car/car_agent.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "avp/car/zone_stop.hpp"

namespace avp::car {

namespace {

bool fromServer(const CarAgent::Input& input) {
  if (const auto* d = std::get_if<Diagnostics>(&input)) return d->process_id == "parking_server";
  return std::holds_alternative<Premises>(input) || std::holds_alternative<Assignment>(input) ||
         std::holds_alternative<LocalisationFix>(input) || std::holds_alternative<MovingObjects>(input);
}

}  // namespace

CarAgent::CarAgent(std::string id, CarAgentConfig config)
    : id_(std::move(id)), config_(std::move(config)), mission_(id_, params_) {}

CarAgent::~CarAgent() = default;

void CarAgent::receive(Input input) {
  if (fromServer(input)) received_.server_heard = true;
  std::visit(
      [this](auto&& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, Premises>) {
          if (!premises_ && !received_.premises) received_.premises = std::move(m);
        } else if constexpr (std::is_same_v<T, Odometry>) {
          if (m.car_id == id_) received_.odometry.push_back(std::move(m));
        } else if constexpr (std::is_same_v<T, LaserScan>) {
          if (m.car_id == id_) received_.scans.push_back(std::move(m));
        } else if constexpr (std::is_same_v<T, LocalisationFix>) {
          if (m.car_id == id_) received_.fixes.push_back(std::move(m));
        } else if constexpr (std::is_same_v<T, MovingObjects>) {
          received_.moving = std::move(m);
        } else if constexpr (std::is_same_v<T, CarStatus>) {
          if (m.car_id != id_) others_[m.car_id] = std::move(m);
        } else if constexpr (std::is_same_v<T, Assignment>) {
          if (m.car_id == id_) received_.assignments.push_back(std::move(m));
        } else if constexpr (std::is_same_v<T, CarCommand>) {
          if (m.car_id == id_ || m.car_id == kAllCars) received_.commands.push_back(std::move(m));
        }
      },
      std::move(input));
}

void CarAgent::usePremises(Premises p) {
  if (premises_) return;
  premises_ = std::move(p);
  future_ = std::make_unique<FutureModel>(
      StaticObstacleField(premises_->bounds, premises_->solids(), config_.map_field_resolution_m),
      carCover(params_, config_.cover_margin_m));
  future_->setSpeedMargin(config_.speed_margin_s);
  PmpConfig pc{.cycle_s = config_.cycle_s, .horizon_s = config_.planning_horizon_s};
  if (config_.clock == ClockMode::kLockstep) {
    pc.max_nodes = config_.lockstep_nodes;
    pc.max_wall_s = config_.lockstep_wall_guard_s;  // a guard only: the node budget rules
  } else {
    pc.max_nodes = 0;
    pc.max_wall_s = config_.real_time_budget_share * config_.cycle_s;
  }
  navigator_ = std::make_unique<Navigator>(model_, *future_, pc, config_.navigator);
  spdlog::info("{}: premises '{}' ({} places)", id_, premises_->id, premises_->places.size());
}

CarAgentOutputs CarAgent::step(TimeNs now, std::uint64_t tick) {
  CarAgentOutputs out;
  Received taken = std::exchange(received_, Received{});
  if (taken.server_heard) server_heard_ = now;
  if (taken.premises) usePremises(std::move(*taken.premises));
  for (const CarCommand& c : taken.commands) mission_.onCommand(c);
  if (!premises_) return out;
  localise(taken.odometry, taken.fixes);
  if (!localisation_.initialised()) return out;
  if (mission_.state() == MissionState::kAtPickup && now - last_odometry_ > fromSeconds(config_.handed_over_after_s)) {
    // The driver has driven it off: a status from here on would be a car
    // standing in the pick-up zone for good, in everyone else's way.
    spdlog::info("{}: no odometry for {:.0f} s at the pick-up zone: the driver has taken the car; done", id_,
                 config_.handed_over_after_s);
    handed_over_ = true;
    return out;
  }
  if (taken.moving) moving_objects_ = std::move(*taken.moving);
  for (const LaserScan& s : taken.scans) perceive(s, now);
  mission_.ready(now);
  for (const Assignment& a : taken.assignments) {
    if (mission_.onAssignment(a, now)) destination_changed_ = true;
  }
  if (auto r = mission_.pendingRequest(now)) out.requests.push_back(std::move(*r));
  checkSafety(now);
  out.command = drive(now, toSeconds(now), tick, out);
  if (now >= next_status_) {
    next_status_ = now + fromSeconds(config_.status_period_s);
    out.statuses.push_back(status(now));
  }
  if (now >= next_diagnostics_) {
    next_diagnostics_ = now + fromSeconds(config_.diagnostics_period_s);
    out.diagnostics = diagnostics(now);
  }
  return out;
}

void CarAgent::localise(std::vector<Odometry>& odometry, const std::vector<LocalisationFix>& fixes) {
  std::sort(odometry.begin(), odometry.end(), [](const Odometry& a, const Odometry& b) { return a.stamp < b.stamp; });
  for (const Odometry& od : odometry) {
    if (!localisation_.initialised()) {
      // The car is in the world: it arrived at the drop-off zone.
      in_world_ = true;
      const Pose2 start = params_.rearAxleFor(premises_->drop_off.area.pose());
      const double p = config_.start_position_sigma_m, h = config_.start_heading_sigma_rad;
      localisation_.reset(start, Eigen::Vector3d(p * p, p * p, h * h).asDiagonal(), od.stamp);
      spdlog::info("{}: in the world at the drop-off zone ({:.2f}, {:.2f})", id_, start.x(), start.y());
    }
    localisation_.predict({od.stamp, od.speed, od.yaw_rate});
    if (od.stamp > last_odometry_ && last_odometry_ > 0) {
      odometer_m_ += od.speed * toSeconds(od.stamp - last_odometry_);
    }
    last_odometry_ = std::max(last_odometry_, od.stamp);
    speed_ = od.speed;
    steering_ = od.steering;
  }
  for (const LocalisationFix& f : fixes) {
    if (!localisation_.initialised()) continue;
    // The fix is of the body's middle; the filter's state is the rear axle.
    // The infrastructure sees which way the car moves, not which way it
    // faces: in reverse its heading is the opposite.
    double fix_heading = f.pose.heading();
    if (std::abs(normalizeAngle(fix_heading - localisation_.pose().heading())) > 0.5 * M_PI) fix_heading += M_PI;
    const PoseFix fix{.measured = f.measured,
                      .pose = Pose2(f.pose.x(), f.pose.y(), fix_heading),
                      .lever_m = params_.centreAhead(),
                      .covariance = f.covariance,
                      .source = f.source};
    ++fix_outcomes_[localisation_.correct(fix)];
  }
}

void CarAgent::perceive(const LaserScan& s, TimeNs now) {
  last_scan_ = now;
  LaserObservation obs;
  obs.sensor = localisation_.pose() * s.mount;
  obs.angle_min = s.angle_min;
  obs.angle_increment = s.angle_increment;
  obs.range_max = s.range_max;
  obs.ranges = s.ranges;
  std::vector<Vec2> people;
  if (now - moving_objects_.stamp < fromSeconds(config_.tracked_people_max_age_s)) {
    for (const MovingObject& o : moving_objects_.objects) {
      if (o.object_class == ObjectClass::kPedestrian) people.push_back(o.pose.translation());
    }
  }
  perception_.onScan(obs, toSeconds(s.stamp), people);
  scan_seen_ = std::move(obs);
}

void CarAgent::checkSafety(TimeNs now) {
  mission_.setUnsafe("laser lost", last_scan_ && now - *last_scan_ > fromSeconds(config_.laser_timeout_s));
  mission_.setUnsafe("server lost", server_heard_ && now - *server_heard_ > fromSeconds(config_.server_timeout_s));
  mission_.setUnsafe("localisation uncertain", localisation_.positionSigma() > config_.max_position_sigma_m);
}

VehicleState CarAgent::estimate() const {
  const Pose2 p = localisation_.pose();
  return VehicleState{p.x(), p.y(), p.heading(), speed_, steering_};
}

void CarAgent::updateModelOfTheFuture(double t) {
  static_points_ = updateFutureModel(*future_, perception_, id_, params_, localisation_.pose(), t, others_,
                                     moving_objects_, config_.future_sources, &blind_spot_,
                                     scan_seen_ ? &*scan_seen_ : nullptr);
  const NavPhase phase = navigator_->phase();
  standstill_.observe(odometer_m_, t);
  updateFieldSlack(*future_, localisation_.pose(),
                   phase == NavPhase::kArrived || (phase == NavPhase::kLeaving && std::abs(speed_) < config_.moving_speed),
                   standstill_.stoodFor(t), config_.field_slack);
}

std::optional<VehicleCommand> CarAgent::drive(TimeNs now, double t, std::uint64_t tick, CarAgentOutputs& out) {
  const VehicleState ego = estimate();
  const Drive want = mission_.drive();
  if (destination_changed_ || want != driving_) {
    destination_changed_ = false;
    if (want == Drive::kHold) {
      if (navigator_->phase() != NavPhase::kIdle) navigator_->stop(ego, t);
    } else {
      updateModelOfTheFuture(t);
      startDrive(want, ego);
    }
    driving_ = want;
  }
  if (t >= next_cycle_ && navigator_->phase() != NavPhase::kIdle) {
    next_cycle_ = t + config_.cycle_s;
    const auto t0 = std::chrono::steady_clock::now();
    updateModelOfTheFuture(t);
    const auto t1 = std::chrono::steady_clock::now();
    navigator_->cycle(ego, t);
    const auto t2 = std::chrono::steady_clock::now();
    model_ms_max_ = std::max(model_ms_max_, std::chrono::duration<double, std::milli>(t1 - t0).count());
    cycle_ms_max_ = std::max(cycle_ms_max_, std::chrono::duration<double, std::milli>(t2 - t1).count());
    report(ego, now, out);
    // A car that sets off from rest is traced at once, not a trace period
    // later: the moments before it meets something are what a failed run needs.
    const bool setting_off = !in_motion_ && std::abs(ego.speed) >= 0.1;
    if (std::abs(ego.speed) >= 0.1) in_motion_ = true;
    if (std::abs(ego.speed) < 0.03) in_motion_ = false;
    if ((t >= next_trace_ || setting_off) && spdlog::should_log(spdlog::level::debug)) {
      next_trace_ = t + config_.trace_period_s;
      trace(ego, t, setting_off);
      model_ms_max_ = cycle_ms_max_ = 0.0;
    }
  }
  if (!in_world_) return std::nullopt;
  VehicleControl control;
  if (navigator_->phase() == NavPhase::kIdle) {
    // Nowhere to go yet: hold the car with the brakes.
    control = model_.clamp({-std::copysign(params_.max_deceleration, speed_) *
                                std::min(1.0, std::abs(speed_) / config_.hold_full_brake_speed),
                            0.0},
                           speed_);
  } else {
    control = navigator_->command(ego, t);
  }
  return VehicleCommand{.stamp = now, .car_id = id_, .tick = tick, .control = control};
}

void CarAgent::startDrive(Drive want, const VehicleState& ego) {
  // The itinerary with its lanes' widths and sides from the map.
  std::vector<LaneWaypoint> points = laneWaypoints(premises_->lane_graph, mission_.itinerary());
  if (points.empty()) {
    mission_.failed("the assignment has no itinerary");
    return;
  }
  if (want == Drive::kToPlace) {
    const Place* place = premises_->findPlace(mission_.placeId());
    if (place == nullptr) {
      mission_.failed(fmt::format("assigned place '{}' is not in the premises", mission_.placeId()));
      return;
    }
    if (navigator_->stopped() && destination_ == place->id) {
      navigator_->resume();
    } else {
      navigator_->toPlace(points, *place);
      spdlog::info("{}: driving to place {} ({} waypoints)", id_, place->id, points.size());
    }
    destination_ = place->id;
    return;
  }
  if (navigator_->stopped() && destination_ == "pick-up") {
    navigator_->resume();
  } else {
    const PlanGoal goal = zoneStop(premises_->pick_up, points.back().pose.heading(), params_, config_.zone_stop_margin_m);
    points = itineraryIntoZone(std::move(points), premises_->pick_up);
    const Place* from = premises_->findPlace(mission_.placeId());
    const bool in_place = from != nullptr && from->footprint().contains(params_.centreOf(ego.pose()).translation());
    navigator_->toPose(points, goal, in_place ? from : nullptr, ego.pose());
    spdlog::info("{}: driving to the pick-up zone{}", id_, in_place ? ", out of place " + from->id : "");
  }
  destination_ = "pick-up";
}

void CarAgent::report(const VehicleState& ego, TimeNs now, CarAgentOutputs& out) {
  // In the pick-up zone and at rest is there, whatever the navigator says:
  // the middle far enough inside for the world, which judges the true one,
  // to agree (3 sigma of the localisation), and no farther, or a car
  // standing near the zone's edge is collected without having said so.
  const double margin = std::max(config_.min_zone_margin_m, 3.0 * localisation_.positionSigma());
  if (driving_ == Drive::kToPickup && mission_.state() != MissionState::kAtPickup &&
      std::abs(ego.speed) < config_.at_rest_speed && middleInZone(premises_->pick_up, ego.pose(), params_, margin)) {
    spdlog::info("{}: at the pick-up zone", id_);
    mission_.atPickup();
    return;
  }
  switch (navigator_->phase()) {
    case NavPhase::kLeaving:
    case NavPhase::kDriving:
      if (std::abs(ego.speed) > config_.moving_speed) mission_.moving();
      break;
    case NavPhase::kManoeuvring:
      mission_.manoeuvring();
      break;
    case NavPhase::kArrived:
      if (driving_ == Drive::kToPlace && mission_.state() != MissionState::kParked) {
        spdlog::info("{}: parked in {}", id_, mission_.placeId());
        mission_.parked();
        // Said at once, even when a retrieval that came early follows now:
        // the server marks the place occupied.
        out.statuses.push_back(status(now, MissionState::kParked));
        if (mission_.drive() == Drive::kToPickup) destination_changed_ = true;
      } else if (driving_ == Drive::kToPickup && mission_.state() != MissionState::kAtPickup && !warned_outside_) {
        // The stop's tolerances keep its middle inside the zone; a car here
        // stands short of it, and says so rather than arriving.
        spdlog::warn("{}: stopped at the pick-up goal but not inside the zone", id_);
        warned_outside_ = true;
      }
      break;
    case NavPhase::kIdle:
      break;
  }
}

CarStatus CarAgent::status(TimeNs now, std::optional<MissionState> said) {
  CarStatus s;
  s.stamp = now;
  s.car_id = id_;
  s.state = {now, estimate()};
  s.covariance = localisation_.covariance();
  s.mission = said.value_or(mission_.state());
  s.place_id = mission_.placeId();
  s.reason = mission_.reason();
  if (navigator_ && navigator_->phase() != NavPhase::kIdle) {
    const double t = toSeconds(now);
    for (const auto& ts : navigator_->driver().committed()) {
      if (ts.t < t - 0.05) continue;
      if (s.trajectory.size() >= config_.status_trajectory_samples) break;
      s.trajectory.push_back({fromSeconds(ts.t), ts.state});
    }
  }
  if (s.mission != last_reported_) {
    spdlog::info("{}: {}{}", id_, toString(s.mission), s.reason.empty() ? "" : " (" + s.reason + ")");
    last_reported_ = s.mission;
  }
  return s;
}

Diagnostics CarAgent::diagnostics(TimeNs now) const {
  Diagnostics d;
  d.stamp = now;
  d.process_id = id_;
  d.counters["requests_sent"] = mission_.requestsSent();
  d.counters["refusals"] = mission_.refusals();
  d.counters["replacements"] = mission_.replacements();
  const auto outcome = [this](FixOutcome o) {
    const auto it = fix_outcomes_.find(o);
    return it == fix_outcomes_.end() ? std::uint64_t{0} : it->second;
  };
  d.counters["fixes.fused"] = outcome(FixOutcome::kFused);
  d.counters["fixes.rejected"] = outcome(FixOutcome::kRejected);
  d.counters["fixes.ignored_unreliable"] = outcome(FixOutcome::kIgnoredUnreliable);
  d.counters["fixes.too_old"] = outcome(FixOutcome::kTooOld);
  d.counters["scans"] = perception_.scans();
  if (navigator_) {
    const auto& stats = navigator_->driver().stats();
    d.counters["planning.cycles"] = static_cast<std::uint64_t>(stats.cycles);
    d.counters["planning.emergencies"] = static_cast<std::uint64_t>(stats.emergencies);
    d.counters["planning.off_track"] = static_cast<std::uint64_t>(stats.off_track);
  }
  std::vector<std::string> problems;
  for (const auto& [source, health] : localisation_.sources()) {
    if (!health.reliable) problems.push_back(fmt::format("localisation input '{}' unreliable", source));
  }
  if (mission_.state() == MissionState::kStopped) problems.push_back("stopped: " + mission_.reason());
  if (mission_.state() == MissionState::kFailed) problems.push_back("failed: " + mission_.reason());
  d.health = mission_.state() == MissionState::kFailed ? Health::kFailed
             : problems.empty()                        ? Health::kOk
                                                       : Health::kDegraded;
  for (const std::string& p : problems) d.detail += (d.detail.empty() ? "" : "; ") + p;
  return d;
}

}  // namespace avp::car
