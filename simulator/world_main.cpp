// avp_world: the simulated car park over DDS. It publishes the cars' laser
// scans and odometry, the infrastructure sensors' detections, collisions and
// ground truth (on its own partition), takes the cars' vehicle commands, and
// owns time in lockstep mode. The world itself is avp::sim::World; this file
// wires it to DDS. See simulator/README.md.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <thread>
#include <variant>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "avp/dds/inbox.hpp"
#include "avp/dds/reader.hpp"
#include "avp/dds/shutdown.hpp"
#include "avp/dds/writer.hpp"
#include "avp/premises/premises_loader.hpp"
#include "avp/sim/demo_referee.hpp"
#include "avp/sim/recorder.hpp"
#include "avp/sim/run_picture.hpp"
#include "avp/sim/run_summary.hpp"
#include "avp/sim/tick_barrier.hpp"
#include "avp/sim/world.hpp"
#include "avp/util/expected.hpp"
#include "avp/util/logging.hpp"

namespace avp::sim {
namespace {

using namespace std::chrono_literals;

struct Options {
  std::string map = AVP_DEFAULT_MAP;
  std::optional<std::string> scenario;
  std::optional<std::string> record;
  std::optional<std::string> summary_json;
  std::optional<std::string> picture;
  bool until_done = false;
  bool strict = false;
  ClockMode clock = ClockMode::kLockstep;
  double speed = 1.0;
  TimeNs tick = fromSeconds(0.02);
  int expect = 0;
  std::chrono::milliseconds ack_timeout{2000};
  std::chrono::milliseconds startup_timeout{30000};
  double duration_s = 0.0;
  double progress_s = 5.0;
  WorldConfig world;
};

// What the other processes send the world: their commands and tick
// acknowledgements, and what the referee watches.
using Message = std::variant<VehicleCommand, TickAck, Assignment, CarStatus, Diagnostics>;

class WorldNode {
 public:
  WorldNode(const Options& o, const Premises& premises, World& world, dds::Participant& participant)
      : o_(o), world_(world), barrier_(o.ack_timeout), context_(std::make_shared<const Premises>(premises)),
        referee_(premises) {
    scans_ = valueOrThrow(dds::Writer<avp_msg::LaserScan>::create(participant, dds::topics::kSimLaserScan));
    odometry_ = valueOrThrow(dds::Writer<avp_msg::Odometry>::create(participant, dds::topics::kSimOdometry));
    detections_ = valueOrThrow(dds::Writer<avp_msg::Detections>::create(participant, dds::topics::kSimDetections));
    collisions_ = valueOrThrow(dds::Writer<avp_msg::CollisionEvent>::create(participant, dds::topics::kSimCollision));
    clock_ = valueOrThrow(dds::Writer<avp_msg::ClockTick>::create(participant, dds::topics::kSimClock));
    truth_ = valueOrThrow(dds::Writer<avp_msg::GroundTruth>::create(participant, dds::topics::kSimGroundTruth));
    operator_ = valueOrThrow(dds::Writer<avp_msg::OperatorRequest>::create(participant, dds::topics::kOperator));
    commands_ = subscribe<avp_msg::VehicleCommand>(participant, dds::topics::kSimVehicleCommand);
    acks_ = subscribe<avp_msg::TickAck>(participant, dds::topics::kSimTickAck);
    assignments_ = subscribe<avp_msg::Assignment>(participant, dds::topics::kAssignment);
    statuses_ = subscribe<avp_msg::CarStatus>(participant, dds::topics::kCarStatus);
    diagnostics_ = subscribe<avp_msg::Diagnostics>(participant, dds::topics::kDiagnostics);
    if (o.record) recorder_.emplace(valueOrThrow(Recorder::open(*o.record)));
  }

  int run() {
    const auto start_wall = std::chrono::steady_clock::now();
    const int status = loop(start_wall);
    if (status != 0) return status;
    return finish(std::chrono::duration<double>(std::chrono::steady_clock::now() - start_wall).count());
  }

