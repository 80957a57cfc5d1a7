// car_agent: one car's on-board system over DDS — the protocol with the
// parking server, localisation (odometry and the car park's fixes),
// perception (laser scans into the WOG and the BOF), Partial Motion
// Planning and the vehicle commands. See README.md "Car agent".
#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "avp/car/car_perception.hpp"
#include "avp/car/future_sources.hpp"
#include "avp/car/localisation_filter.hpp"
#include "avp/car/mission.hpp"
#include "avp/car/navigator.hpp"
#include "avp/car/zone_stop.hpp"
#include "avp/dds/reader.hpp"
#include "avp/dds/shutdown.hpp"
#include "avp/dds/writer.hpp"
#include "avp/premises/premises_loader.hpp"
#include "avp/util/expected.hpp"
#include "avp/util/logging.hpp"

namespace avp::car {
namespace {

using namespace std::chrono_literals;

struct Options {
  std::string id;
  ClockMode clock = ClockMode::kLockstep;
  long nodes = 150;             // lockstep: tree nodes per planning cycle
  double cycle_s = 0.1;         // delta_c
  double command_period_s = 0.02;  // real mode: commands at 50 Hz
  double server_timeout_s = 10.0;
  double laser_timeout_s = 1.0;
  double max_position_sigma_m = 0.5;
  double status_period_s = 0.1;
  double corridor_m = 0.0;  // NavigatorConfig::corridor_half_width_m
  std::optional<std::string> map;
};

// What the DDS threads hand to the main loop.
struct Inbox {
  std::mutex mutex;
  std::condition_variable changed;
  std::optional<Premises> premises;
  std::vector<Odometry> odometry;
  std::vector<LaserScan> scans;
  std::vector<LocalisationFix> fixes;
  std::optional<MovingObjects> moving;
  std::map<std::string, CarStatus> others;
  std::vector<Assignment> assignments;
  std::vector<CarCommand> commands;
  std::deque<ClockTick> ticks;
  TimeNs server_heard = std::numeric_limits<TimeNs>::min();  // our clock
  bool server_heard_once = false;
  RejectionCounters rejected;
};

class CarNode {
 public:
  CarNode(const Options& o, dds::Participant& participant) : o_(o), mission_(o.id, params_) {
    status_ = valueOrThrow(dds::Writer<avp_msg::CarStatus>::create(participant, dds::topics::kCarStatus));
    requests_ = valueOrThrow(dds::Writer<avp_msg::ParkingRequest>::create(participant, dds::topics::kRequest));
    vehicle_ = valueOrThrow(dds::Writer<avp_msg::VehicleCommand>::create(participant, dds::topics::kSimVehicleCommand));
    acks_ = valueOrThrow(dds::Writer<avp_msg::TickAck>::create(participant, dds::topics::kSimTickAck));
    diagnostics_ = valueOrThrow(dds::Writer<avp_msg::Diagnostics>::create(participant, dds::topics::kDiagnostics));
    const auto heard = [this] {
      inbox_.server_heard = now();
      inbox_.server_heard_once = true;
    };
    premises_reader_ = reader<avp_msg::Premises, Premises>(participant, dds::topics::kPremises, [this, heard](Premises p) {
      heard();
      inbox_.premises = std::move(p);
    });
    assignments_ = reader<avp_msg::Assignment, Assignment>(participant, dds::topics::kAssignment, [this, heard](Assignment a) {
      heard();
      if (a.car_id == o_.id) inbox_.assignments.push_back(std::move(a));
    });
    commands_ = reader<avp_msg::CarCommand, CarCommand>(participant, dds::topics::kCommand, [this](CarCommand c) {
      if (c.car_id == o_.id || c.car_id == kAllCars) inbox_.commands.push_back(std::move(c));
    });
    fixes_ = reader<avp_msg::LocalisationFix, LocalisationFix>(participant, dds::topics::kLocalisationFix,
                                                               [this, heard](LocalisationFix f) {
                                                                 heard();
                                                                 if (f.car_id == o_.id) inbox_.fixes.push_back(std::move(f));
                                                               });
    moving_ = reader<avp_msg::MovingObjects, MovingObjects>(participant, dds::topics::kMovingObjects,
                                                            [this, heard](MovingObjects m) {
                                                              heard();
                                                              inbox_.moving = std::move(m);
                                                            });
    diagnostics_reader_ = reader<avp_msg::Diagnostics, Diagnostics>(participant, dds::topics::kDiagnostics,
                                                                    [heard](const Diagnostics& d) {
                                                                      if (d.process_id == "parking_server") heard();
                                                                    });
    others_ = reader<avp_msg::CarStatus, CarStatus>(participant, dds::topics::kCarStatus, [this](CarStatus s) {
      if (s.car_id != o_.id) inbox_.others[s.car_id] = std::move(s);
    });
    odometry_ = reader<avp_msg::Odometry, Odometry>(participant, dds::topics::kSimOdometry, [this](Odometry od) {
      if (od.car_id == o_.id) inbox_.odometry.push_back(od);
    });
    scans_ = reader<avp_msg::LaserScan, LaserScan>(participant, dds::topics::kSimLaserScan, [this](LaserScan s) {
      if (s.car_id == o_.id) inbox_.scans.push_back(std::move(s));
    });
    if (o.clock == ClockMode::kLockstep) {
      ticks_ = reader<avp_msg::ClockTick, ClockTick>(participant, dds::topics::kSimClock,
                                                     [this](const ClockTick& t) { inbox_.ticks.push_back(t); });
    }
    if (o.map) {
      auto loaded = loadPremisesFile(*o.map);
      if (!loaded) throw std::invalid_argument(loaded.error().format());
      setPremises(std::move(*loaded));
    }
  }

