#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "avp/car/blind_spot_memory.hpp"
#include "avp/car/car_perception.hpp"
#include "avp/car/future_sources.hpp"
#include "avp/car/localisation_filter.hpp"
#include "avp/car/mission.hpp"
#include "avp/car/navigator.hpp"
#include "avp/premises/premises.hpp"
#include "avp/protocol/messages.hpp"
#include "avp/time/clock.hpp"

namespace avp::car {

struct CarAgentConfig {
  ClockMode clock = ClockMode::kLockstep;
  double cycle_s = 0.1;         // delta_c: one planning cycle
  // The planner's budget per cycle: tree nodes in lockstep (reproducible
  // load), guarded by wall time (the simulator drops a process that does
  // not answer a tick within its ack timeout); a share of the cycle's wall
  // time in real time.
  long lockstep_nodes = 150;
  double lockstep_wall_guard_s = 0.5;
  double real_time_budget_share = 0.8;
  double planning_horizon_s = 8.0;
  // The car's cover is its body plus this margin, growing by the speed
  // margin per m/s (tracking errors grow with speed); as in the scenario
  // evaluation, bench/pmp_scenarios.cpp.
  double cover_margin_m = 0.04;
  double speed_margin_s = 0.08;
  double map_field_resolution_m = 0.025;  // the distance field of the map's walls and pillars
  // Faults: each stops the car (STOPPED with the condition) until it clears.
  double server_timeout_s = 10.0;   // nothing from the parking server this long
  double laser_timeout_s = 1.0;     // no laser scan this long
  double max_position_sigma_m = 0.5;
  double status_period_s = 0.1;
  double diagnostics_period_s = 1.0;
  std::size_t status_trajectory_samples = 100;  // of the committed trajectory, in each status
  // The start of the localisation: the drop-off zone's pose, this uncertain.
  double start_position_sigma_m = 0.3;
  double start_heading_sigma_rad = 0.1;
  // The car park's tracked persons are kept out of the WOG while their
  // track is at most this old.
  double tracked_people_max_age_s = 1.0;
  // The pick-up stop keeps the car's middle this far inside the zone (more
  // than the localisation is ever off by); arriving asks the estimated
  // middle inside by 3 sigma of the localisation, and at least
  // `min_zone_margin_m`, at rest (slower than `at_rest_speed`).
  double zone_stop_margin_m = 0.5;
  double min_zone_margin_m = 0.1;
  double at_rest_speed = 0.2;
  double moving_speed = 0.05;  // faster than this, a driving car reports DRIVING
  // At rest at the pick-up zone, no odometry this long: the driver has taken
  // the car (its odometry comes at 50 Hz), and the agent ends.
  double handed_over_after_s = 1.0;
  // With no destination the car holds itself with the brakes, their full
  // force from this speed up.
  double hold_full_brake_speed = 0.1;
  double trace_period_s = 2.0;  // the debug trace's period (and at every setting off)
  NavigatorConfig navigator;
  FutureSourcesConfig future_sources;
  FieldSlackConfig field_slack;
};

// What the car agent publishes after a cycle.
struct CarAgentOutputs {
  std::optional<VehicleCommand> command;  // to the car (the simulator's sim/vehicle_command)
  std::vector<CarStatus> statuses;
  std::vector<ParkingRequest> requests;
  // The agent's counters and health; the process adds its rejection counters.
  std::optional<Diagnostics> diagnostics;
};

// One car's on-board system without DDS (docs/design.md, Car agent): what
// the process hears goes in (`receive`), one cycle at a time (`step`) turns
// it into localisation, perception, the model of the future, the mission's
// protocol and the navigation, and what the process publishes comes out.
// The process (car_agent_main.cpp) only wires DDS and the clock to it; the
// tests drive it in-process against the simulated world (tests/car:
// CarAgent.*).
class CarAgent {
 public:
  // Everything a car agent hears; messages about other cars are used (other
  // cars' statuses; the premises, assignments, fixes, moving objects and
  // diagnostics from the server, for any car, count as its being alive) or
  // ignored here.
  using Input = std::variant<Premises, Odometry, LaserScan, LocalisationFix, MovingObjects, CarStatus, Assignment,
                             CarCommand, Diagnostics>;