 private:
  int loop(std::chrono::steady_clock::time_point start_wall) {
    if (o_.clock == ClockMode::kLockstep && !waitForProcesses()) return 1;
    TimeNs next_progress = fromSeconds(o_.progress_s);
    TimeNs next_truth = 0;
    const TimeNs end = o_.duration_s > 0 ? fromSeconds(o_.duration_s) : std::numeric_limits<TimeNs>::max();
    while (!dds::ShutdownSignal::requested() && world_.now() < end) {
      applyCommands();
      world_.advanceTo(world_.now() + o_.tick);
      ++tick_;
      publish(world_.takeOutputs());
      referee();
      if (world_.now() >= next_truth) {
        next_truth += fromSeconds(0.1);
        const GroundTruth truth = world_.groundTruth(tick_);
        truth_->write(dds::toIdl(stamped(truth)));
        if (recorder_) recorder_->groundTruth(truth);
      }
      if (world_.now() >= next_progress) {
        next_progress += fromSeconds(o_.progress_s);
        printProgress();
      }
      if (o_.until_done && world_.allMissionsEnded()) {
        fmt::print("t={:7.1f}s every car has completed its mission{}\n", toSeconds(world_.now()),
                   world_.allMissionsDone() ? "" : " but those whose agent fell silent");
        break;
      }
      if (o_.clock == ClockMode::kLockstep) {
        publishTick();
        awaitTick();
      } else {
        // Real time: sim time runs at `speed` times the wall clock.
        const auto target = start_wall + std::chrono::nanoseconds(static_cast<long long>(world_.now() / o_.speed));
        std::this_thread::sleep_until(target);
      }
    }
    return 0;
  }

  template <typename Idl>
  std::unique_ptr<dds::Reader<Idl>> subscribe(dds::Participant& participant, const dds::TopicSpec& topic) {
    return valueOrThrow(dds::subscribe<Idl>(participant, topic, inbox_, rejected_, context_));
  }

  // Hands everything the other processes have said so far to the referee,
  // on this thread: the assignments, then the statuses, then the diagnostics.
  void referee() {
    drainInbox(0ms);
    for (const Message& m : for_referee_) {
      if (const auto* a = std::get_if<Assignment>(&m)) referee_.assignment(*a, world_);
    }
    for (const Message& m : for_referee_) {
      if (const auto* s = std::get_if<CarStatus>(&m)) referee_.carStatus(*s);
    }
    for (const Message& m : for_referee_) {
      if (const auto* d = std::get_if<Diagnostics>(&m)) referee_.diagnostics(*d);
    }
    for_referee_.clear();
    referee_.observe(world_);
  }

  int finish(double wall_s) {
    printSummary(wall_s);
    RunSummary summary = summariseRun(world_, referee_, rejected_.total(), wall_s);
    summary.recording = o_.record;
    summary.picture = o_.picture;
    if (o_.picture) {
      RunPictureContent picture{referee_.carPaths(), referee_.pedestrianPaths(), world_.collisionMonitor().collisions(),
                                {}, fmt::format("{} cars, seed {}, {:.0f} s simulated", summary.cars, o_.world.seed,
                                                summary.sim_s)};
      for (const std::string& place : world_.occupiedPlaceIds()) picture.occupied_places[place] = "parked-" + place;
      for (const SimCar& c : world_.cars()) {
        if (const auto place = world_.parkedPlace(c.id())) picture.occupied_places[*place] = c.id();
      }
      if (auto ok = writeRunPicture(*o_.picture, world_.premises(), picture); !ok) {
        spdlog::error("{}", ok.error());
        summary.picture.reset();
      }
    }
    fmt::print("\n{}", toText(summary));
    std::fflush(stdout);
    if (o_.summary_json) {
      std::ofstream out(*o_.summary_json);
      out << toJson(summary);
      if (!out.good()) {
        spdlog::error("cannot write the summary to {}", *o_.summary_json);
        return 1;
      }
    }
    return o_.strict && !summary.success() ? 3 : 0;
  }
  TimeNs stampNow() const { return o_.clock == ClockMode::kLockstep ? world_.now() : RealClock().now(); }

  template <typename T>
  T stamped(T message) const {
    message.stamp = stampNow();
    return message;
  }