  int run() {
    spdlog::info("{}: waiting for the premises and for the car to be in the world ({} clock)", o_.id,
                 toString(o_.clock));
    while (!dds::ShutdownSignal::requested() && !handed_over_) {
      if (o_.clock == ClockMode::kLockstep) {
        std::optional<ClockTick> tick;
        {
          std::unique_lock lock(inbox_.mutex);
          inbox_.changed.wait_for(lock, 100ms, [&] { return !inbox_.ticks.empty(); });
          if (inbox_.ticks.empty()) continue;
          tick = inbox_.ticks.front();
          inbox_.ticks.pop_front();
        }
        if (tick->tick <= last_tick_ && last_tick_ != 0) {
          acks_->write(dds::toIdl(TickAck{tick->sim_time, o_.id, tick->tick}));  // a repeated tick: answer again
          continue;
        }
        sim_time_ = tick->sim_time;
        awaitOdometry(tick->tick);
        step(tick->tick);
        last_tick_ = tick->tick;
        acks_->write(dds::toIdl(TickAck{now(), o_.id, tick->tick}));
      } else {
        const auto next = std::chrono::steady_clock::now() + std::chrono::nanoseconds(fromSeconds(o_.command_period_s));
        step(0);
        std::this_thread::sleep_until(next);
      }
    }
    return 0;
  }

 private:
  template <typename Idl, typename Domain, typename F>
  std::unique_ptr<dds::Reader<Idl>> reader(dds::Participant& participant, const dds::TopicSpec& spec, F on_valid) {
    return valueOrThrow(dds::Reader<Idl>::create(
        participant, spec,
        {.on_sample = dds::validated<Idl>(spec.name, inbox_.rejected, &context_,
                                          [this, on_valid](const Domain& m, const dds::SampleMeta&) {
                                            {
                                              std::lock_guard lock(inbox_.mutex);
                                              on_valid(m);
                                            }
                                            inbox_.changed.notify_all();
                                          })}));
  }

  // Lockstep: the time of the tick being handled (read by the DDS threads too).
  TimeNs now() const { return o_.clock == ClockMode::kLockstep ? sim_time_.load() : RealClock().now(); }
  double nowS() const { return toSeconds(now()); }

  // Lockstep: the odometry of this tick travels on its own topic and may
  // come just after the tick; once the car is driven, wait briefly for it,
  // so that a run does not depend on which arrived first.
  void awaitOdometry(std::uint64_t tick) {
    if (!car_seen_) return;
    std::unique_lock lock(inbox_.mutex);
    inbox_.changed.wait_for(lock, 50ms, [&] {
      for (const Odometry& od : inbox_.odometry) {
        if (od.tick >= tick) return true;
      }
      return false;
    });
  }

