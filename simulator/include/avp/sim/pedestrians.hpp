#pragma once

#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "avp/sim/scene.hpp"
#include "avp/sim/walk_planner.hpp"

namespace avp::sim {

struct PedestrianConfig {
  int count = 10;
  double radius = 0.25;        // m
  double min_speed = 1.0;      // m/s, each walker draws a preferred speed in [min, max]
  double max_speed = 1.6;
  double speed_noise = 0.1;    // m/s, slow random variation of the speed
  double pause_rate_hz = 0.05; // chance per second of stopping on the way
  double min_pause_s = 1.0;
  double max_pause_s = 3.0;
  bool yield_to_cars = false;  // by default they do not (the worst case)
  double yield_distance = 3.0; // m, when yielding: stop for a car this close ahead
  double give_up_s = 10.0;     // a walker blocked by a car this long goes away
  // A walker blocked this long by a car standing in the way walks round it.
  double walk_round_after_s = 1.0;
  // Nobody appears (starts at a goal) nearer a car than this: a walker who
  // appears in front of a moving car is hit before anyone could have seen
  // it. Those due wait. Pinned by Pedestrians.NobodyAppearsNearACar.
  double spawn_clearance = 4.0; // m
};

// Where pedestrians go: the exits, the drop-off and pick-up zones, and the
// doors of parked cars (which makes them walk between parked cars and appear
// from behind them).
struct PedestrianGoal {
  std::string name;
  Vec2 position;
};

struct Pedestrian {
  std::string id;
  Vec2 position;
  Vec2 velocity = Vec2::Zero();
  double preferred_speed = 1.3;
  double speed = 1.3;
  std::vector<Vec2> path;
  std::size_t next = 0;        // index of the waypoint walked to
  std::string goal;
  double pause_left = 0.0;     // s
  double blocked_s = 0.0;      // waiting for a car standing in the way
  double rounding_s = 0.0;     // walking round one: blocked again within this, no waiting
};

// The walkers of the world. Each walks from a goal to another through free
// space with noise and pauses, and ends there; a new one then starts, so that
// the count stays the same. Walkers do not yield to moving cars unless
// configured to (the worst case), but never step into a car: they wait, then
// walk round it along its side.
class PedestrianCrowd {
 public:
  PedestrianCrowd(const PedestrianConfig& config, const WalkPlanner& planner, std::vector<PedestrianGoal> goals,
                  std::uint64_t seed);

  const std::vector<Pedestrian>& pedestrians() const { return pedestrians_; }
  const PedestrianConfig& config() const { return config_; }
  // Names of the pedestrians that reached their goal, in order (for evaluation).
  const std::vector<std::string>& arrived() const { return arrived_; }

  // Advances by dt; `cars` are the moving cars (for yielding).
  void step(double dt, const std::vector<SceneBox>& cars);
  void addTo(Scene& scene) const;

 private:
  bool spawn(const std::vector<SceneBox>& cars);
  void walk(Pedestrian& p, double dt, const std::vector<SceneBox>& cars);
  // Whether a walker's step from `from` to `to` takes it nearer `car` than
  // 0.1 m (nearer by more than `tolerance`): nobody steps into a car.
  bool stepsInto(const SceneBox& car, const Vec2& from, const Vec2& to, double tolerance = 0.0) const;
  // One step round `blocker`, a car in p's way; false when no side is free.
  bool walkRound(Pedestrian& p, double dt, const SceneBox& blocker, const std::vector<SceneBox>& cars) const;

  PedestrianConfig config_;
  const WalkPlanner& planner_;
  std::vector<PedestrianGoal> goals_;
  std::map<std::pair<std::size_t, std::size_t>, std::optional<std::vector<Vec2>>> paths_;
  std::mt19937_64 rng_;
  std::vector<Pedestrian> pedestrians_;
  std::vector<std::string> arrived_;
  int next_id_ = 1;
  int due_ = 0;  // walkers to start in place of those that ended, when there is room
};

}  // namespace avp::sim
