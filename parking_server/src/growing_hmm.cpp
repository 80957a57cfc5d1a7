#include "avp/parking/growing_hmm.hpp"

#include <algorithm>
#include <cmath>

namespace avp::parking {

GrowingHmm::GrowingHmm(GrowingHmmConfig config)
    : config_(config), states_(config.states), goals_(config.goals) {}

std::vector<std::uint32_t> GrowingHmm::successors(std::uint32_t state) const {
  std::vector<std::uint32_t> out{state};
  for (std::uint32_t n : states_.neighbours(state)) out.push_back(n);
  return out;
}

double GrowingHmm::emission(std::uint32_t state, const Vec2& z) const {
  const double s = states_.sigma(state);
  return std::exp(-0.5 * (z - states_.nodes().at(state).weight).squaredNorm() / (s * s)) / (2.0 * M_PI * s * s);
}

double GrowingHmm::row(std::uint32_t goal, std::uint32_t from, std::vector<std::uint32_t>& next,
                       std::vector<double>& weight) const {
  next = successors(from);
  weight.assign(next.size(), config_.pseudo_count);
  const auto g = counts_.find(goal);
  double total = 0.0;
  for (std::size_t k = 0; k < next.size(); ++k) {
    if (g != counts_.end()) {
      const auto c = g->second.find({from, next[k]});
      if (c != g->second.end()) weight[k] += c->second;
    }
    total += weight[k];
  }
  return total;
}

double GrowingHmm::transition(std::uint32_t goal, std::uint32_t from, std::uint32_t to) const {
  std::vector<std::uint32_t> next;
  std::vector<double> weight;
  const double total = row(goal, from, next, weight);
  for (std::size_t k = 0; k < next.size(); ++k) {
    if (next[k] == to) return weight[k] / total;
  }
  return 0.0;
}

void GrowingHmm::dropRemoved() {
  // Rows and columns of removed states go; so do the tables of removed goals.
  for (std::uint32_t removed : states_.takeRemoved()) {
    for (auto& [goal, table] : counts_) {
      std::erase_if(table, [&](const auto& kv) { return kv.first.first == removed || kv.first.second == removed; });
    }
  }
  for (std::uint32_t removed : goals_.takeRemoved()) counts_.erase(removed);
}

void GrowingHmm::learn(const std::vector<Vec2>& trajectory) {
  if (trajectory.size() < 2) return;
  for (const Vec2& z : trajectory) states_.learn(z);
  goals_.learn(trajectory.back());
  dropRemoved();
  const std::uint32_t goal = goals_.nearest(trajectory.back());
  // The state sequence by the paper's greedy rule: the likeliest state, then
  // at each step the likeliest successor given the goal (the nearest state
  // when no successor explains the observation at all).
  std::uint32_t q = 0;
  double best = -1.0;
  for (const auto& [id, node] : states_.nodes()) {
    const double e = emission(id, trajectory.front());
    if (e > best) {
      best = e;
      q = id;
    }
  }
  auto& table = counts_[goal];
  for (std::size_t t = 1; t < trajectory.size(); ++t) {
    std::uint32_t next = 0;
    double score = 0.0;
    for (std::uint32_t j : successors(q)) {
      const double s = transition(goal, q, j) * emission(j, trajectory[t]);
      if (s > score) {
        score = s;
        next = j;
      }
    }
    if (score < 1e-12) next = states_.nearest(trajectory[t]);
    if (next != q && !states_.neighbours(q).contains(next)) {
      q = next;  // a jump the graph has no edge for: no transition to count
      continue;
    }
    table[{q, next}] += 1.0;
    q = next;
  }
  ++learnt_;
}

GrowingHmm::Belief GrowingHmm::step(const Belief& belief) const {
  Belief out;
  std::vector<std::uint32_t> next;
  std::vector<double> weight;
  for (const auto& [key, p] : belief) {
    const auto [goal, i] = key;
    const double total = row(goal, i, next, weight);
    for (std::size_t k = 0; k < next.size(); ++k) out[{goal, next[k]}] += p * weight[k] / total;
  }
  return out;
}

GrowingHmm::Belief GrowingHmm::filter(const std::vector<Vec2>& observations) const {
  Belief b;
  if (observations.empty() || goals_.nodes().empty() || states_.nodes().empty()) return b;
  const double uniform_goal = 1.0 / static_cast<double>(goals_.nodes().size());
  for (std::size_t t = 0; t < observations.size(); ++t) {
    if (t == 0) {
      for (const auto& [g, gn] : goals_.nodes()) {
        for (const auto& [i, n] : states_.nodes()) b[{g, i}] = uniform_goal * emission(i, observations[0]);
      }
    } else {
      b = step(b);
      for (auto& [key, p] : b) p *= emission(key.second, observations[t]);
    }
    double total = 0.0;
    for (const auto& [key, p] : b) total += p;
    if (!(total > 0.0)) {
      // Nothing explains it: start again from this observation.
      b.clear();
      for (const auto& [g, gn] : goals_.nodes()) {
        const std::uint32_t i = states_.nearest(observations[t]);
        b[{g, i}] = uniform_goal;
      }
      continue;
    }
    std::erase_if(b, [&](const auto& kv) { return kv.second / total < 1e-9; });  // keep it sparse
    for (auto& [key, p] : b) p /= total;
  }
  return b;
}

std::map<std::uint32_t, double> GrowingHmm::goalProbabilities(const Belief& belief) const {
  std::map<std::uint32_t, double> out;
  for (const auto& [key, p] : belief) out[key.first] += p;
  return out;
}

std::vector<GrowingHmm::Prediction> GrowingHmm::predict(const Belief& belief, const Vec2& last, int steps) const {
  std::vector<Prediction> out;
  const auto moments = [&](const Belief& b) {
    Vec2 mean = Vec2::Zero();
    for (const auto& [key, p] : b) mean += p * states_.nodes().at(key.second).weight;
    double second = 0.0;
    for (const auto& [key, p] : b) {
      const double s = states_.sigma(key.second);
      second += p * ((states_.nodes().at(key.second).weight - mean).squaredNorm() + s * s);
    }
    return std::pair{mean, std::sqrt(second)};
  };
  // The walker's offset from the expected centroid now is carried along.
  const Vec2 offset = belief.empty() ? Vec2::Zero() : Vec2(last - moments(belief).first);
  Belief b = belief;
  for (int k = 0; k < steps; ++k) {
    b = step(b);
    const auto [mean, spread] = moments(b);
    out.push_back({mean + offset, spread});
  }
  return out;
}

}  // namespace avp::parking