  CarAgent(std::string id, CarAgentConfig config = {});
  ~CarAgent();
  CarAgent(const CarAgent&) = delete;
  CarAgent& operator=(const CarAgent&) = delete;

  // Kept for the next step, in order of arrival.
  void receive(Input input);
  // The premises from a map file rather than from the server (the first
  // premises the agent gets are kept: the map does not change under a
  // running car).
  void usePremises(Premises premises);
  // One cycle at `now`; in lockstep `tick` is the simulator's tick it
  // answers (its command carries it).
  CarAgentOutputs step(TimeNs now, std::uint64_t tick = 0);

  const std::string& id() const { return id_; }
  // The premises, once known (from the server, or given).
  const Premises* premises() const { return premises_ ? &*premises_ : nullptr; }
  // The car is in the world: its first odometry has come.
  bool inWorld() const { return in_world_; }
  // At the pick-up zone and taken away by its driver: the agent is done.
  bool handedOver() const { return handed_over_; }
  MissionState missionState() const { return mission_.state(); }
  const Navigator* navigator() const { return navigator_.get(); }
  const LocalisationFilter& localisation() const { return localisation_; }

 private:
  struct Received {
    std::optional<Premises> premises;
    std::vector<Odometry> odometry;
    std::vector<LaserScan> scans;
    std::vector<LocalisationFix> fixes;
    std::optional<MovingObjects> moving;
    std::vector<Assignment> assignments;
    std::vector<CarCommand> commands;
    bool server_heard = false;
  };

  void localise(std::vector<Odometry>& odometry, const std::vector<LocalisationFix>& fixes);
  void perceive(const LaserScan& scan, TimeNs now);
  void checkSafety(TimeNs now);
  std::optional<VehicleCommand> drive(TimeNs now, double t, std::uint64_t tick, CarAgentOutputs& out);
  void updateModelOfTheFuture(double t);
  void startDrive(Drive want, const VehicleState& ego);
  void report(const VehicleState& ego, TimeNs now, CarAgentOutputs& out);
  VehicleState estimate() const;
  CarStatus status(TimeNs now, std::optional<MissionState> said = std::nullopt);
  Diagnostics diagnostics(TimeNs now) const;
  // The debug trace (car_agent_trace.cpp): where the car is, what is near
  // it, how the planner fares; `setting_off` when it starts from rest.
  void trace(const VehicleState& ego, double t, bool setting_off);
  void traceEntry() const;

  std::string id_;
  CarAgentConfig config_;
  VehicleParams params_;
  VehicleModel model_{params_};
  MissionController mission_;
  LocalisationFilter localisation_;
  CarPerception perception_;
  Received received_;
  std::optional<Premises> premises_;
  std::unique_ptr<FutureModel> future_;
  std::unique_ptr<Navigator> navigator_;
  MovingObjects moving_objects_;
  std::map<std::string, CarStatus> others_;  // the latest status of each other car
  std::optional<TimeNs> server_heard_;
  std::optional<TimeNs> last_scan_;
  std::optional<LaserObservation> scan_seen_;  // the latest scan, in the world frame
  BlindSpotMemory blind_spot_;
  Standstill standstill_{config_.field_slack.still_within_m};
  double odometer_m_ = 0.0;  // signed: forward less backward
  double speed_ = 0.0, steering_ = 0.0;
  bool in_world_ = false;
  TimeNs last_odometry_ = 0;
  bool handed_over_ = false;
  bool destination_changed_ = false;
  Drive driving_ = Drive::kHold;
  std::string destination_;
  double next_cycle_ = 0.0;
  double next_trace_ = 0.0;
  bool in_motion_ = false;  // since |speed| reached 0.1 m/s, until under 0.03
  double model_ms_max_ = 0.0, cycle_ms_max_ = 0.0;
  std::size_t static_points_ = 0;
  TimeNs next_status_ = 0, next_diagnostics_ = 0;
  MissionState last_reported_ = MissionState::kArrived;
  bool warned_outside_ = false;
  std::map<FixOutcome, std::uint64_t> fix_outcomes_;
};

}  // namespace avp::car
