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

void addTransitions(proto::GrowingHmmRecord& r, std::uint32_t origin, std::uint32_t goal,
                    const std::map<std::pair<std::uint32_t, std::uint32_t>, double>& table) {
  for (const auto& [key, count] : table) {
    auto* t = r.add_transitions();
    t->set_goal(goal);
    if (origin != 0) t->set_origin(origin);
    t->set_from(key.first);
    t->set_to(key.second);
    t->set_count(count);
  }
}

void addOnward(proto::GrowingHmmRecord& r, std::uint32_t origin, std::uint32_t goal,
               const std::map<std::uint32_t, GrowingHmm::OnwardPath>& paths) {
  for (const auto& [state, path] : paths) {
    auto* o = r.add_onward();
    o->set_goal(goal);
    if (origin != 0) o->set_origin(origin);
    o->set_state(state);
    o->set_visits(path.visits);
    if (path.came.squaredNorm() > 0.0) {
      o->set_came_x(path.came.x());
      o->set_came_y(path.came.y());
    }
    for (std::size_t k = 0; k < path.sum.size(); ++k) {
      o->add_sum_x(path.sum[k].x());
      o->add_sum_y(path.sum[k].y());
      o->add_reached(path.reached[k]);
    }
  }
}

}  // namespace

proto::GrowingHmmRecord toRecord(const GrowingHmm& hmm) {
  proto::GrowingHmmRecord r;
  *r.mutable_states() = toRecord(hmm.states());
  *r.mutable_goals() = toRecord(hmm.goals());
  const GrowingHmm::Counts& counts = hmm.counts();
  for (const auto& [goal, table] : counts.transitions) addTransitions(r, 0, goal, table);
  for (const auto& [journey, table] : counts.journey_transitions) addTransitions(r, journey.first, journey.second, table);
  for (const auto& [goal, ended] : counts.ended) {
    auto* e = r.add_ended();
    e->set_goal(goal);
    e->set_ended(ended);
  }
  for (const auto& [journey, n] : counts.journeys) {
    auto* e = r.add_ended();
    e->set_goal(journey.second);
    e->set_origin(journey.first);
    e->set_ended(n);
  }
  for (const auto& [from, targets] : counts.links) {
    for (std::uint32_t to : targets) {
      auto* l = r.add_links();
      l->set_from(from);
      l->set_to(to);
    }
  }
  for (const auto& [goal, paths] : counts.onward) addOnward(r, 0, goal, paths);
  for (const auto& [journey, paths] : counts.journey_onward) addOnward(r, journey.first, journey.second, paths);
  r.set_learnt(hmm.learnt());
  return r;
}

std::expected<void, std::string> restoreFromRecord(const proto::GrowingHmmRecord& r, GrowingHmm& hmm) {
  auto states = fromRecord(r.states(), hmm.config().states, "state");
  if (!states) return std::unexpected(states.error());
  auto goals = fromRecord(r.goals(), hmm.config().goals, "goal");
  if (!goals) return std::unexpected(goals.error());
  GrowingHmm::Counts counts;
  // A journey's origin is another goal that exists.
  const auto bad_origin = [&](std::uint32_t origin, std::uint32_t goal) {
    return origin != 0 && (origin == goal || !goals->nodes().contains(origin));
  };
  for (const auto& t : r.transitions()) {
    if (bad_origin(t.origin(), t.goal())) {
      return std::unexpected(fmt::format("transition count ({}, {} -> {}) is of a journey from {}, which is no other goal",
                                         t.goal(), t.from(), t.to(), t.origin()));
    }
    if (!goals->nodes().contains(t.goal()) || !states->nodes().contains(t.from()) || !states->nodes().contains(t.to())) {
      return std::unexpected(
          fmt::format("transition count ({}, {} -> {}) names a goal or state that does not exist", t.goal(), t.from(), t.to()));
    }
    if (!std::isfinite(t.count()) || t.count() < 0.0) {
      return std::unexpected(fmt::format("transition count ({}, {} -> {}) is {}", t.goal(), t.from(), t.to(), t.count()));
    }
    auto& table = t.origin() != 0 ? counts.journey_transitions[{t.origin(), t.goal()}] : counts.transitions[t.goal()];
    table[{t.from(), t.to()}] += t.count();
  }
  for (const auto& e : r.ended()) {
    if (!goals->nodes().contains(e.goal())) return std::unexpected(fmt::format("ended count of goal {}, which does not exist", e.goal()));
    if (!std::isfinite(e.ended()) || e.ended() < 0.0) return std::unexpected(fmt::format("ended count of goal {} is {}", e.goal(), e.ended()));
    if (bad_origin(e.origin(), e.goal())) {
      return std::unexpected(fmt::format("ended count of goal {} is of a journey from {}, which is no other goal", e.goal(), e.origin()));
    }
    (e.origin() != 0 ? counts.journeys[{e.origin(), e.goal()}] : counts.ended[e.goal()]) += e.ended();
  }
  for (const auto& l : r.links()) {
    if (!states->nodes().contains(l.from()) || !states->nodes().contains(l.to()) || l.from() == l.to()) {
      return std::unexpected(fmt::format("link {} -> {} joins no two existing states", l.from(), l.to()));
    }
    counts.links[l.from()].insert(l.to());
  }
  const auto points = static_cast<std::size_t>(std::max(0, hmm.config().onward_points));
  for (const auto& o : r.onward()) {
    if (!goals->nodes().contains(o.goal()) || !states->nodes().contains(o.state()) || bad_origin(o.origin(), o.goal())) {
      return std::unexpected(fmt::format("onward path ({}, {}, from {}) names a goal, state or origin that does not exist",
                                         o.goal(), o.state(), o.origin()));
    }
    const auto n = static_cast<std::size_t>(o.sum_x_size());
    if (o.sum_y_size() != o.sum_x_size() || o.reached_size() != o.sum_x_size()) {
      return std::unexpected(fmt::format("onward path ({}, {}) has {} x, {} y and {} reached: they must be as many",
                                         o.goal(), o.state(), o.sum_x_size(), o.sum_y_size(), o.reached_size()));
    }
    bool finite = std::isfinite(o.visits()) && o.visits() >= 0.0 && std::isfinite(o.came_x()) && std::isfinite(o.came_y());
    for (std::size_t k = 0; k < n && finite; ++k) {
      const auto i = static_cast<int>(k);
      finite = std::isfinite(o.sum_x(i)) && std::isfinite(o.sum_y(i)) && std::isfinite(o.reached(i)) && o.reached(i) >= 0.0 &&
               o.reached(i) <= o.visits();
    }
    if (!finite) {
      return std::unexpected(fmt::format("onward path ({}, {}): a sum is not finite, or a count negative or above its visits",
                                         o.goal(), o.state()));
    }
    GrowingHmm::OnwardPath& path =
        (o.origin() != 0 ? counts.journey_onward[{o.origin(), o.goal()}] : counts.onward[o.goal()])[o.state()];
    path.holdPoints(points);
    path.visits += o.visits();
    path.came += Vec2(o.came_x(), o.came_y());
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
