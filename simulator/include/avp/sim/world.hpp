#pragma once

#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "avp/premises/premises.hpp"
#include "avp/protocol/messages.hpp"
#include "avp/sim/collision_monitor.hpp"
#include "avp/sim/infrastructure_sensor.hpp"
#include "avp/sim/laser_scanner.hpp"
#include "avp/sim/odometry_sensor.hpp"
#include "avp/sim/pedestrians.hpp"
#include "avp/sim/scenario.hpp"
#include "avp/sim/sim_car.hpp"

namespace avp::sim {

struct WorldConfig {
  std::uint64_t seed = 1;
  TimeNs physics_step = 10'000'000;      // 10 ms
  TimeNs watchdog_timeout = 300'000'000; // a command older than this brakes the car
  // A car whose agent commanded it and then fell silent this long has lost
  // its agent: its mission has ended unfinished (`agentLost`), so that a
  // run ended `--until-done` need not wait out its whole duration for it.
  TimeNs agent_lost_after = 60'000'000'000;
  // AVP cars, in order of arrival at the drop-off zone; the car agent with
  // the same id drives each.
  std::vector<std::string> car_ids;
  double first_arrival_s = 1.0;
  double arrival_interval_s = 20.0;
  // Seconds after a car has come to rest in a place at which the world asks
  // (operator channel, SUMMON) for its retrieval; none: never.
  std::optional<double> retrieve_after_s = 30.0;
  // A summoned car still at rest in its place this long after the last
  // summon is summoned again (the server may have restarted meanwhile, and
  // a summon it held for traffic died with it).
  double summon_repeat_s = 30.0;
  double parked_confirm_s = 2.0;  // at rest in a place this long counts as parked
  // Seconds a summoned car stands at rest in the pick-up zone before its
  // driver drives it away (it leaves the world and counts as retrieved);
  // none: it stays. The zone holds one car, so the next needs it gone.
  std::optional<double> collect_after_s = 3.0;
  int occupied_places = 15;       // random static parked cars, besides the scenario's
  VehicleParams vehicle;          // of every car, AVP or parked
  LaserConfig laser;
  OdometryConfig odometry;
  PedestrianConfig pedestrians;
  bool infrastructure_sensors = true;
};

// Everything a step produced, for the caller to publish or record.
struct WorldOutputs {
  std::vector<LaserScan> scans;
  std::vector<Odometry> odometry;
  std::vector<Detections> detections;
  std::vector<Collision> collisions;
  std::vector<OperatorRequest> operator_requests;
  std::vector<std::string> arrivals;
  std::vector<std::string> departures;  // retrieved cars taken away by their drivers
  void clear();
};

struct WorldSummary {
  double sim_time_s = 0.0;
  int cars_arrived = 0;
  int cars_parked = 0;          // came to rest in a place (at least once)
  int retrievals_requested = 0;
  int collisions = 0;
  int passive_collisions = 0;
  int cars_retrieved = 0;        // summoned, then collected at the pick-up zone
  double min_pedestrian_distance_m = 0.0;  // infinity when no car met a pedestrian
  std::size_t pedestrians_arrived = 0;
};

// One AVP car's visit, in simulated seconds.
struct CarTimeline {
  std::string car_id;
  double arrived_s = 0.0;
  // Where it stood parked longest, and when it began to count as parked
  // there: a car that stands 2 s in a neighbour's place mid-manoeuvre has
  // not parked in it. Pinned by
  // World.ACarIsReportedParkedWhereItStoodParkedLongest.
  std::optional<double> parked_s;
  std::optional<std::string> place;
  std::optional<double> summoned_s;
  std::optional<double> retrieved_s;  // collected at the pick-up zone
};

// A car arrives at the drop-off zone only when no car stands within this
// of the zone (m).
inline constexpr double kArrivalHeadroom = 2.0;

// The simulated car park: ground truth, sensors and the safety referee.
// Deterministic for a seed and a sequence of commands.
class World {
 public:
  World(const Premises& premises, WorldConfig config, Scenario scenario = {});

  const Premises& premises() const { return premises_; }
  const WorldConfig& config() const { return config_; }
  TimeNs now() const { return now_; }

  // One physics step (config.physics_step); sensors due are sampled after it.
  void step();
  // Steps until now() >= t.
  void advanceTo(TimeNs t);
  WorldOutputs takeOutputs();

