#pragma once

#include <expected>
#include <optional>
#include <filesystem>
#include <string>
#include <vector>

#include "avp/premises/premises.hpp"
#include "avp/sim/scripted_actor.hpp"
#include "avp/vehicle/vehicle_model.hpp"

namespace avp::sim {

// What a scenario file (simulator/proto/scenario.proto) adds to the map.
// An AVP car's task, for evaluations: start and goal (a place, or a pose).
struct EgoTask {
  std::string description;
  VehicleState start;
  std::string goal_place;  // empty: goal_pose
  Pose2 goal_pose;
  double time_limit_s = 60.0;
};

struct Scenario {
  std::vector<ScriptedActor> actors;
  std::vector<std::string> parked_places;
  std::optional<EgoTask> ego;
};

// Loads and checks a scenario against the premises: ids unique, at least one
// waypoint per actor with strictly increasing finite times, every position
// inside the premises, parked places that exist. Errors read
// "FILE:LINE: error: OBJECT: MESSAGE", one per line.
std::expected<Scenario, std::string> loadScenarioFile(const std::filesystem::path& path, const Premises& premises);
std::expected<Scenario, std::string> loadScenarioText(std::string_view text, std::string_view source,
                                                      const Premises& premises);

}  // namespace avp::sim
