#pragma once

#include <optional>
#include <string>
#include <vector>

#include "avp/sim/demo_referee.hpp"
#include "avp/sim/world.hpp"

namespace avp::sim {

// The outcome of a run of the whole system, as the demo reports it.
struct RunSummary {
  int cars = 0;  // scheduled
  int arrived = 0;
  int parked = 0;
  int retrieved = 0;
  int collisions = 0;
  int passive_collisions = 0;
  int double_assignments = 0;
  std::uint64_t rejected_messages = 0;  // the world's own and those the processes report
  std::optional<double> min_pedestrian_distance_m;  // none: no car came near a pedestrian
  std::size_t pedestrians_near_moving_cars = 0;
  double wall_s = 0.0;
  double sim_s = 0.0;
  double cars_per_hour = 0.0;  // retrieved (parked, when none is summoned) per simulated hour
  std::vector<CarTimeline> per_car;
  std::vector<CarPhases> phases;  // per_car's, in its order
  std::vector<std::string> failed_cars;  // scheduled but not done, in order
  std::vector<std::string> incidents;    // collisions, double assignments, FAILED reports
  std::optional<std::string> recording;
  std::optional<std::string> picture;

  bool success() const { return failed_cars.empty() && collisions == 0 && double_assignments == 0; }
};

RunSummary summariseRun(const World& world, const DemoReferee& referee, std::uint64_t world_rejected, double wall_s);

// One JSON object (simulator/README.md lists the fields).
std::string toJson(const RunSummary& summary);
// A few lines for the terminal.
std::string toText(const RunSummary& summary);

}  // namespace avp::sim
