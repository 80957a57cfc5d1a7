#pragma once

#include <expected>
#include <filesystem>
#include <string>
#include <vector>

#include "avp/premises/premises.hpp"
#include "avp/sim/scripted_actor.hpp"

namespace avp::sim {

// What a scenario file (simulator/proto/scenario.proto) adds to the map.
struct Scenario {
  std::vector<ScriptedActor> actors;
  std::vector<std::string> parked_places;
};

// Loads and checks a scenario against the premises: ids unique, at least one
// waypoint per actor with strictly increasing finite times, every position
// inside the premises, parked places that exist. Errors read
// "FILE:LINE: error: OBJECT: MESSAGE", one per line.
std::expected<Scenario, std::string> loadScenarioFile(const std::filesystem::path& path, const Premises& premises);
std::expected<Scenario, std::string> loadScenarioText(std::string_view text, std::string_view source,
                                                      const Premises& premises);

}  // namespace avp::sim
