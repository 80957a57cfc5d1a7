#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "avp/geometry/pose2.hpp"

namespace avp {

// The premises' aisles as a directed graph: nodes on the aisles' centre lines,
// edges the lane segments a car may drive along, in their direction of travel.
// A car never U-turns at a node (drives a->b then b->a); aisles form loops
// instead. Turn restrictions forbid further (from, via, to) manoeuvres.
class LaneGraph {
 public:
  struct Node {
    std::string id;
    Vec2 position;
  };
  struct Edge {
    std::size_t from;
    std::size_t to;
    double speed_limit_mps;
    double width;
    double length;  // straight-line distance between the nodes
  };
  struct TurnRestriction {
    std::size_t from;
    std::size_t via;
    std::size_t to;
  };

  LaneGraph() = default;
  // Indices must be valid: the map loader checks the ids before building.
  LaneGraph(std::vector<Node> nodes, std::vector<Edge> edges, std::vector<TurnRestriction> restrictions);

  const std::vector<Node>& nodes() const { return nodes_; }
  const std::vector<Edge>& edges() const { return edges_; }
  const std::vector<TurnRestriction>& turnRestrictions() const { return restrictions_; }
  std::optional<std::size_t> nodeIndex(std::string_view id) const;
  // Indices of the edges leaving `node`.
  const std::vector<std::size_t>& outgoing(std::size_t node) const { return outgoing_[node]; }

  // May a car leave by `out_edge` after arriving by `in_edge`?
  bool turnAllowed(std::size_t in_edge, std::size_t out_edge) const;

  // reachable[n]: a car standing at `start` (facing any way) can drive to n.
  std::vector<bool> reachableFrom(std::size_t start) const;

 private:
  std::vector<Node> nodes_;
  std::vector<Edge> edges_;
  std::vector<TurnRestriction> restrictions_;
  std::vector<std::vector<std::size_t>> outgoing_;
  std::unordered_map<std::string, std::size_t> index_;
};

}  // namespace avp