  void setPremises(Premises p) {
    if (premises_) return;  // the map does not change under a running car
    premises_ = std::move(p);
    context_.premises = &*premises_;
    future_ = std::make_unique<FutureModel>(StaticObstacleField(premises_->bounds, premises_->solids(), 0.025),
                                            carCover(params_, kCarMargin));
    future_->setSpeedMargin(kSpeedMargin);
    PmpConfig pc;
    pc.horizon_s = 8.0;
    pc.cycle_s = o_.cycle_s;
    if (o_.clock == ClockMode::kLockstep) {
      pc.max_nodes = o_.nodes;
      // A guard only (the node budget rules): the simulator drops a process
      // that does not answer a tick within 2 s.
      pc.max_wall_s = 0.5;
    } else {
      pc.max_nodes = 0;
      pc.max_wall_s = 0.8 * o_.cycle_s;
    }
    NavigatorConfig nc;
    nc.corridor_half_width_m = o_.corridor_m;
    navigator_ = std::make_unique<Navigator>(model_, *future_, pc, nc);
    spdlog::info("{}: premises '{}' ({} places)", o_.id, premises_->id, premises_->places.size());
  }

  void step(std::uint64_t tick) {
    Inbox taken;
    {
      std::lock_guard lock(inbox_.mutex);
      if (inbox_.premises && !premises_) taken.premises = std::move(inbox_.premises);
      taken.odometry.swap(inbox_.odometry);
      taken.scans.swap(inbox_.scans);
      taken.fixes.swap(inbox_.fixes);
      taken.moving = std::move(inbox_.moving);
      inbox_.moving.reset();
      taken.assignments.swap(inbox_.assignments);
      taken.commands.swap(inbox_.commands);
      others_status_ = inbox_.others;
      server_heard_ = inbox_.server_heard;
      server_heard_once_ = inbox_.server_heard_once;
    }
    if (taken.premises) setPremises(std::move(*taken.premises));
    for (const CarCommand& c : taken.commands) mission_.onCommand(c);
    if (!premises_) return;
    localise(taken);
    if (!localisation_.initialised()) return;
    if (mission_.state() == MissionState::kAtPickup && now() - last_odometry_ > fromSeconds(kHandedOverAfterS)) {
      // The driver has driven it off: a status from here on would be a car
      // standing in the pick-up zone for good, in everyone else's way.
      spdlog::info("{}: no odometry for {:.0f} s at the pick-up zone: the driver has taken the car; done", o_.id,
                   kHandedOverAfterS);
      handed_over_ = true;
      return;
    }
    if (taken.moving) moving_objects_ = std::move(*taken.moving);
    for (const LaserScan& s : taken.scans) perceive(s);
    mission_.ready(now());
    for (const Assignment& a : taken.assignments) {
      if (mission_.onAssignment(a, now())) destination_changed_ = true;
    }
    if (auto r = mission_.pendingRequest(now())) requests_->write(dds::toIdl(*r));
    checkSafety();
    drive(tick);
    if (now() >= next_status_) {
      next_status_ = now() + fromSeconds(o_.status_period_s);
      publishStatus();
    }
    if (now() >= next_diagnostics_) {
      next_diagnostics_ = now() + fromSeconds(1.0);
      publishDiagnostics();
    }
  }

  void localise(Inbox& taken) {
    std::sort(taken.odometry.begin(), taken.odometry.end(),
              [](const Odometry& a, const Odometry& b) { return a.stamp < b.stamp; });
    for (const Odometry& od : taken.odometry) {
      if (!localisation_.initialised()) {
        // The car is in the world: it arrived at the drop-off zone.
        car_seen_ = true;
        const Pose2 start = params_.rearAxleFor(premises_->drop_off.area.pose());
        localisation_.reset(start, Eigen::Vector3d(0.09, 0.09, 0.01).asDiagonal(), od.stamp);
        spdlog::info("{}: in the world at the drop-off zone ({:.2f}, {:.2f})", o_.id, start.x(), start.y());
      }
      localisation_.predict({od.stamp, od.speed, od.yaw_rate});
      if (od.stamp > last_odometry_ && last_odometry_ > 0) {
        odometer_m_ += od.speed * toSeconds(od.stamp - last_odometry_);
      }
      last_odometry_ = std::max(last_odometry_, od.stamp);
      speed_ = od.speed;
      steering_ = od.steering;
    }
    for (const LocalisationFix& f : taken.fixes) {
      if (!localisation_.initialised()) continue;
      // The fix is of the body's middle; the filter's state is the rear axle.
      PoseFix fix;
      fix.measured = f.measured;
      // The infrastructure sees which way the car moves, not which way it
      // faces: in reverse its heading is the opposite.
      double fix_heading = f.pose.heading();
      if (std::abs(normalizeAngle(fix_heading - localisation_.pose().heading())) > 0.5 * M_PI) fix_heading += M_PI;
      fix.pose = Pose2(f.pose.x(), f.pose.y(), fix_heading);
      fix.lever_m = params_.centreAhead();
      fix.covariance = f.covariance;
      fix.source = f.source;
      const FixOutcome outcome = localisation_.correct(fix);
      ++fix_outcomes_[outcome];
    }
  }

