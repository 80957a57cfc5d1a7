#include "avp/parking/growing_hmm_record.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace avp::parking {

namespace {

proto::GwrRecord toRecord(const GrowWhenRequired& gwr) {
  proto::GwrRecord r;
  for (const auto& [id, n] : gwr.nodes()) {
    auto* node = r.add_nodes();
    node->set_id(id);
    node->set_x(n.weight.x());
    node->set_y(n.weight.y());
    node->set_habituation(n.habituation);
  }
  for (const auto& e : gwr.edges()) {
    auto* edge = r.add_edges();
    edge->set_a(e.a);
    edge->set_b(e.b);
    edge->set_age(e.age);
  }
  r.set_next_id(gwr.nextId());
  return r;
}

std::expected<GrowWhenRequired, std::string> fromRecord(const proto::GwrRecord& r, const GwrConfig& config,
                                                        const char* what) {
  std::map<std::uint32_t, GrowWhenRequired::Node> nodes;
  for (const auto& n : r.nodes()) {
    if (!std::isfinite(n.x()) || !std::isfinite(n.y()) || !std::isfinite(n.habituation())) {
      return std::unexpected(fmt::format("{} node {}: position or habituation is not finite", what, n.id()));
    }
    if (n.id() == 0 || n.id() >= r.next_id()) {
      return std::unexpected(fmt::format("{} node id {} is not in 1..next_id-1 ({})", what, n.id(), r.next_id()));
    }
    if (!nodes.emplace(n.id(), GrowWhenRequired::Node{Vec2(n.x(), n.y()), n.habituation()}).second) {
      return std::unexpected(fmt::format("{} node id {} appears twice", what, n.id()));
    }
  }
  std::vector<GrowWhenRequired::Edge> edges;
  for (const auto& e : r.edges()) {
    if (!nodes.contains(e.a()) || !nodes.contains(e.b()) || e.a() == e.b()) {
      return std::unexpected(fmt::format("{} edge {}-{} joins no two existing nodes", what, e.a(), e.b()));
    }
    edges.push_back({e.a(), e.b(), e.age()});
  }
  GrowWhenRequired gwr(config);
  gwr.restore(std::move(nodes), edges, r.next_id());
  return gwr;
}

}  // namespace

proto::GrowingHmmRecord toRecord(const GrowingHmm& hmm) {
  proto::GrowingHmmRecord r;
  *r.mutable_states() = toRecord(hmm.states());
  *r.mutable_goals() = toRecord(hmm.goals());
  for (const auto& [goal, table] : hmm.counts().transitions) {
    for (const auto& [key, count] : table) {
      auto* t = r.add_transitions();
      t->set_goal(goal);
      t->set_from(key.first);
      t->set_to(key.second);
      t->set_count(count);
    }
  }
  for (const auto& [goal, ended] : hmm.counts().ended) {
    auto* e = r.add_ended();
    e->set_goal(goal);
    e->set_ended(ended);
  }
  for (const auto& [from, targets] : hmm.counts().links) {
    for (std::uint32_t to : targets) {
      auto* l = r.add_links();
      l->set_from(from);
      l->set_to(to);
    }
  }
  for (const auto& [goal, paths] : hmm.counts().onward) {
    for (const auto& [state, path] : paths) {
      auto* o = r.add_onward();
      o->set_goal(goal);
      o->set_state(state);
      o->set_visits(path.visits);
      for (std::size_t k = 0; k < path.sum.size(); ++k) {
        o->add_sum_x(path.sum[k].x());
        o->add_sum_y(path.sum[k].y());
        o->add_reached(path.reached[k]);
      }
    }
  }
  r.set_learnt(hmm.learnt());
  return r;
}

std::expected<void, std::string> restoreFromRecord(const proto::GrowingHmmRecord& r, GrowingHmm& hmm) {
  auto states = fromRecord(r.states(), hmm.config().states, "state");
  if (!states) return std::unexpected(states.error());
  auto goals = fromRecord(r.goals(), hmm.config().goals, "goal");
  if (!goals) return std::unexpected(goals.error());
  GrowingHmm::Counts counts;
  for (const auto& t : r.transitions()) {
    if (!goals->nodes().contains(t.goal()) || !states->nodes().contains(t.from()) || !states->nodes().contains(t.to())) {
      return std::unexpected(
          fmt::format("transition count ({}, {} -> {}) names a goal or state that does not exist", t.goal(), t.from(), t.to()));
    }
    if (!std::isfinite(t.count()) || t.count() < 0.0) {
      return std::unexpected(fmt::format("transition count ({}, {} -> {}) is {}", t.goal(), t.from(), t.to(), t.count()));
    }
    counts.transitions[t.goal()][{t.from(), t.to()}] += t.count();
  }
  for (const auto& e : r.ended()) {
    if (!goals->nodes().contains(e.goal())) return std::unexpected(fmt::format("ended count of goal {}, which does not exist", e.goal()));
    if (!std::isfinite(e.ended()) || e.ended() < 0.0) return std::unexpected(fmt::format("ended count of goal {} is {}", e.goal(), e.ended()));
    counts.ended[e.goal()] += e.ended();
  }
  for (const auto& l : r.links()) {
    if (!states->nodes().contains(l.from()) || !states->nodes().contains(l.to()) || l.from() == l.to()) {
      return std::unexpected(fmt::format("link {} -> {} joins no two existing states", l.from(), l.to()));
    }
    counts.links[l.from()].insert(l.to());
  }
  const auto points = static_cast<std::size_t>(std::max(0, hmm.config().onward_points));
  for (const auto& o : r.onward()) {
    if (!goals->nodes().contains(o.goal()) || !states->nodes().contains(o.state())) {
      return std::unexpected(fmt::format("onward path ({}, {}) names a goal or state that does not exist", o.goal(), o.state()));
    }
    const auto n = static_cast<std::size_t>(o.sum_x_size());
    if (o.sum_y_size() != o.sum_x_size() || o.reached_size() != o.sum_x_size()) {
      return std::unexpected(fmt::format("onward path ({}, {}) has {} x, {} y and {} reached: they must be as many",
                                         o.goal(), o.state(), o.sum_x_size(), o.sum_y_size(), o.reached_size()));
    }
    bool finite = std::isfinite(o.visits()) && o.visits() >= 0.0;
    for (std::size_t k = 0; k < n && finite; ++k) {
      const auto i = static_cast<int>(k);
      finite = std::isfinite(o.sum_x(i)) && std::isfinite(o.sum_y(i)) && std::isfinite(o.reached(i)) && o.reached(i) >= 0.0 &&
               o.reached(i) <= o.visits();
    }
    if (!finite) {
      return std::unexpected(fmt::format("onward path ({}, {}): a sum is not finite, or a count negative or above its visits",
                                         o.goal(), o.state()));
    }
    GrowingHmm::OnwardPath& path = counts.onward[o.goal()][o.state()];
    path.holdPoints(points);
    path.visits += o.visits();
    // Saved with another number of steps: as far as both go.
    for (std::size_t k = 0; k < std::min(n, points); ++k) {
      const auto i = static_cast<int>(k);
      path.sum[k] += Vec2(o.sum_x(i), o.sum_y(i));
      path.reached[k] += o.reached(i);
    }
  }
  hmm.restore(std::move(*states), std::move(*goals), std::move(counts), r.learnt());
  return {};
}

}  // namespace avp::parking
