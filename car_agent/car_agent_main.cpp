// car_agent: one car's on-board system over DDS. Everything the car does is
// avp::car::CarAgent; this file only wires DDS and the clock to it: what the
// readers hear goes into the agent, each cycle's outputs are published, and
// in lockstep every simulator tick is answered. See car_agent/README.md.
#include <algorithm>
#include <memory>
#include <thread>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "avp/car/car_agent.hpp"
#include "avp/dds/inbox.hpp"
#include "avp/dds/reader.hpp"
#include "avp/dds/shutdown.hpp"
#include "avp/dds/writer.hpp"
#include "avp/premises/premises_loader.hpp"
#include "avp/util/expected.hpp"
#include "avp/util/logging.hpp"

namespace avp::car {
namespace {

using namespace std::chrono_literals;

// Real time: the agent commands its car at 50 Hz, the simulator's tick rate.
constexpr auto kRealTimeCommandPeriod = 20ms;
// Lockstep: a tick's odometry travels on its own topic and may come just
// after the tick; a car in the world waits this long for it, so that a run
// does not depend on which arrived first.
constexpr auto kOdometryWait = 50ms;

class CarNode {
 public:
  CarNode(CarAgent& agent, dds::Participant& participant, ClockMode clock)
      : agent_(agent), id_(agent.id()), clock_(clock) {
    status_ = valueOrThrow(dds::Writer<avp_msg::CarStatus>::create(participant, dds::topics::kCarStatus));
    requests_ = valueOrThrow(dds::Writer<avp_msg::ParkingRequest>::create(participant, dds::topics::kRequest));
    vehicle_ = valueOrThrow(dds::Writer<avp_msg::VehicleCommand>::create(participant, dds::topics::kSimVehicleCommand));
    acks_ = valueOrThrow(dds::Writer<avp_msg::TickAck>::create(participant, dds::topics::kSimTickAck));
    diagnostics_ = valueOrThrow(dds::Writer<avp_msg::Diagnostics>::create(participant, dds::topics::kDiagnostics));
    if (agent.premises() != nullptr) context_.setPremises(std::make_shared<const Premises>(*agent.premises()));
    readers_.push_back(subscribe<avp_msg::Premises>(participant, dds::topics::kPremises));
    readers_.push_back(subscribe<avp_msg::Assignment>(participant, dds::topics::kAssignment));
    readers_.push_back(subscribe<avp_msg::CarCommand>(participant, dds::topics::kCommand));
    readers_.push_back(subscribe<avp_msg::LocalisationFix>(participant, dds::topics::kLocalisationFix));
    readers_.push_back(subscribe<avp_msg::MovingObjects>(participant, dds::topics::kMovingObjects));
    readers_.push_back(subscribe<avp_msg::Diagnostics>(participant, dds::topics::kDiagnostics));
    readers_.push_back(subscribe<avp_msg::CarStatus>(participant, dds::topics::kCarStatus));
    readers_.push_back(subscribe<avp_msg::Odometry>(participant, dds::topics::kSimOdometry));
    readers_.push_back(subscribe<avp_msg::LaserScan>(participant, dds::topics::kSimLaserScan));
    if (clock == ClockMode::kLockstep) {
      ticks_reader_ = valueOrThrow(dds::subscribe<avp_msg::ClockTick>(participant, dds::topics::kSimClock, ticks_,
                                                                      rejected_, context_));
    }
  }

  int run() {
    spdlog::info("{}: waiting for the premises and for the car to be in the world ({} clock)", id_, toString(clock_));
    while (!dds::ShutdownSignal::requested() && !agent_.handedOver()) {
      if (clock_ == ClockMode::kLockstep) {
        for (const ClockTick& tick : ticks_.take(100ms)) {
          if (dds::ShutdownSignal::requested() || agent_.handedOver()) break;
          answer(tick);
        }
      } else {
        const auto next = std::chrono::steady_clock::now() + kRealTimeCommandPeriod;
        feed(inputs_.take(0ns));
        publish(agent_.step(RealClock().now()));
        std::this_thread::sleep_until(next);
      }
    }
    return 0;
  }

