#include "avp/parking/grow_when_required.hpp"

#include <algorithm>
#include <limits>

namespace avp::parking {

namespace {
std::pair<std::uint32_t, std::uint32_t> key(std::uint32_t a, std::uint32_t b) { return {std::min(a, b), std::max(a, b)}; }
const std::set<std::uint32_t> kNone;
}  // namespace

GrowWhenRequired::GrowWhenRequired(GwrConfig config) : config_(config) {}

void GrowWhenRequired::connect(std::uint32_t a, std::uint32_t b) {
  adjacency_[a].insert(b);
  adjacency_[b].insert(a);
  age_[key(a, b)] = 0;
}

void GrowWhenRequired::disconnect(std::uint32_t a, std::uint32_t b) {
  adjacency_[a].erase(b);
  adjacency_[b].erase(a);
  age_.erase(key(a, b));
}

const std::set<std::uint32_t>& GrowWhenRequired::neighbours(std::uint32_t id) const {
  const auto it = adjacency_.find(id);
  return it == adjacency_.end() ? kNone : it->second;
}

std::size_t GrowWhenRequired::edgeCount() const { return age_.size(); }

std::uint32_t GrowWhenRequired::nearest(const Vec2& p) const {
  std::uint32_t best = 0;
  double d = std::numeric_limits<double>::infinity();
  for (const auto& [id, n] : nodes_) {
    const double e = (n.weight - p).squaredNorm();
    if (e < d) {
      d = e;
      best = id;
    }
  }
  return best;
}

double GrowWhenRequired::sigma(std::uint32_t id) const {
  const auto& nb = neighbours(id);
  if (nb.empty()) return config_.min_sigma;
  double sum = 0.0;
  for (std::uint32_t n : nb) sum += 0.5 * (nodes_.at(id).weight - nodes_.at(n).weight).norm();
  return std::max(config_.min_sigma, sum / static_cast<double>(nb.size()));
}

std::uint32_t GrowWhenRequired::learn(const Vec2& input) {
  // The first two inputs are the first two nodes (unless the second is
  // within the precision of the first: then it is the first again).
  if (nodes_.size() == 1 && (nodes_.begin()->second.weight - input).norm() < config_.min_distance) {
    Node& only = nodes_.begin()->second;
    only.weight += config_.winner_rate * (input - only.weight);
    return nodes_.begin()->first;
  }
  if (nodes_.size() < 2) {
    const std::uint32_t id = next_id_++;
    nodes_[id] = {input, 1.0};
    if (nodes_.size() == 2) connect(nodes_.begin()->first, id);
    return id;
  }
  std::uint32_t s = 0, t = 0;
  double ds = std::numeric_limits<double>::infinity(), dt = ds;
  for (const auto& [id, n] : nodes_) {
    const double d = (n.weight - input).norm();
    if (d < ds) {
      t = s;
      dt = ds;
      s = id;
      ds = d;
    } else if (d < dt) {
      t = id;
      dt = d;
    }
  }
  connect(s, t);  // or refresh its age
  Node& best = nodes_.at(s);
  std::uint32_t winner = s;
  const double share = config_.insert_at_input ? 1.0 : 0.5;
  if (ds > config_.insertion_distance && best.habituation < config_.habituation_threshold &&
      share * ds >= config_.min_distance) {
    // Grow: a node halfway (or at the input), joined to both, the old edge
    // between them removed.
    const std::uint32_t r = next_id_++;
    nodes_[r] = {best.weight + share * (input - best.weight), 1.0};
    connect(r, s);
    connect(r, t);
    disconnect(s, t);
    winner = r;
  } else {
    best.weight += config_.winner_rate * best.habituation * (input - best.weight);
    for (std::uint32_t n : neighbours(s)) {
      Node& nn = nodes_.at(n);
      nn.weight += config_.neighbour_rate * nn.habituation * (input - nn.weight);
    }
  }
  // Habituation of the winner and its neighbours; edges of the winner age.
  const auto habituate = [&](Node& n, double rate) {
    n.habituation = std::max(0.0, n.habituation + rate * (config_.kappa * (1.0 - n.habituation) - 1.0));
  };
  habituate(best, config_.habituation_rate);
  std::vector<std::uint32_t> old;
  for (std::uint32_t n : neighbours(s)) {
    habituate(nodes_.at(n), 0.1 * config_.habituation_rate);
    if (++age_[key(s, n)] > config_.max_edge_age) old.push_back(n);
  }
  for (std::uint32_t n : old) disconnect(s, n);
  // Nodes left without edges go (never the last two): only the ones that
  // just lost an edge can be such.
  old.push_back(s);
  for (std::uint32_t n : old) {
    if (nodes_.size() > 2 && n != winner && neighbours(n).empty()) {
      removed_.push_back(n);
      adjacency_.erase(n);
      nodes_.erase(n);
    }
  }
  return winner;
}

std::vector<std::uint32_t> GrowWhenRequired::takeRemoved() {
  std::vector<std::uint32_t> out;
  out.swap(removed_);
  return out;
}

std::vector<GrowWhenRequired::Edge> GrowWhenRequired::edges() const {
  std::vector<Edge> out;
  for (const auto& [k, age] : age_) out.push_back({k.first, k.second, age});
  return out;
}

void GrowWhenRequired::restore(std::map<std::uint32_t, Node> nodes, const std::vector<Edge>& edges, std::uint32_t next_id) {
  nodes_ = std::move(nodes);
  adjacency_.clear();
  age_.clear();
  for (const Edge& e : edges) {
    connect(e.a, e.b);
    age_[key(e.a, e.b)] = e.age;
  }
  next_id_ = next_id;
}

}  // namespace avp::parking
