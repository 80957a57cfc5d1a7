// parking_server: place allocation, routes, monitoring, tracking and the
// AVP protocol over DDS, with a durable journal. The logic is ParkingService
// and CarParkTracking; this file only wires them to DDS. See
// parking_server/README.md.
#include <cmath>
#include <filesystem>
#include <thread>
#include <variant>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "avp/dds/inbox.hpp"
#include "avp/dds/reader.hpp"
#include "avp/dds/shutdown.hpp"
#include "avp/dds/writer.hpp"
#include "avp/parking/car_park_tracking.hpp"
#include "avp/parking/group_commit.hpp"
#include "avp/parking/motion_patterns.hpp"
#include "avp/parking/parking_service.hpp"
#include "avp/premises/premises_loader.hpp"
#include "avp/util/expected.hpp"
#include "avp/util/logging.hpp"

namespace avp::parking {
namespace {

using namespace std::chrono_literals;

// A request that failed validation, from a car we can name.
struct InvalidRequest {
  std::string car_id;
  std::uint64_t request_id;
  std::string reason;
};
using Message = std::variant<ParkingRequest, OperatorRequest, CarStatus, Detections, ClockTick, InvalidRequest>;

class ServerNode {
 public:
  ServerNode(const Premises& premises, ParkingService& service, FileJournal& journal, dds::Participant& participant,
             ClockMode clock, std::size_t snapshot_every, std::string process_id, MotionPatterns& motion,
             std::optional<std::filesystem::path> motion_file)
      : premises_(premises), service_(service), journal_(journal), clock_mode_(clock), snapshot_every_(snapshot_every),
        process_id_(std::move(process_id)), context_(std::make_shared<const Premises>(premises)), motion_(motion),
        tracking_(premises_, motion), motion_file_(std::move(motion_file)) {
    premises_writer_ = valueOrThrow(dds::Writer<avp_msg::Premises>::create(participant, dds::topics::kPremises));
    moving_ = valueOrThrow(dds::Writer<avp_msg::MovingObjects>::create(participant, dds::topics::kMovingObjects));
    fixes_ = valueOrThrow(dds::Writer<avp_msg::LocalisationFix>::create(participant, dds::topics::kLocalisationFix));
    places_ = valueOrThrow(dds::Writer<avp_msg::PlaceStatus>::create(participant, dds::topics::kPlaces));
    assignments_ = valueOrThrow(dds::Writer<avp_msg::Assignment>::create(participant, dds::topics::kAssignment));
    commands_ = valueOrThrow(dds::Writer<avp_msg::CarCommand>::create(participant, dds::topics::kCommand));
    diagnostics_ = valueOrThrow(dds::Writer<avp_msg::Diagnostics>::create(participant, dds::topics::kDiagnostics));
    acks_ = valueOrThrow(dds::Writer<avp_msg::TickAck>::create(participant, dds::topics::kSimTickAck));
    // Requests: a rejected one that names a plausible car id gets a refusal.
    requests_ = valueOrThrow(dds::Reader<avp_msg::ParkingRequest>::create(
        participant, dds::topics::kRequest,
        {.on_sample = dds::validated<avp_msg::ParkingRequest>(
             dds::topics::kRequest.name, rejected_, &context_,
             [this](const ParkingRequest& r, const dds::SampleMeta&) { inbox_.push(r); },
             [this](const avp_msg::ParkingRequest& m, const Rejection& why) {
               if (!m.car_id().empty() && m.car_id().size() <= avp_msg::MAX_ID_LENGTH && m.car_id() != kAllCars) {
                 inbox_.push(InvalidRequest{m.car_id(), m.request_id(), why.describe()});
               }
             })}));
    operators_ = valueOrThrow(
        dds::subscribe<avp_msg::OperatorRequest>(participant, dds::topics::kOperator, inbox_, rejected_, context_));
    status_ = valueOrThrow(dds::Reader<avp_msg::CarStatus>::create(
        participant, dds::topics::kCarStatus,
        {.on_sample = dds::validated<avp_msg::CarStatus>(dds::topics::kCarStatus.name, rejected_, &context_,
                                                         [this](const CarStatus& s, const dds::SampleMeta&) { inbox_.push(s); }),
         .on_deadline_missed = [this](int) { ++deadline_misses_; },
         .on_liveliness_changed = [this](const dds::LivelinessChange& c) {
           if (c.alive_change < 0 || c.not_alive_change > 0) ++liveliness_losses_;
         }}));
    detections_ = valueOrThrow(
        dds::subscribe<avp_msg::Detections>(participant, dds::topics::kSimDetections, inbox_, rejected_, context_));
    if (clock == ClockMode::kLockstep) {
      ticks_ = valueOrThrow(dds::subscribe<avp_msg::ClockTick>(participant, dds::topics::kSimClock, inbox_, rejected_, context_));
    }
  }