 private:
  // Every reader but the clock's is wired the same way: validated samples
  // go to the inbox, the agent picks what is about its car.
  template <typename Idl>
  std::unique_ptr<dds::AnyReader> subscribe(dds::Participant& participant, const dds::TopicSpec& spec) {
    return valueOrThrow(dds::subscribe<Idl>(participant, spec, inputs_, rejected_, context_));
  }

  void feed(std::vector<CarAgent::Input> inputs) {
    for (CarAgent::Input& input : inputs) {
      if (const auto* od = std::get_if<Odometry>(&input); od != nullptr && od->car_id == id_) {
        odometry_tick_ = std::max(odometry_tick_, od->tick);
      }
      agent_.receive(std::move(input));
    }
  }

  // One lockstep tick: its inputs, the cycle, its command, then the acknowledgement.
  void answer(const ClockTick& tick) {
    if (tick.tick <= last_tick_ && last_tick_ != 0) {  // a repeated tick: answer again
      acks_->write(dds::toIdl(TickAck{.stamp = tick.sim_time, .process_id = id_, .tick = tick.tick}));
      return;
    }
    feed(inputs_.take(0ns));
    if (agent_.inWorld() && odometry_tick_ < tick.tick) {
      feed(inputs_.take(kOdometryWait, [&](const std::vector<CarAgent::Input>& queued) {
        return std::any_of(queued.begin(), queued.end(), [&](const CarAgent::Input& input) {
          const auto* od = std::get_if<Odometry>(&input);
          return od != nullptr && od->car_id == id_ && od->tick >= tick.tick;
        });
      }));
    }
    publish(agent_.step(tick.sim_time, tick.tick));
    last_tick_ = tick.tick;
    acks_->write(dds::toIdl(TickAck{.stamp = tick.sim_time, .process_id = id_, .tick = tick.tick}));
  }

  void publish(CarAgentOutputs out) {
    if (!context_.premises() && agent_.premises() != nullptr) {
      context_.setPremises(std::make_shared<const Premises>(*agent_.premises()));
    }
    for (const ParkingRequest& r : out.requests) requests_->write(dds::toIdl(r));
    if (out.command) vehicle_->write(dds::toIdl(*out.command));
    for (const CarStatus& s : out.statuses) status_->write(dds::toIdl(s));
    if (out.diagnostics) {
      rejected_.addTo(out.diagnostics->counters);
      diagnostics_->write(dds::toIdl(*out.diagnostics));
    }
  }