  void perceive(const LaserScan& s) {
    last_scan_ = now();
    LaserObservation obs;
    obs.sensor = localisation_.pose() * s.mount;
    obs.angle_min = s.angle_min;
    obs.angle_increment = s.angle_increment;
    obs.range_max = s.range_max;
    obs.ranges = s.ranges;
    std::vector<Vec2> people;
    if (now() - moving_objects_.stamp < fromSeconds(1.0)) {
      for (const MovingObject& o : moving_objects_.objects) {
        if (o.object_class == ObjectClass::kPedestrian) people.push_back(o.pose.translation());
      }
    }
    perception_.onScan(obs, toSeconds(s.stamp), people);
    scan_seen_ = std::move(obs);
  }

  void checkSafety() {
    const bool laser_lost = last_scan_ && now() - *last_scan_ > fromSeconds(o_.laser_timeout_s);
    mission_.setUnsafe("laser lost", laser_lost);
    const bool server_lost = server_heard_once_ && now() - server_heard_ > fromSeconds(o_.server_timeout_s);
    mission_.setUnsafe("server lost", server_lost);
    mission_.setUnsafe("localisation uncertain", localisation_.positionSigma() > o_.max_position_sigma_m);
  }

  VehicleState estimate() const {
    const Pose2 p = localisation_.pose();
    return VehicleState{p.x(), p.y(), p.heading(), speed_, steering_};
  }

  void updateModelOfTheFuture(double t) {
    static_points_ = updateFutureModel(*future_, perception_, o_.id, params_, localisation_.pose(), t, others_status_,
                                       moving_objects_, {}, &blind_spot_, scan_seen_ ? &*scan_seen_ : nullptr);
    const NavPhase phase = navigator_->phase();
    standstill_.observe(odometer_m_, t);
    updateFieldSlack(*future_, localisation_.pose(),
                     phase == NavPhase::kArrived || (phase == NavPhase::kLeaving && std::abs(speed_) < 0.05),
                     standstill_.stoodFor(t));
  }