  int run() {
    premises_writer_->write(dds::toIdl(premises_, now()));
    publish(service_.currentState(now()));  // after a restart, the same state as before it
    auto next_diagnostics = std::chrono::steady_clock::now();
    while (!dds::ShutdownSignal::requested()) {
      process(inbox_.take(100ms));
      if (std::chrono::steady_clock::now() >= next_diagnostics) {
        next_diagnostics += 1s;
        checkSilentCars();
        publishDiagnostics();
      }
      if (std::chrono::steady_clock::now() >= next_motion_save_) saveMotionPatterns();
    }
    saveMotionPatterns();
    return 0;
  }

 private:
  TimeNs now() const { return clock_mode_ == ClockMode::kLockstep ? sim_time_ : RealClock().now(); }

  // Group commit: every change of the batch is appended, one sync makes them
  // durable, and only then does anything about them leave the server.
  void process(const std::vector<Message>& batch) {
    GroupCommit commit(journal_, [this](const Effects& fx) { publish(fx); });
    std::vector<ClockTick> ticks;
    for (const Message& m : batch) {
      if (auto* r = std::get_if<ParkingRequest>(&m)) commit.add(service_.onRequest(*r, now()));
      if (auto* o = std::get_if<OperatorRequest>(&m)) commit.add(service_.onOperator(*o, now()));
      if (auto* s = std::get_if<CarStatus>(&m)) {
        last_status_[s->car_id] = std::chrono::steady_clock::now();
        tracking_.onCarStatus(*s);
        commit.add(service_.onCarBack(s->car_id, now()));
        commit.add(service_.onCarStatus(*s, now()));
      }
      if (auto* bad = std::get_if<InvalidRequest>(&m)) {
        commit.add(service_.onInvalidRequest(bad->car_id, bad->request_id, bad->reason, now()));
      }
      if (auto* d = std::get_if<Detections>(&m)) {
        std::vector<Vec2> vehicles;
        for (const auto& det : d->detections) {
          if (det.object_class == ObjectClass::kCar || det.object_class == ObjectClass::kAvpCar) {
            vehicles.push_back(det.position);
          }
        }
        if (!vehicles.empty()) commit.add(service_.onVehicleDetections(vehicles, now()));
        tracking_.onDetections(*d);
      }
      if (auto* t = std::get_if<ClockTick>(&m)) ticks.push_back(*t);
    }
    const TrackingOutputs tracked = tracking_.publish(now());
    if (tracked.moving) moving_->write(dds::toIdl(*tracked.moving));
    for (const LocalisationFix& f : tracked.fixes) fixes_->write(dds::toIdl(f));
    motion_learnt_since_save_ += tracking_.takeLearnt();
    entries_since_snapshot_ += commit.commit();
    if (entries_since_snapshot_ >= snapshot_every_) {
      if (auto ok = journal_.writeSnapshot(service_.state().snapshot()); !ok) {
        spdlog::error("snapshot failed (the journal still holds everything): {}", ok.error());
      }
      entries_since_snapshot_ = 0;
    }
    for (const ClockTick& t : ticks) {
      sim_time_ = t.sim_time;
      acks_->write(dds::toIdl(TickAck{.stamp = t.sim_time, .process_id = process_id_, .tick = t.tick}));
    }
  }

