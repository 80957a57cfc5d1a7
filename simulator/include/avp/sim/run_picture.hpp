#pragma once

#include <expected>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "avp/premises/premises.hpp"
#include "avp/sim/collision_monitor.hpp"
#include "avp/sim/demo_referee.hpp"

namespace avp::sim {

// What a picture of a run shows, besides the premises.
struct RunPictureContent {
  std::map<std::string, Trace> car_paths;         // AVP cars, one colour each
  std::map<std::string, Trace> pedestrian_paths;  // thin, grey
  std::vector<Collision> collisions;              // red crosses
  // Final occupancy: place id -> who stands there ("parked-..." for a
  // static car, an AVP car's id otherwise).
  std::map<std::string, std::string> occupied_places;
  std::string title;
};

// An SVG drawing of the car park (1 px = 5 cm, y up as on the map): walls,
// obstacles, places filled by their final occupancy, the lane graph, the
// drop-off and pick-up zones, then the paths and the collisions, with a legend.
std::string renderRunPicture(const Premises& premises, const RunPictureContent& content);
std::expected<void, std::string> writeRunPicture(const std::filesystem::path& path, const Premises& premises,
                                                 const RunPictureContent& content);

}  // namespace avp::sim
