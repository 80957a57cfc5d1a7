#include "map_summary.hpp"

#include <cmath>
#include <fmt/format.h>
#include <set>

namespace avp {

MapSummary summarise(const Premises& premises) {
  MapSummary s;
  s.places = premises.places.size();
  for (const Place& p : premises.places) {
    ++s.places_by_kind[std::string(toString(p.kind))];
    if (p.out_of_service) ++s.places_out_of_service;
  }
  const LaneGraph& graph = premises.lane_graph;
  s.lane_nodes = graph.nodes().size();
  s.lane_edges = graph.edges().size();
  std::set<std::pair<std::size_t, std::size_t>> directed;
  for (const auto& e : graph.edges()) directed.emplace(e.from, e.to);

  double covered = 0.0;
  constexpr double kSampleStep = 0.25;  // m
  for (const auto& e : graph.edges()) {
    const bool two_way = directed.contains({e.to, e.from});
    if (!two_way) ++s.one_way_edges;
    if (two_way && e.from > e.to) continue;  // count a two-way segment once
    s.lane_length_m += e.length;
    const Vec2& a = graph.nodes()[e.from].position;
    const Vec2& b = graph.nodes()[e.to].position;
    const int samples = std::max(1, static_cast<int>(std::ceil(e.length / kSampleStep)));
    int inside = 0;
    for (int i = 0; i < samples; ++i) {
      const Vec2 p = a + (b - a) * ((i + 0.5) / samples);
      for (const auto& sensor : premises.sensors) {
        if (sensor.coverage.contains(p)) {
          ++inside;
          break;
        }
      }
    }
    covered += e.length * inside / samples;
  }
  s.sensor_coverage = s.lane_length_m > 0.0 ? covered / s.lane_length_m : 0.0;
  s.obstacles = premises.obstacles.size();
  s.walls = premises.walls.size();
  s.sensors = premises.sensors.size();
  s.pedestrian_exits = premises.exits.size();
  s.crossings = premises.crossings.size();
  return s;
}

std::string format(const Premises& premises, const MapSummary& s) {
  std::string kinds;
  for (const auto& [kind, count] : s.places_by_kind) kinds += fmt::format("{}{} {}", kinds.empty() ? "" : ", ", count, kind);
  const auto size = premises.bounds.sizes();
  std::string out;
  out += fmt::format("premises '{}' ({}): {:.1f} x {:.1f} m\n", premises.id, premises.name, size.x(), size.y());
  out += fmt::format("  places:      {} ({}), {} out of service\n", s.places, kinds, s.places_out_of_service);
  out += fmt::format("  aisles:      {} lane nodes, {} directed edges ({} one-way), {:.1f} m of lanes\n", s.lane_nodes,
                     s.lane_edges, s.one_way_edges, s.lane_length_m);
  out += fmt::format("  sensors:     {} covering {:.0f} % of the lane length\n", s.sensors, 100.0 * s.sensor_coverage);
  out += fmt::format("  obstacles:   {} obstacles, {} walls\n", s.obstacles, s.walls);
  out += fmt::format("  pedestrians: {} exits, {} crossings\n", s.pedestrian_exits, s.crossings);
  out += fmt::format("  drop-off '{}' at lane node '{}', pick-up '{}' at lane node '{}'", premises.drop_off.id,
                     premises.drop_off.lane_node, premises.pick_up.id, premises.pick_up.lane_node);
  return out;
}

}  // namespace avp