  void drive(std::uint64_t tick) {
    const double t = nowS();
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
      next_cycle_ = t + o_.cycle_s;
      const auto t0 = std::chrono::steady_clock::now();
      updateModelOfTheFuture(t);
      const auto t1 = std::chrono::steady_clock::now();
      navigator_->cycle(ego, t);
      const auto t2 = std::chrono::steady_clock::now();
      model_ms_max_ = std::max(model_ms_max_, std::chrono::duration<double, std::milli>(t1 - t0).count());
      cycle_ms_max_ = std::max(cycle_ms_max_, std::chrono::duration<double, std::milli>(t2 - t1).count());
      report(ego);
      // A car that sets off from rest is traced at once, not up to 2 s later:
      // the moments before it meets something are what a failed run needs
      // (a kill-car run, 2026-12-20: a car moved 0.16 m between two traces
      // and touched a walker; what it followed was not in the log).
      const bool setting_off = !in_motion_ && std::abs(ego.speed) >= 0.1;
      if (std::abs(ego.speed) >= 0.1) in_motion_ = true;
      if (std::abs(ego.speed) < 0.03) in_motion_ = false;
      if ((t >= next_trace_ || setting_off) && spdlog::should_log(spdlog::level::debug)) {
        next_trace_ = t + 2.0;
        if (setting_off) {
          const VehicleState ahead = stateAt(navigator_->driver().committed(), t + 1.0, model_);
          spdlog::debug("{}: sets off at t {:.2f}, {:.2f} m/s, following a path {}, committed {:.2f} m/s in 1 s at "
                        "({:.2f}, {:.2f})",
                        o_.id, t, ego.speed, navigator_->driver().followingPath(), ahead.speed, ahead.x, ahead.y);
        }
        const auto& st = navigator_->driver().stats();
        // What is nearest the car's middle, moving and standing.
        const Vec2 middle = params_.centreOf(ego.pose()).translation();
        std::string nearest = "-", near_ones;
        double nearest_d = std::numeric_limits<double>::infinity();
        for (const PredictedObstacle& m : future_->movingObstacles()) {
          const double d = (m.positionAt(t) - middle).norm();
          if (d < 6.0 + m.spreadAt(t)) near_ones += fmt::format(" {}@{:.1f}+-{:.1f}", m.id, d, m.spreadAt(t));
          if (d < nearest_d) {
            nearest_d = d;
            nearest = m.id;
          }
        }
        Vec2 nearest_point = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
        double nearest_point_d = std::numeric_limits<double>::infinity();
        for (const Vec2& p : future_->occupiedPoints()) {
          if ((p - middle).norm() < nearest_point_d) {
            nearest_point_d = (p - middle).norm();
            nearest_point = p;
          }
        }
        const auto [closest, gap] = future_->closestMovingObstacle(ego.pose(), t);
        spdlog::debug("{}: nearest mover {} at {:.2f} m, nearest static point ({:.2f}, {:.2f}); movers within 6 m of it "
                      "(+ spread):{}; the moving clearance's: {} at ({:.2f}, {:.2f}), {} path poses, gap {:.2f} m",
                      o_.id, nearest, nearest_d, nearest_point.x(), nearest_point.y(), near_ones,
                      closest ? closest->id : "-", closest ? closest->poseAt(t).x() : NAN,
                      closest ? closest->poseAt(t).y() : NAN, closest ? closest->path.size() : std::size_t{0}, gap);
        spdlog::debug("{}: t {:.1f} at ({:.2f}, {:.2f}, {:.2f} rad, {:.2f} m/s) sigma {:.2f} m, phase {}, path {}, "
                      "{:.1f} m to go, cycles {} replaced {} kept {} emergencies {} off track {} retries {}, {} static points, {} movers ({} remembered), "
                      "clearance static {:.2f} m (slack {:.2f}, map {:.2f}) moving {:.2f} m, max ms: model {:.1f} cycle {:.1f}",
                      o_.id, t, ego.x, ego.y, ego.heading, ego.speed, localisation_.positionSigma(),
                      static_cast<int>(navigator_->phase()), navigator_->driver().followingPath(), navigator_->remaining(),
                      st.cycles, st.replaced, st.kept, st.emergencies, st.off_track, navigator_->retries(), static_points_,
                      future_->movingObstacles().size(), blind_spot_.remembered(), future_->staticClearance(ego.pose()), future_->staticSlack(), future_->fieldSlack(),
                      gap, model_ms_max_, cycle_ms_max_);
        if (const auto& entry = navigator_->entry()) {
          // Room below the least a manoeuvre must keep: no entry kept it, this is the quarter circle.
          // The goal's clearance, and 0.5 m to either side of it: whether the
          // stop itself is where the planner may not go.
          const Pose2& g = entry->final_goal.pose;
          spdlog::debug("{}: into the place {}, from ({:.2f}, {:.2f}, {:.2f} rad), room {:.3f} m, radius {:.2f} m; "
                        "clearance at the stop ({:.2f}, {:.2f}) {:.3f} m, 0.5 m left of it {:.3f}, right {:.3f}",
                        o_.id, entry->reverse_in ? "tail first" : "forward", entry->manoeuvre.start.x(),
                        entry->manoeuvre.start.y(), entry->manoeuvre.start.heading(), entry->room,
                        entry->turning_radius, g.x(), g.y(), future_->staticClearanceWithSlack(g),
                        future_->staticClearanceWithSlack(g * Pose2(0.0, 0.5, 0.0)),
                        future_->staticClearanceWithSlack(g * Pose2(0.0, -0.5, 0.0)));
        }
        if (const Navigator::Remedy& r = navigator_->lastRemedy(); r.t >= 0.0) {
          static constexpr const char* kStops[] = {"-", "the horizon", "something standing", "something moving",
                                                   "a cusp"};
          spdlog::debug("{}: last remedy at t {:.1f}: {} ({:.1f} m), {}; {} of {} samples free, stopped by {}", o_.id,
                        r.t, r.what, r.check.length_m, r.check.committed ? "committed" : "refused", r.check.free,
                        r.check.samples, kStops[static_cast<int>(r.check.stopped_by)]);
        }
        model_ms_max_ = cycle_ms_max_ = 0.0;
      }
    }
    if (!car_seen_) return;
    if (navigator_->phase() == NavPhase::kIdle) {
      // Nowhere to go yet: hold the car with the brakes.
      send(tick, model_.clamp({-std::copysign(params_.max_deceleration, speed_) * std::min(1.0, std::abs(speed_) / 0.1), 0.0},
                              speed_));
      return;
    }
    send(tick, navigator_->command(ego, t));
  }

