#pragma once

#include <map>
#include <string>

#include "avp/premises/premises.hpp"

namespace avp {

// What a person wants to know about a car park at a glance.
struct MapSummary {
  std::size_t places = 0;
  std::size_t places_out_of_service = 0;
  std::map<std::string, std::size_t> places_by_kind;
  std::size_t lane_nodes = 0;
  std::size_t lane_edges = 0;      // directed
  std::size_t one_way_edges = 0;   // without the reverse edge
  double lane_length_m = 0.0;      // each two-way segment counted once
  double sensor_coverage = 0.0;    // share of lane length inside some sensor's coverage
  std::size_t obstacles = 0;
  std::size_t walls = 0;
  std::size_t sensors = 0;
  std::size_t pedestrian_exits = 0;
  std::size_t crossings = 0;
};

MapSummary summarise(const Premises& premises);
std::string format(const Premises& premises, const MapSummary& summary);

}  // namespace avp
