#pragma once

#include <expected>
#include <map>
#include <string>
#include <vector>

#include "avp/premises/lane_graph.hpp"
#include "avp/protocol/messages.hpp"

namespace avp::parking {

struct Route {
  std::vector<std::size_t> nodes;  // lane node indices, start first
  std::vector<std::size_t> edges;  // edges[i] joins nodes[i] and nodes[i + 1]
  double cost_s = 0.0;             // travel time at the speed limits, plus traffic
  double length_m = 0.0;
};

// Cars already routed over each lane edge, to spread the traffic over aisles.
class TrafficLoad {
 public:
  void add(const Route& route);
  void remove(const Route& route);
  int carsOn(std::size_t edge) const { return edge < cars_.size() ? cars_[edge] : 0; }

 private:
  std::vector<int> cars_;  // per edge index: read for every edge the planners relax
};

// A* over the lane graph. Its states are (node, arrival edge), so that one-way
// aisles, the ban on U-turns and the turn restrictions hold; the cost is time
// at each edge's speed limit plus a penalty per car already routed over it;
// the heuristic (straight-line distance at the highest speed limit) never
// overestimates, so the route is optimal.
class RoutePlanner {
 public:
  explicit RoutePlanner(const LaneGraph& graph, double traffic_penalty_s = 4.0);

  std::expected<Route, std::string> plan(std::size_t from, std::size_t to, const TrafficLoad* traffic = nullptr) const;

  // The cost of the best route from `from` to every node (infinity where
  // unreachable), in one Dijkstra pass over the same states: what choosing
  // among many candidate places needs, instead of one A* per candidate.
  std::vector<double> costsFrom(std::size_t from, const TrafficLoad* traffic = nullptr) const;

  // The route as waypoints with heading and speed limit, its corners rounded
  // by circular arcs of at least `min_turn_radius` (sampled every `spacing` m)
  // where the segments are long enough, so that the car can follow it.
  std::vector<Waypoint> itinerary(const Route& route, double min_turn_radius, double spacing = 1.0) const;

  const LaneGraph& graph() const { return graph_; }

 private:
  double edgeCost(std::size_t edge, const TrafficLoad* traffic) const;

  const LaneGraph& graph_;
  double traffic_penalty_s_;
  double max_speed_;
};

}  // namespace avp::parking