  bool waitForProcesses() {
    // Tick 0: processes register by acknowledging it. It is published again
    // until all are there: an acknowledgement written before the writer has
    // matched our reader is lost, and a repeated tick makes them answer again.
    const auto deadline = std::chrono::steady_clock::now() + o_.startup_timeout;
    auto next_publication = std::chrono::steady_clock::now();
    while (static_cast<int>(barrier_.registeredProcesses()) < o_.expect || !barrier_.complete()) {
      if (std::chrono::steady_clock::now() >= next_publication) {
        publishTick();
        next_publication += 250ms;
      }
      if (dds::ShutdownSignal::requested()) return false;
      if (std::chrono::steady_clock::now() > deadline) {
        spdlog::error("only {} of the {} expected processes acknowledged tick 0 within {} s", barrier_.registeredProcesses(),
                      o_.expect, o_.startup_timeout.count() / 1000.0);
        return false;
      }
      drainInbox(50ms);
    }
    if (o_.expect > 0) spdlog::info("{} processes registered; the world starts", barrier_.registeredProcesses());
    return true;
  }

  void publishTick() {
    const ClockTick tick{.stamp = world_.now(), .tick = tick_, .sim_time = world_.now(), .step = o_.tick};
    barrier_.opened(tick_, std::chrono::steady_clock::now());
    clock_->write(dds::toIdl(tick));
  }

  // Woken by a command as much as by an acknowledgement: either may be the
  // last the tick waits for.
  void drainInbox(std::chrono::milliseconds wait) {
    for (Message& m : inbox_.take(wait)) {
      if (const auto* a = std::get_if<TickAck>(&m)) {
        // (A retired car's agent acknowledges until it ends: ignored, not news.)
        if (!barrier_.knows(a->process_id) && !barrier_.retired(a->process_id)) {
          spdlog::info("process '{}' registered at tick {}", a->process_id, a->tick);
        }
        barrier_.acknowledge(a->process_id, a->tick);
      } else if (const auto* c = std::get_if<VehicleCommand>(&m)) {
        barrier_.commandReceived(c->car_id, c->tick);
        latest_commands_[c->car_id] = {*c, ++received_commands_};
      } else {
        for_referee_.push_back(std::move(m));
      }
    }
  }

  void awaitTick() {
    while (!barrier_.complete() && !dds::ShutdownSignal::requested()) {
      drainInbox(5ms);
      for (const std::string& gone : barrier_.dropSilent(std::chrono::steady_clock::now())) {
        spdlog::warn("{} did not answer tick {} within {} ms: dropped from the wait", gone, tick_,
                     o_.ack_timeout.count());
      }
    }
  }

  void applyCommands() {
    drainInbox(0ms);  // what came since the last drain (in real time, the only one)
    // Each command once: a car whose agent went silent must meet its watchdog.
    for (const auto& [car, r] : latest_commands_) {
      if (applied_[car] >= r.sequence) continue;
      if (world_.command(car, r.command.control)) applied_[car] = r.sequence;
    }
  }

  void publish(const WorldOutputs& out) {
    for (const std::string& car : out.departures) {
      barrier_.retire(car);
      spdlog::info("{} has left the world: its car and its agent are no longer waited for", car);
    }
    for (LaserScan s : out.scans) {
      s.tick = tick_;
      s.stamp = stampNow();
      scans_->write(dds::toIdl(s));
      if (recorder_) recorder_->laserScan(s);
    }
    for (Odometry od : out.odometry) {
      od.tick = tick_;
      od.stamp = stampNow();
      odometry_->write(dds::toIdl(od));
    }
    for (Detections d : out.detections) {
      d.tick = tick_;
      d.stamp = d.measured = stampNow();
      detections_->write(dds::toIdl(d));
      if (recorder_) recorder_->detections(d);
    }
    for (const Collision& c : out.collisions) {
      collisions_->write(dds::toIdl(stamped(toEvent(c))));
      if (recorder_) recorder_->collision(c);
    }
    for (const OperatorRequest& r : out.operator_requests) operator_->write(dds::toIdl(stamped(r)));
  }

  void printProgress() const {
    std::string cars;
    for (const SimCar& c : world_.cars()) {
      // Parked (at rest long enough with its centre in a place), and/or
      // nearly in one (the whole body within 0.6 m of its lines); parked
      // with the body out of those lines is said, for it is half in the
      // aisle.
      std::string where;
      const auto in = world_.placeHolding(c.footprint(), 0.6);
      if (const auto parked = world_.parkedPlace(c.id())) {
        where = " parked in " + *parked + (in == parked ? "" : " (body out of its lines)");
      } else if (in) {
        where = " in " + *in;
      }
      cars += fmt::format("  {} ({:.1f}, {:.1f}) {:.1f} m/s{}{}", c.id(), c.state().x, c.state().y, c.state().speed,
                          where, c.watchdogBraking(world_.now()) ? " [no command]" : "");
    }
    fmt::print("t={:7.1f}s tick {:6} pedestrians {:2} collisions {}{}\n{}", toSeconds(world_.now()), tick_,
               world_.pedestrians().pedestrians().size(), world_.collisionMonitor().collisions().size(), cars,
               referee_.progress(world_));
    std::fflush(stdout);
  }