  void startDrive(Drive want, const VehicleState& ego) {
    std::vector<Pose2> points;
    for (const Waypoint& w : mission_.itinerary()) points.push_back(w.pose);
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
        spdlog::info("{}: driving to place {} ({} waypoints)", o_.id, place->id, points.size());
      }
      destination_ = place->id;
    } else {
      if (navigator_->stopped() && destination_ == "pick-up") {
        navigator_->resume();
      } else {
        const PlanGoal goal = zoneStop(premises_->pick_up, points.back().heading(), params_, kZoneStopMargin);
        points = itineraryIntoZone(std::move(points), premises_->pick_up);
        const Place* from = premises_->findPlace(mission_.placeId());
        const bool in_place = from != nullptr && from->footprint().contains(params_.centreOf(ego.pose()).translation());
        navigator_->toPose(points, goal, in_place ? from : nullptr, ego.pose());
        spdlog::info("{}: driving to the pick-up zone{}", o_.id, in_place ? ", out of place " + from->id : "");
      }
      destination_ = "pick-up";
    }
  }

  void report(const VehicleState& ego) {
    // In the pick-up zone and at rest is there, whatever the navigator
    // says: the middle far enough inside for the world, which judges the
    // true one, to agree (3 sigma of the localisation), and no farther, or a
    // car standing near the zone's edge is collected without having said so.
    const double margin = std::max(kMinZoneMargin, 3.0 * localisation_.positionSigma());
    if (driving_ == Drive::kToPickup && mission_.state() != MissionState::kAtPickup && std::abs(ego.speed) < 0.2 &&
        middleInZone(premises_->pick_up, ego.pose(), params_, margin)) {
      spdlog::info("{}: at the pick-up zone", o_.id);
      mission_.atPickup();
      return;
    }
    switch (navigator_->phase()) {
      case NavPhase::kLeaving:
      case NavPhase::kDriving:
        if (std::abs(ego.speed) > 0.05) mission_.moving();
        break;
      case NavPhase::kManoeuvring:
        mission_.manoeuvring();
        break;
      case NavPhase::kArrived:
        if (driving_ == Drive::kToPlace && mission_.state() != MissionState::kParked) {
          spdlog::info("{}: parked in {}", o_.id, mission_.placeId());
          mission_.parked();
          // Said at once, even when a retrieval that came early follows now:
          // the server marks the place occupied.
          publishStatus(MissionState::kParked);
          if (mission_.drive() == Drive::kToPickup) destination_changed_ = true;
        } else if (driving_ == Drive::kToPickup && mission_.state() != MissionState::kAtPickup && !warned_outside_) {
          // The stop's tolerances keep its middle inside the zone; a car
          // here stands short of it, and says so rather than arriving.
          spdlog::warn("{}: stopped at the pick-up goal but not inside the zone", o_.id);
          warned_outside_ = true;
        }
        break;
      case NavPhase::kIdle:
        break;
    }
  }

  void send(std::uint64_t tick, const VehicleControl& control) {
    vehicle_->write(dds::toIdl(VehicleCommand{now(), o_.id, tick, control}));
  }

  void publishStatus(std::optional<MissionState> said = std::nullopt) {
    CarStatus s;
    s.stamp = now();
    s.car_id = o_.id;
    s.state = {now(), estimate()};
    s.covariance = localisation_.covariance();
    s.mission = said.value_or(mission_.state());
    s.place_id = mission_.placeId();
    s.reason = mission_.reason();
    if (navigator_ && navigator_->phase() != NavPhase::kIdle) {
      const Trajectory& committed = navigator_->driver().committed();
      const double t = nowS();
      for (const auto& ts : committed) {
        if (ts.t < t - 0.05) continue;
        if (s.trajectory.size() >= 100) break;
        s.trajectory.push_back({fromSeconds(ts.t), ts.state});
      }
    }
    status_->write(dds::toIdl(s));
    if (s.mission != last_reported_) {
      spdlog::info("{}: {}{}", o_.id, toString(s.mission), s.reason.empty() ? "" : " (" + s.reason + ")");
      last_reported_ = s.mission;
    }
  }

  void publishDiagnostics() {
    Diagnostics d;
    d.stamp = now();
    d.process_id = o_.id;
    inbox_.rejected.addTo(d.counters);
    d.counters["requests_sent"] = mission_.requestsSent();
    d.counters["refusals"] = mission_.refusals();
    d.counters["replacements"] = mission_.replacements();
    d.counters["fixes.fused"] = fix_outcomes_[FixOutcome::kFused];
    d.counters["fixes.rejected"] = fix_outcomes_[FixOutcome::kRejected];
    d.counters["fixes.ignored_unreliable"] = fix_outcomes_[FixOutcome::kIgnoredUnreliable];
    d.counters["fixes.too_old"] = fix_outcomes_[FixOutcome::kTooOld];
    d.counters["scans"] = perception_.scans();
    if (navigator_) {
      d.counters["planning.cycles"] = static_cast<std::uint64_t>(navigator_->driver().stats().cycles);
      d.counters["planning.emergencies"] = static_cast<std::uint64_t>(navigator_->driver().stats().emergencies);
      d.counters["planning.off_track"] = static_cast<std::uint64_t>(navigator_->driver().stats().off_track);
    }
    std::vector<std::string> problems;
    for (const auto& [source, health] : localisation_.sources()) {
      if (!health.reliable) problems.push_back(fmt::format("localisation input '{}' unreliable", source));
    }
    if (mission_.state() == MissionState::kStopped) problems.push_back("stopped: " + mission_.reason());
    if (mission_.state() == MissionState::kFailed) problems.push_back("failed: " + mission_.reason());
    d.health = mission_.state() == MissionState::kFailed ? Health::kFailed : problems.empty() ? Health::kOk : Health::kDegraded;
    for (const std::string& p : problems) d.detail += (d.detail.empty() ? "" : "; ") + p;
    diagnostics_->write(dds::toIdl(d));
  }

  // The cover's margin and the speed margin of the model of the future, as
  // in the scenario evaluation (bench/pmp_scenarios.cpp).
  static constexpr double kCarMargin = 0.04;
  static constexpr double kSpeedMargin = 0.08;

  const Options& o_;
  VehicleParams params_;
  VehicleModel model_{params_};
  MissionController mission_;
  LocalisationFilter localisation_;
  CarPerception perception_;
  dds::ValidationContext context_;
  Inbox inbox_;
  std::optional<Premises> premises_;
  std::unique_ptr<FutureModel> future_;
  std::unique_ptr<Navigator> navigator_;
  MovingObjects moving_objects_;
  std::map<std::string, CarStatus> others_status_;
  TimeNs server_heard_ = 0;
  bool server_heard_once_ = false;
  std::optional<TimeNs> last_scan_;
  std::optional<LaserObservation> scan_seen_;  // the latest scan, in the world frame
  BlindSpotMemory blind_spot_;
  Standstill standstill_;
  double odometer_m_ = 0.0;  // signed: forward less backward
  double speed_ = 0.0, steering_ = 0.0;
  bool car_seen_ = false;
  TimeNs last_odometry_ = 0;
  bool handed_over_ = false;  // at the pick-up zone, and the car gone: the agent ends
  bool destination_changed_ = false;
  Drive driving_ = Drive::kHold;
  std::string destination_;
  std::atomic<TimeNs> sim_time_{0};
  std::uint64_t last_tick_ = 0;
  double next_cycle_ = 0.0;
  double next_trace_ = 0.0;
  bool in_motion_ = false;  // since |speed| reached 0.1 m/s, until under 0.03
  double model_ms_max_ = 0.0, cycle_ms_max_ = 0.0;
  std::size_t static_points_ = 0;
  TimeNs next_status_ = 0, next_diagnostics_ = 0;
  MissionState last_reported_ = MissionState::kArrived;
  bool warned_outside_ = false;
  // m: the pick-up stop keeps the middle this far inside the zone (more
  // than the localisation is ever off by), and the arrival asks at least
  // kMinZoneMargin.
  static constexpr double kZoneStopMargin = 0.5;
  static constexpr double kMinZoneMargin = 0.1;
  // s without odometry, at rest in the pick-up zone, after which the car has
  // been taken away (the car sends odometry at 50 Hz).
  static constexpr double kHandedOverAfterS = 1.0;
  std::map<FixOutcome, std::uint64_t> fix_outcomes_;
  std::unique_ptr<dds::Writer<avp_msg::CarStatus>> status_;
  std::unique_ptr<dds::Writer<avp_msg::ParkingRequest>> requests_;
  std::unique_ptr<dds::Writer<avp_msg::VehicleCommand>> vehicle_;
  std::unique_ptr<dds::Writer<avp_msg::TickAck>> acks_;
  std::unique_ptr<dds::Writer<avp_msg::Diagnostics>> diagnostics_;
  std::unique_ptr<dds::Reader<avp_msg::Premises>> premises_reader_;
  std::unique_ptr<dds::Reader<avp_msg::Assignment>> assignments_;
  std::unique_ptr<dds::Reader<avp_msg::CarCommand>> commands_;
  std::unique_ptr<dds::Reader<avp_msg::LocalisationFix>> fixes_;
  std::unique_ptr<dds::Reader<avp_msg::MovingObjects>> moving_;
  std::unique_ptr<dds::Reader<avp_msg::Diagnostics>> diagnostics_reader_;
  std::unique_ptr<dds::Reader<avp_msg::CarStatus>> others_;
  std::unique_ptr<dds::Reader<avp_msg::Odometry>> odometry_;
  std::unique_ptr<dds::Reader<avp_msg::LaserScan>> scans_;
  std::unique_ptr<dds::Reader<avp_msg::ClockTick>> ticks_;
};

}  // namespace