  // Puts an AVP car in the world now, outside the arrival schedule (tests,
  // benchmarks, evaluations); false if the id is taken.
  bool spawnCar(const std::string& car_id, const VehicleState& state);

  // The agent's command for car `car_id`; false for a car that is not (yet) in the world.
  bool command(const std::string& car_id, const VehicleControl& control);

  const std::vector<SimCar>& cars() const { return cars_; }
  const SimCar* car(const std::string& id) const;
  const PedestrianCrowd& pedestrians() const { return *crowd_; }
  const std::vector<ScriptedActor>& scriptedActors() const { return scenario_.actors; }
  // The pose of a scripted actor at any time, past or future (exact predictions).
  std::optional<Pose2> scriptedPoseAt(const std::string& id, TimeNs t) const;
  const std::vector<std::string>& parkedCarIds() const { return parked_ids_; }
  const CollisionMonitor& collisionMonitor() const { return monitor_; }
  const Scene& scene() const { return scene_; }
  // The place a car is parked in (at rest inside it long enough), if any.
  std::optional<std::string> parkedPlace(const std::string& car_id) const;
  // The place whose footprint, grown by `slack` on every side, holds the
  // whole of `body`, if any: a car nearly parked there.
  std::optional<std::string> placeHolding(const OrientedBox& body, double slack) const;

  // Places holding one of the world's static parked cars.
  const std::vector<std::string>& occupiedPlaceIds() const { return occupied_place_ids_; }

  GroundTruth groundTruth(std::uint64_t tick) const;
  WorldSummary summary() const;
  // Every AVP car that has arrived, in order of arrival.
  std::vector<CarTimeline> timelines() const;
  // Retrievals are scheduled and retrieved cars collected: a car's mission
  // ends at the pick-up zone, else once it has parked.
  bool missionEndsAtPickup() const { return config_.retrieve_after_s && config_.collect_after_s; }
  // The car has arrived and its mission has ended (missionEndsAtPickup).
  bool missionDone(const std::string& car_id) const;
  // missionDone for every scheduled car.
  bool allMissionsDone() const;
  // The car's agent sent commands, then none for `agent_lost_after`.
  bool agentLost(const std::string& car_id) const;
  // Every scheduled car's mission is done or its agent lost: nothing more
  // can happen to the run's outcome.
  bool allMissionsEnded() const;

 private:
  struct CarBook {
    TimeNs next_laser = 0;
    TimeNs next_odometry = 0;
    double distance_since_odometry = 0.0;
    std::optional<std::string> resting_place;
    TimeNs resting_since = 0;
    std::optional<std::string> parked_place;
    std::optional<TimeNs> summon_at;
    bool summoned = false;
    bool ever_parked = false;
    TimeNs arrived_at = 0;
    // The current parked stand (since when it counts as parked), and the longest one.
    std::optional<TimeNs> parked_since;
    std::optional<TimeNs> longest_parked_at;
    TimeNs longest_parked_for = 0;
    std::optional<std::string> longest_place;
    std::optional<TimeNs> summoned_at;
    TimeNs last_summon = 0;
    std::optional<TimeNs> at_pickup_since;  // summoned and at rest in the pick-up zone
    std::optional<TimeNs> retrieved_at;
  };

  void placeParkedCars();
  std::vector<PedestrianGoal> pedestrianGoals() const;
  void arrivals();
  void buildScene();
  void sampleSensors();
  void bookkeeping();
  void collectRetrievedCars();
  std::optional<std::string> placeContaining(const Vec2& p) const;

  const Premises& premises_;
  WorldConfig config_;
  Scenario scenario_;
  TimeNs now_ = 0;
  std::mt19937_64 sensor_rng_;
  std::mt19937_64 placement_rng_;
  std::vector<OrientedBox> parked_boxes_;
  std::vector<std::string> parked_ids_;
  std::vector<std::string> occupied_place_ids_;
  std::vector<std::string> arrival_order_;
  std::unique_ptr<WalkPlanner> walk_planner_;
  std::unique_ptr<PedestrianCrowd> crowd_;
  std::vector<SimCar> cars_;
  std::map<std::string, CarBook> books_;
  std::size_t next_arrival_ = 0;
  LaserScanner laser_;
  OdometrySensor odometry_;
  std::vector<InfrastructureSensorModel> infrastructure_;
  std::vector<TimeNs> next_detection_;
  Scene scene_;
  CollisionMonitor monitor_;
  WorldOutputs outputs_;
  std::uint64_t next_request_id_ = 1;
};

}  // namespace avp::sim