  CarAgent& agent_;
  std::string id_;
  ClockMode clock_;
  dds::SharedValidationContext context_;
  RejectionCounters rejected_;
  dds::Inbox<CarAgent::Input> inputs_;
  dds::Inbox<ClockTick> ticks_;
  std::uint64_t last_tick_ = 0;
  std::uint64_t odometry_tick_ = 0;  // the latest tick of this car's odometry handed to the agent
  std::unique_ptr<dds::Writer<avp_msg::CarStatus>> status_;
  std::unique_ptr<dds::Writer<avp_msg::ParkingRequest>> requests_;
  std::unique_ptr<dds::Writer<avp_msg::VehicleCommand>> vehicle_;
  std::unique_ptr<dds::Writer<avp_msg::TickAck>> acks_;
  std::unique_ptr<dds::Writer<avp_msg::Diagnostics>> diagnostics_;
  std::vector<std::unique_ptr<dds::AnyReader>> readers_;  // destroyed before the inboxes they fill
  std::unique_ptr<dds::Reader<avp_msg::ClockTick>> ticks_reader_;
};

std::string text(double v) { return fmt::format("{}", v); }

}  // namespace

int run(int argc, char** argv) {
  const CarAgentConfig defaults;
  CommandLine cli("car_agent", "One car's on-board system: protocol, localisation, perception, planning, commands.");
  cli.addOption("id", "ID", "this car's id, as the simulator or the car park knows it (required)");
  cli.addOption("clock", "MODE", "lockstep (acknowledge the simulator's ticks) or real", std::string(toString(defaults.clock)));
  cli.addOption("nodes", "N", "lockstep: tree nodes per planning cycle (the work budget)", text(defaults.lockstep_nodes));
  cli.addOption("cycle-ms", "MS", "planning cycle delta_c", text(1000.0 * defaults.cycle_s));
  cli.addOption("server-timeout", "S", "with no word from the parking server this long, stop (odometry only until then)",
                text(defaults.server_timeout_s));
  cli.addOption("laser-timeout", "S", "with no laser scan this long, stop", text(defaults.laser_timeout_s));
  cli.addOption("max-position-sigma", "M", "stop when the position's standard deviation exceeds this",
                text(defaults.max_position_sigma_m));
  cli.addOption("corridor", "M",
                "along an aisle, keep the rear axle within this of the itinerary, or come no farther from it (0: off)",
                text(defaults.navigator.corridor_half_width_m));
  cli.addOption("planner", "NAME",
                "along the lanes: 'lane' (the lane planner; the control planner off them) or 'control' (the control planner everywhere)",
                defaults.navigator.lane_planning ? "lane" : "control");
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
    using Usage = std::invalid_argument;
    const auto id = cli.value("id");
    if (!id || id->empty() || id->size() > 64 || *id == kAllCars) {
      throw Usage("--id ID is required (1 to 64 characters, not '*'): the simulator's cars are car-1, car-2, ...");
    }
    CarAgentConfig c;
    c.clock = valueOrThrow<Usage>(parseClockMode(*cli.value("clock")));
    c.lockstep_nodes = valueOrThrow<Usage>(cli.integer("nodes"));
    if (c.lockstep_nodes < 10 || c.lockstep_nodes > 100000) throw Usage("--nodes must be in 10..100000");
    const double cycle_ms = valueOrThrow<Usage>(cli.number("cycle-ms"));
    if (!(cycle_ms >= 20 && cycle_ms <= 1000)) throw Usage("--cycle-ms must be in 20..1000");
    c.cycle_s = cycle_ms / 1000.0;
    c.server_timeout_s = valueOrThrow<Usage>(cli.number("server-timeout"));
    c.laser_timeout_s = valueOrThrow<Usage>(cli.number("laser-timeout"));
    c.max_position_sigma_m = valueOrThrow<Usage>(cli.number("max-position-sigma"));
    if (!(c.server_timeout_s > 0) || !(c.laser_timeout_s > 0) || !(c.max_position_sigma_m > 0)) {
      throw Usage("--server-timeout, --laser-timeout and --max-position-sigma must be > 0");
    }
    c.navigator.corridor_half_width_m = valueOrThrow<Usage>(cli.number("corridor"));
    if (!(c.navigator.corridor_half_width_m >= 0.0 && c.navigator.corridor_half_width_m <= 20.0)) {
      throw Usage("--corridor must be in 0..20 m");
    }
    const std::string planner = *cli.value("planner");
    if (planner != "lane" && planner != "control") throw Usage("--planner must be 'lane' or 'control'");
    c.navigator.lane_planning = planner == "lane";
    CarAgent agent(*id, c);
    if (const auto map = cli.value("map")) {
      auto loaded = loadPremisesFile(*map);
      if (!loaded) {
        fmt::print(stderr, "{}\n", loaded.error().format());
        return 2;  // as every program answers a bad map
      }
      agent.usePremises(std::move(*loaded));
    }
    auto participant =
        valueOrThrow(dds::Participant::create(valueOrThrow<Usage>(dds::participantOptionsFrom(cli, *id))));
    CarNode node(agent, *participant, c.clock);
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