  void publish(const Effects& fx) {
    for (const PlaceStatus& p : fx.places) places_->write(dds::toIdl(p));
    for (const Assignment& a : fx.assignments) assignments_->write(dds::toIdl(a));
    for (const CarCommand& c : fx.commands) commands_->write(dds::toIdl(c));
  }

  void checkSilentCars() {
    const auto limit = std::chrono::steady_clock::now() - dds::kCarStatusLease;
    GroupCommit commit(journal_, [this](const Effects& fx) { publish(fx); });
    for (const auto& [car, seen] : last_status_) {
      if (seen < limit) commit.add(service_.onCarSilent(car, now()));
    }
    commit.commit();
  }

  // At most once a minute, and at the end: a crash loses a minute of
  // learning at worst, never the model.
  void saveMotionPatterns() {
    next_motion_save_ = std::chrono::steady_clock::now() + 60s;
    if (!motion_file_ || motion_learnt_since_save_ == 0) return;
    if (auto ok = motion_.save(*motion_file_); !ok) {
      spdlog::error("the motion patterns were not saved (learning goes on): {}", ok.error());
      return;
    }
    motion_learnt_since_save_ = 0;
  }

  void publishDiagnostics() {
    Diagnostics d;
    d.stamp = now();
    d.process_id = process_id_;
    d.counters = service_.counters();
    rejected_.addTo(d.counters);
    d.counters["deadline_missed.car_status"] = deadline_misses_.load();
    d.counters["liveliness_lost.car_status"] = liveliness_losses_.load();
    d.counters["journal.syncs"] = journal_.syncs();
    d.counters["journal.sync_p99_us"] = static_cast<std::uint64_t>(journal_.syncP99().count() / 1000);
    d.counters["motion.learnt_pedestrian_trajectories"] = motion_.model(ObjectClass::kPedestrian)->learnt();
    d.counters["motion.learnt_vehicle_trajectories"] = motion_.model(ObjectClass::kCar)->learnt();
    d.counters["motion.followed_objects"] = motion_.filters();
    int silent = 0;
    for (const auto& [car, seen] : last_status_) silent += service_.unresponsive(car);
    d.health = silent > 0 ? Health::kDegraded : Health::kOk;
    d.detail = silent > 0 ? fmt::format("{} unresponsive car(s)", silent) : "";
    diagnostics_->write(dds::toIdl(d));
  }