  void printSummary(double wall_s) const {
    const WorldSummary s = world_.summary();
    fmt::print("avp_world summary: sim {:.1f} s in {:.1f} s wall; cars arrived {}, parked {}, retrievals asked {}; "
               "collisions {} ({} passive); min pedestrian distance {}; pedestrians arrived {}; rejected messages {}\n",
               s.sim_time_s, wall_s, s.cars_arrived, s.cars_parked, s.retrievals_requested, s.collisions,
               s.passive_collisions,
               std::isfinite(s.min_pedestrian_distance_m) ? fmt::format("{:.2f} m", s.min_pedestrian_distance_m) : "n/a",
               s.pedestrians_arrived, rejected_.total());
    std::fflush(stdout);
  }

  const Options& o_;
  World& world_;
  TickBarrier barrier_;
  dds::SharedValidationContext context_;
  RejectionCounters rejected_;
  dds::Inbox<Message> inbox_;
  DemoReferee referee_;
  std::vector<Message> for_referee_;
  struct ReceivedCommand {
    VehicleCommand command;
    std::uint64_t sequence;  // order of arrival, to apply each command once
  };
  std::map<std::string, ReceivedCommand> latest_commands_;  // per car
  std::uint64_t received_commands_ = 0;
  std::map<std::string, std::uint64_t> applied_;  // the last command sequence applied, per car
  std::uint64_t tick_ = 0;
  std::optional<Recorder> recorder_;
  std::unique_ptr<dds::Writer<avp_msg::LaserScan>> scans_;
  std::unique_ptr<dds::Writer<avp_msg::Odometry>> odometry_;
  std::unique_ptr<dds::Writer<avp_msg::Detections>> detections_;
  std::unique_ptr<dds::Writer<avp_msg::CollisionEvent>> collisions_;
  std::unique_ptr<dds::Writer<avp_msg::ClockTick>> clock_;
  std::unique_ptr<dds::Writer<avp_msg::GroundTruth>> truth_;
  std::unique_ptr<dds::Writer<avp_msg::OperatorRequest>> operator_;
  std::unique_ptr<dds::Reader<avp_msg::VehicleCommand>> commands_;
  std::unique_ptr<dds::Reader<avp_msg::TickAck>> acks_;
  std::unique_ptr<dds::Reader<avp_msg::Assignment>> assignments_;
  std::unique_ptr<dds::Reader<avp_msg::CarStatus>> statuses_;
  std::unique_ptr<dds::Reader<avp_msg::Diagnostics>> diagnostics_;
};

Options parseOptions(const CommandLine& cli) {
  Options o;
  o.map = *cli.value("map");
  o.scenario = cli.value("scenario");
  o.record = cli.value("record");
  o.summary_json = cli.value("summary-json");
  o.picture = cli.value("picture");
  o.until_done = cli.flag("until-done");
  o.strict = cli.flag("strict");
  o.clock = valueOrThrow<std::invalid_argument>(parseClockMode(*cli.value("clock")));
  o.speed = valueOrThrow<std::invalid_argument>(cli.number("speed"));
  if (!(o.speed > 0)) throw std::invalid_argument("--speed must be > 0");
  const double tick_ms = valueOrThrow<std::invalid_argument>(cli.number("tick-ms"));
  if (!(tick_ms >= 10 && tick_ms <= 1000)) throw std::invalid_argument("--tick-ms must be in 10..1000");
  o.tick = fromSeconds(tick_ms / 1000.0);
  o.expect = static_cast<int>(valueOrThrow<std::invalid_argument>(cli.integer("expect")));
  o.ack_timeout = std::chrono::milliseconds(static_cast<long>(1000 * valueOrThrow<std::invalid_argument>(cli.number("ack-timeout"))));
  o.startup_timeout = std::chrono::milliseconds(static_cast<long>(1000 * valueOrThrow<std::invalid_argument>(cli.number("startup-timeout"))));
  o.duration_s = valueOrThrow<std::invalid_argument>(cli.number("duration"));
  o.progress_s = valueOrThrow<std::invalid_argument>(cli.number("progress"));
  WorldConfig& w = o.world;
  w.seed = static_cast<std::uint64_t>(valueOrThrow<std::invalid_argument>(cli.integer("seed")));
  const long long cars = valueOrThrow<std::invalid_argument>(cli.integer("cars"));
  if (cars < 0 || cars > 200) throw std::invalid_argument("--cars must be in 0..200");
  for (long long i = 1; i <= cars; ++i) w.car_ids.push_back(fmt::format("{}{}", *cli.value("car-prefix"), i));
  w.first_arrival_s = valueOrThrow<std::invalid_argument>(cli.number("first-arrival"));
  w.arrival_interval_s = valueOrThrow<std::invalid_argument>(cli.number("arrival-interval"));
  const double retrieve = valueOrThrow<std::invalid_argument>(cli.number("retrieve-after"));
  w.retrieve_after_s = retrieve >= 0 ? std::optional<double>(retrieve) : std::nullopt;
  const double collect = valueOrThrow<std::invalid_argument>(cli.number("collect-after"));
  w.collect_after_s = collect >= 0 ? std::optional<double>(collect) : std::nullopt;
  w.occupied_places = static_cast<int>(valueOrThrow<std::invalid_argument>(cli.integer("occupied-places")));
  w.pedestrians.count = static_cast<int>(valueOrThrow<std::invalid_argument>(cli.integer("pedestrians")));
  w.pedestrians.yield_to_cars = cli.flag("pedestrians-yield");
  w.watchdog_timeout = fromSeconds(valueOrThrow<std::invalid_argument>(cli.number("command-timeout")));
  const double lost = valueOrThrow<std::invalid_argument>(cli.number("agent-lost-after"));
  if (!(lost > 0 && std::isfinite(lost))) throw std::invalid_argument("--agent-lost-after must be a number > 0");
  w.agent_lost_after = fromSeconds(lost);
  w.laser.range_sigma = valueOrThrow<std::invalid_argument>(cli.number("laser-sigma"));
  w.laser.dropout_probability = valueOrThrow<std::invalid_argument>(cli.number("laser-dropout"));
  w.odometry.speed_scale_bias = valueOrThrow<std::invalid_argument>(cli.number("odometry-bias"));
  w.infrastructure_sensors = !cli.flag("no-infrastructure");
  if (w.laser.range_sigma < 0 || w.laser.dropout_probability < 0 || w.laser.dropout_probability > 1) {
    throw std::invalid_argument("--laser-sigma must be >= 0 and --laser-dropout in [0, 1]");
  }
  return o;
}

}  // namespace

namespace {
// A default for --help, from the config struct that holds it: one home.
std::string text(double v) { return fmt::format("{}", v); }
}  // namespace

int run(int argc, char** argv) {
  const Options defaults;
  const WorldConfig& w = defaults.world;
  CommandLine cli("avp_world", "The simulated car park: sensors, vehicles, pedestrians, time and the safety referee.");
  cli.addOption("map", "FILE", "premises map", defaults.map);
  cli.addOption("scenario", "FILE", "scripted actors and parked places (simulator/proto/scenario.proto)");
  cli.addOption("seed", "N", "seed of every random source", text(static_cast<double>(w.seed)));
  cli.addOption("cars", "N", "AVP cars arriving at the drop-off zone", "1");
  cli.addOption("car-prefix", "TEXT", "car ids are TEXT1, TEXT2, ...", "car-");
  cli.addOption("first-arrival", "S", "simulated time of the first arrival", text(w.first_arrival_s));
  cli.addOption("arrival-interval", "S", "seconds between arrivals", text(w.arrival_interval_s));
  cli.addOption("retrieve-after", "S", "ask for a car back S seconds after it parked (-1: never)",
                text(w.retrieve_after_s.value_or(-1.0)));
  cli.addOption("collect-after", "S",
                "a retrieved car at rest in the pick-up zone S seconds is driven away (-1: it stays)",
                text(w.collect_after_s.value_or(-1.0)));
  cli.addOption("occupied-places", "N", "places holding a static parked car", text(w.occupied_places));
  cli.addOption("pedestrians", "N", "walkers at any time", text(w.pedestrians.count));
  cli.addFlag("pedestrians-yield", "pedestrians wait for cars (by default they do not)");
  cli.addOption("clock", "MODE", "lockstep (the world owns time) or real", std::string(toString(defaults.clock)));
  cli.addOption("speed", "K", "real mode: simulated seconds per wall second", text(defaults.speed));
  cli.addOption("tick-ms", "MS", "simulated milliseconds per tick", text(1000.0 * toSeconds(defaults.tick)));
  cli.addOption("expect", "N", "lockstep: processes to wait for before starting", text(defaults.expect));
  cli.addOption("ack-timeout", "S", "lockstep: wall seconds before a silent process is dropped",
                text(std::chrono::duration<double>(defaults.ack_timeout).count()));
  cli.addOption("startup-timeout", "S", "lockstep: wall seconds to wait for --expect processes",
                text(std::chrono::duration<double>(defaults.startup_timeout).count()));
  cli.addOption("command-timeout", "S", "a car brakes when its last command is older", text(toSeconds(w.watchdog_timeout)));
  cli.addOption("laser-sigma", "M", "laser range noise (standard deviation)", text(w.laser.range_sigma));
  cli.addOption("laser-dropout", "P", "probability that a beam returns nothing", text(w.laser.dropout_probability));
  cli.addOption("odometry-bias", "K", "odometry speed scale error (0.02: reads 2 % fast)",
                text(w.odometry.speed_scale_bias));
  cli.addFlag("no-infrastructure", "switch the map's infrastructure sensors off (their noise, detection and "
                                   "false-alarm figures are in the map)");
  cli.addOption("duration", "S", "stop after S simulated seconds (0: run until SIGINT/SIGTERM)",
                text(defaults.duration_s));
  cli.addOption("progress", "S", "print progress every S simulated seconds", text(defaults.progress_s));
  cli.addFlag("until-done", "stop once every car has been retrieved (parked, with --retrieve-after -1) or its "
                            "agent lost (--agent-lost-after)");
  cli.addOption("agent-lost-after", "S",
                "a car whose agent sent no command for S simulated seconds after its first has lost it",
                text(toSeconds(w.agent_lost_after)));
  cli.addOption("summary-json", "FILE", "at the end, write the run's summary as one JSON object (simulator/README.md)");
  cli.addOption("picture", "FILE", "at the end, draw the car park with everyone's paths (SVG)");
  cli.addFlag("strict", "exit 3 when a collision happened, a place was given twice or a car did not complete");
  cli.addOption("record", "FILE", "write ground truth, scans, detections and collisions (length-delimited protobuf)");
  cli.addOption("log-level", "LEVEL", "trace, debug, info, warn, error (env AVP_LOG_LEVEL)");
  dds::addParticipantOptions(cli);
  if (const auto exit_code = cli.parseForMain(argc, argv)) return *exit_code;
  if (auto ok = setupLogging("avp_world", cli.value("log-level").value_or("")); !ok) {
    fmt::print(stderr, "avp_world: {}\n", ok.error());
    return 64;
  }
  dds::ShutdownSignal::install();
  try {
    const Options o = parseOptions(cli);
    auto premises = loadPremisesFile(o.map);
    if (!premises) {
      fmt::print(stderr, "{}\n", premises.error().format());
      return 2;
    }
    Scenario scenario;
    if (o.scenario) {
      auto loaded = loadScenarioFile(*o.scenario, *premises);
      if (!loaded) {
        fmt::print(stderr, "{}\n", loaded.error());
        return 2;
      }
      scenario = std::move(*loaded);
    }
    auto participant = valueOrThrow(dds::Participant::create(valueOrThrow<std::invalid_argument>(dds::participantOptionsFrom(cli, "avp_world"))));
    World world(*premises, o.world, std::move(scenario));
    WorldNode node(o, *premises, world, *participant);
    return node.run();
  } catch (const std::invalid_argument& e) {
    fmt::print(stderr, "avp_world: {}\n", e.what());
    return 64;
  } catch (const std::exception& e) {
    fmt::print(stderr, "avp_world: {}\n", e.what());
    return 1;
  }
}

}  // namespace avp::sim

int main(int argc, char** argv) { return avp::sim::run(argc, argv); }