int run(int argc, char** argv) {
  CommandLine cli("car_agent", "One car's on-board system: protocol, localisation, perception, planning, commands.");
  cli.addOption("id", "ID", "this car's id, as the simulator or the car park knows it (required)");
  cli.addOption("clock", "MODE", "lockstep (acknowledge the simulator's ticks) or real", "lockstep");
  cli.addOption("nodes", "N", "lockstep: tree nodes per planning cycle (the work budget)", "150");
  cli.addOption("cycle-ms", "MS", "planning cycle delta_c", "100");
  cli.addOption("server-timeout", "S", "with no word from the parking server this long, stop (odometry only until then)",
                "10");
  cli.addOption("laser-timeout", "S", "with no laser scan this long, stop", "1");
  cli.addOption("max-position-sigma", "M", "stop when the position's standard deviation exceeds this", "0.5");
  cli.addOption("corridor", "M",
                "along an aisle, keep the rear axle within this of the itinerary, or come no farther from it (0: off)",
                "0");
  cli.addOption("map", "FILE", "use this premises map instead of waiting for the server's (avp/premises)");
  cli.addOption("log-level", "LEVEL", "trace, debug, info, warn, error (env AVP_LOG_LEVEL)");
  dds::addParticipantOptions(cli);
  if (const auto exit_code = cli.parseForMain(argc, argv)) return *exit_code;
  if (auto ok = setupLogging("car_agent", cli.value("log-level").value_or("")); !ok) {
    fmt::print(stderr, "car_agent: {}\n", ok.error());
    return 64;
  }
  dds::ShutdownSignal::install();
  try {
    Options o;
    const auto id = cli.value("id");
    if (!id || id->empty() || id->size() > 64 || *id == kAllCars) {
      throw std::invalid_argument("--id ID is required (1 to 64 characters, not '*'): the simulator's cars are car-1, car-2, ...");
    }
    o.id = *id;
    o.clock = valueOrThrow(parseClockMode(*cli.value("clock")));
    o.nodes = valueOrThrow(cli.integer("nodes"));
    if (o.nodes < 10 || o.nodes > 100000) throw std::invalid_argument("--nodes must be in 10..100000");
    const double cycle_ms = valueOrThrow(cli.number("cycle-ms"));
    if (!(cycle_ms >= 20 && cycle_ms <= 1000)) throw std::invalid_argument("--cycle-ms must be in 20..1000");
    o.cycle_s = cycle_ms / 1000.0;
    o.server_timeout_s = valueOrThrow(cli.number("server-timeout"));
    o.laser_timeout_s = valueOrThrow(cli.number("laser-timeout"));
    o.max_position_sigma_m = valueOrThrow(cli.number("max-position-sigma"));
    if (!(o.server_timeout_s > 0) || !(o.laser_timeout_s > 0) || !(o.max_position_sigma_m > 0)) {
      throw std::invalid_argument("--server-timeout, --laser-timeout and --max-position-sigma must be > 0");
    }
    o.corridor_m = valueOrThrow(cli.number("corridor"));
    if (!(o.corridor_m >= 0.0 && o.corridor_m <= 20.0)) throw std::invalid_argument("--corridor must be in 0..20 m");
    o.map = cli.value("map");
    auto participant = valueOrThrow(dds::Participant::create(valueOrThrow(dds::participantOptionsFrom(cli, o.id))));
    CarNode node(o, *participant);
    return node.run();
  } catch (const std::invalid_argument& e) {
    fmt::print(stderr, "car_agent: {}\n", e.what());
    return 64;
  } catch (const std::exception& e) {
    fmt::print(stderr, "car_agent: {}\n", e.what());
    return 1;
  }
}

}  // namespace avp::car

int main(int argc, char** argv) { return avp::car::run(argc, argv); }