  const Premises& premises_;
  ParkingService& service_;
  FileJournal& journal_;
  ClockMode clock_mode_;
  std::size_t snapshot_every_;
  std::string process_id_;
  dds::SharedValidationContext context_;
  RejectionCounters rejected_;
  std::atomic<std::uint64_t> deadline_misses_{0}, liveliness_losses_{0};
  dds::Inbox<Message> inbox_;
  std::map<std::string, std::chrono::steady_clock::time_point> last_status_;
  std::size_t entries_since_snapshot_ = 0;
  TimeNs sim_time_ = 0;
  MotionPatterns& motion_;
  CarParkTracking tracking_;
  std::optional<std::filesystem::path> motion_file_;
  std::size_t motion_learnt_since_save_ = 0;
  std::chrono::steady_clock::time_point next_motion_save_ = std::chrono::steady_clock::now() + 60s;
  std::unique_ptr<dds::Writer<avp_msg::Premises>> premises_writer_;
  std::unique_ptr<dds::Writer<avp_msg::PlaceStatus>> places_;
  std::unique_ptr<dds::Writer<avp_msg::Assignment>> assignments_;
  std::unique_ptr<dds::Writer<avp_msg::CarCommand>> commands_;
  std::unique_ptr<dds::Writer<avp_msg::Diagnostics>> diagnostics_;
  std::unique_ptr<dds::Writer<avp_msg::TickAck>> acks_;
  std::unique_ptr<dds::Writer<avp_msg::MovingObjects>> moving_;
  std::unique_ptr<dds::Writer<avp_msg::LocalisationFix>> fixes_;
  std::unique_ptr<dds::Reader<avp_msg::ParkingRequest>> requests_;
  std::unique_ptr<dds::Reader<avp_msg::OperatorRequest>> operators_;
  std::unique_ptr<dds::Reader<avp_msg::CarStatus>> status_;
  std::unique_ptr<dds::Reader<avp_msg::Detections>> detections_;
  std::unique_ptr<dds::Reader<avp_msg::ClockTick>> ticks_;
};

}  // namespace

// A default for --help, from the config struct that holds it: one home.
namespace {
std::string text(double v) { return fmt::format("{}", v); }
}  // namespace

int run(int argc, char** argv) {
  const ServerConfig defaults;
  CommandLine cli("parking_server", "The car park's system: places, routes, monitoring and the AVP protocol over DDS.");
  cli.addOption("map", "FILE", "premises map", AVP_DEFAULT_MAP);
  cli.addOption("state-dir", "DIR", "journal and snapshots (durable state; keep it across restarts)", "avp-state");
  cli.addOption("policy", "NAME", "route-cost (nearest by driving time) or nearest-exit",
                std::string(toString(defaults.policy)));
  cli.addOption("traffic-penalty", "S", "extra cost per car already routed over a lane segment",
                text(defaults.traffic_penalty_s));
  cli.addOption("spacing-penalty", "S",
                "extra cost of a place within --spacing-radius of one reserved for a car on its way (0: none)",
                text(defaults.spacing.penalty_s));
  cli.addOption("spacing-radius", "M", "see --spacing-penalty", text(defaults.spacing.radius_m));
  cli.addOption("neighbour-penalty", "S",
                "extra cost of a place for each taken place side by side with it (route-cost policy; 0: none)",
                text(defaults.spacing.neighbour_penalty_s));
  cli.addOption("summon-hold-radius", "M",
                fmt::format("a summoned car waits ({} s at most) while another manoeuvres this near its place (0: never)",
                            defaults.summon_hold_max_s),
                text(defaults.summon_hold_radius_m));
  cli.addOption("max-moving-cars", "N",
                fmt::format("traffic control: a car starts a drive (to its place, to the pick-up) only while fewer than "
                            "N others drive; the rest wait where they stand, first come first served, {} s at most (0: "
                            "no limit)",
                            defaults.drive_hold_max_s),
                text(defaults.max_moving_cars));
  cli.addOption("snapshot-every", "N", "write a compacted snapshot after N changes", "1000");
  cli.addOption("clock", "MODE", "real, or lockstep (acknowledge the simulator's ticks)", "real");
  cli.addOption("motion-patterns", "FILE",
                "the learnt motion patterns, loaded at start and saved as they grow; 'none': learn afresh, save nothing",
                "<state-dir>/motion_patterns.pb");
  cli.addOption("motion-min-learnt", "N",
                "trajectories a class must have learnt before its predictions follow the model (constant velocity until then)",
                text(static_cast<double>(MotionPatternsConfig{}.min_learnt)));
  cli.addOption("log-level", "LEVEL", "trace, debug, info, warn, error (env AVP_LOG_LEVEL)");
  dds::addParticipantOptions(cli);
  if (const auto exit_code = cli.parseForMain(argc, argv)) return *exit_code;
  if (auto ok = setupLogging("parking_server", cli.value("log-level").value_or("")); !ok) {
    fmt::print(stderr, "parking_server: {}\n", ok.error());
    return 64;
  }
  dds::ShutdownSignal::install();
  try {
    auto premises = loadPremisesFile(*cli.value("map"));
    if (!premises) {
      fmt::print(stderr, "{}\n", premises.error().format());
      return 2;
    }
    ServerConfig config;
    config.policy = valueOrThrow<std::invalid_argument>(parseAllocationPolicy(*cli.value("policy")));
    config.traffic_penalty_s = valueOrThrow<std::invalid_argument>(cli.number("traffic-penalty"));
    config.spacing.penalty_s = valueOrThrow<std::invalid_argument>(cli.number("spacing-penalty"));
    config.spacing.radius_m = valueOrThrow<std::invalid_argument>(cli.number("spacing-radius"));
    config.spacing.neighbour_penalty_s = valueOrThrow<std::invalid_argument>(cli.number("neighbour-penalty"));
    config.summon_hold_radius_m = valueOrThrow<std::invalid_argument>(cli.number("summon-hold-radius"));
    for (const auto& [name, v] : {std::pair{"--traffic-penalty", config.traffic_penalty_s},
                                  std::pair{"--spacing-penalty", config.spacing.penalty_s},
                                  std::pair{"--spacing-radius", config.spacing.radius_m},
                                  std::pair{"--neighbour-penalty", config.spacing.neighbour_penalty_s},
                                  std::pair{"--summon-hold-radius", config.summon_hold_radius_m}}) {
      if (!std::isfinite(v) || v < 0.0) throw std::invalid_argument(fmt::format("{} must be a number >= 0, not {}", name, v));
    }
    const auto max_moving = valueOrThrow<std::invalid_argument>(cli.integer("max-moving-cars"));
    if (max_moving < 0 || max_moving > 1000) {
      throw std::invalid_argument(fmt::format("--max-moving-cars must be 0 (no limit) to 1000, not {}", max_moving));
    }
    config.max_moving_cars = static_cast<int>(max_moving);
    const auto snapshot_every = valueOrThrow<std::invalid_argument>(cli.integer("snapshot-every"));
    const ClockMode clock = valueOrThrow<std::invalid_argument>(parseClockMode(*cli.value("clock")));
    RestoredState restored;
    auto journal = FileJournal::open(*cli.value("state-dir"), &restored);
    if (!journal) {
      fmt::print(stderr, "parking_server: {}\n", journal.error());
      return 3;
    }
    ParkingService service(*premises, config, **journal, restored);
    spdlog::info("state restored from {}: {} journal entries after the snapshot{}", (*journal)->directory().string(),
                 restored.entries.size(), restored.torn_tail_dropped ? " (a torn last record was dropped)" : "");
    auto participant = valueOrThrow(dds::Participant::create(valueOrThrow<std::invalid_argument>(dds::participantOptionsFrom(cli, "parking_server"))));
    MotionPatternsConfig motion_config;
    const auto min_learnt = valueOrThrow<std::invalid_argument>(cli.integer("motion-min-learnt"));
    if (min_learnt < 0) throw std::invalid_argument(fmt::format("--motion-min-learnt must be >= 0, not {}", min_learnt));
    motion_config.min_learnt = static_cast<std::size_t>(min_learnt);
    MotionPatterns motion(motion_config);
    std::optional<std::filesystem::path> motion_file;
    if (const std::string f = *cli.value("motion-patterns"); f != "none") {
      motion_file = f == "<state-dir>/motion_patterns.pb" ? (*journal)->directory() / "motion_patterns.pb"
                                                          : std::filesystem::path(f);
    }
    if (motion_file && std::filesystem::exists(*motion_file)) {
      if (auto ok = motion.load(*motion_file); ok) {
        spdlog::info("motion patterns loaded from {}: {} pedestrian and {} vehicle trajectories learnt",
                     motion_file->string(), motion.model(ObjectClass::kPedestrian)->learnt(),
                     motion.model(ObjectClass::kCar)->learnt());
      } else {
        // Not worth refusing to start for: the model is learnt again. The
        // bad file is kept aside for whoever wants to look at it.
        auto aside = *motion_file;
        aside += ".unreadable";
        std::error_code ec;
        std::filesystem::rename(*motion_file, aside, ec);
        spdlog::warn("motion patterns not loaded, learning afresh ({} moved to {}): {}", motion_file->string(),
                     aside.string(), ok.error());
      }
    }
    ServerNode node(*premises, service, **journal, *participant, clock, static_cast<std::size_t>(std::max(1LL, snapshot_every)),
                    "parking_server", motion, motion_file);
    return node.run();
  } catch (const std::invalid_argument& e) {
    fmt::print(stderr, "parking_server: {}\n", e.what());
    return 64;
  } catch (const std::exception& e) {
    fmt::print(stderr, "parking_server: {}\n", e.what());
    return 1;
  }
}

}  // namespace avp::parking

int main(int argc, char** argv) { return avp::parking::run(argc, argv); }
