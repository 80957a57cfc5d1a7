#include "avp/premises/lane_graph.hpp"

#include <algorithm>
#include <deque>

namespace avp {

LaneGraph::LaneGraph(std::vector<Node> nodes, std::vector<Edge> edges, std::vector<TurnRestriction> restrictions)
    : nodes_(std::move(nodes)), edges_(std::move(edges)), restrictions_(std::move(restrictions)) {
  outgoing_.resize(nodes_.size());
  for (std::size_t e = 0; e < edges_.size(); ++e) outgoing_[edges_[e].from].push_back(e);
  for (std::size_t n = 0; n < nodes_.size(); ++n) index_.emplace(nodes_[n].id, n);
}

std::optional<std::size_t> LaneGraph::nodeIndex(std::string_view id) const {
  const auto it = index_.find(std::string(id));
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

bool LaneGraph::turnAllowed(std::size_t in_edge, std::size_t out_edge) const {
  const Edge& in = edges_[in_edge];
  const Edge& out = edges_[out_edge];
  if (in.to != out.from || out.to == in.from) return false;
  return std::none_of(restrictions_.begin(), restrictions_.end(), [&](const TurnRestriction& r) {
    return r.from == in.from && r.via == in.to && r.to == out.to;
  });
}

std::vector<bool> LaneGraph::reachableFrom(std::size_t start) const {
  // Search over arrival edges: whether a node can be left by an edge depends
  // on the edge the car arrived by (U-turns, turn restrictions).
  std::vector<bool> node_reached(nodes_.size(), false);
  std::vector<bool> edge_seen(edges_.size(), false);
  std::deque<std::size_t> queue;
  node_reached[start] = true;
  for (std::size_t e : outgoing_[start]) {
    edge_seen[e] = true;
    queue.push_back(e);
  }
  while (!queue.empty()) {
    const std::size_t in = queue.front();
    queue.pop_front();
    node_reached[edges_[in].to] = true;
    for (std::size_t out : outgoing_[edges_[in].to]) {
      if (!edge_seen[out] && turnAllowed(in, out)) {
        edge_seen[out] = true;
        queue.push_back(out);
      }
    }
  }
  return node_reached;
}

}  // namespace avp
