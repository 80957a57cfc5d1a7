#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <vector>

#include "avp/geometry/pose2.hpp"

namespace avp::parking {

struct GwrConfig {
  double insertion_distance = 1.0;  // m: an input this far from its best node may grow a node (activity threshold)
  double min_distance = 0.3;        // m: never a new node nearer than this (the sensor's precision)
  double habituation_threshold = 0.3;  // a best node must have fired this much before one is inserted
  double winner_rate = 0.1;         // epsilon_b
  double neighbour_rate = 0.01;     // epsilon_n
  double habituation_rate = 0.3;    // tau_b (neighbours: a tenth of it)
  double kappa = 1.05;              // habituation floor 1 - 1 / kappa
  int max_edge_age = 50;
  double min_sigma = 0.3;           // m: sigma of a node without edges, and the floor of every sigma
  // Where a new node goes: halfway between the best node and the input
  // (Marsland), or at the input itself, for networks of separate clusters
  // (goals) where halfway is in nobody's way.
  bool insert_at_input = false;
};

// Marsland's Grow When Required network over 2-D points: nodes are added
// while the inputs are not well represented (far from their best node, which
// has already fired enough), never closer together than the sensor's
// precision; edges join the best and second best node of each input, age,
// and are removed when too old, and nodes without edges with them. Node ids
// are stable (never reused), so that what is indexed by them survives the
// network's changes.
class GrowWhenRequired {
 public:
  struct Node {
    Vec2 weight;
    double habituation = 1.0;
  };
  explicit GrowWhenRequired(GwrConfig config = {});

  // Learns one input; returns the id of its best node (after the update).
  std::uint32_t learn(const Vec2& input);

  const std::map<std::uint32_t, Node>& nodes() const { return nodes_; }
  const std::set<std::uint32_t>& neighbours(std::uint32_t id) const;
  std::size_t edgeCount() const;
  // The nearest node, or 0 when the network is empty.
  std::uint32_t nearest(const Vec2& p) const;
  // sigma_i: the mean half length of the node's edges (at least min_sigma).
  double sigma(std::uint32_t id) const;
  // Ids removed since the last call (for tables indexed by node).
  std::vector<std::uint32_t> takeRemoved();

  const GwrConfig& config() const { return config_; }
  // For saving and loading.
  struct Edge {
    std::uint32_t a, b;
    int age;
  };
  std::vector<Edge> edges() const;
  void restore(std::map<std::uint32_t, Node> nodes, const std::vector<Edge>& edges, std::uint32_t next_id);
  std::uint32_t nextId() const { return next_id_; }

 private:
  void connect(std::uint32_t a, std::uint32_t b);
  void disconnect(std::uint32_t a, std::uint32_t b);

  GwrConfig config_;
  std::map<std::uint32_t, Node> nodes_;
  std::map<std::uint32_t, std::set<std::uint32_t>> adjacency_;
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> age_;  // (low, high) id
  std::vector<std::uint32_t> removed_;
  std::uint32_t next_id_ = 1;
};

}  // namespace avp::parking
