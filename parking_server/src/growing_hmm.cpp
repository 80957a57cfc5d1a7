#include "avp/parking/growing_hmm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <unordered_map>

namespace avp::parking {

namespace {
const std::map<std::uint32_t, GrowingHmm::OnwardPath> kNoPaths;
}  // namespace

GrowingHmm::GrowingHmm(GrowingHmmConfig config)
    : config_(config), states_(config.states), goals_(config.goals) {}

std::vector<std::uint32_t> GrowingHmm::successors(std::uint32_t state) const {
  std::vector<std::uint32_t> out{state};
  const auto& nb = states_.neighbours(state);
  for (std::uint32_t n : nb) out.push_back(n);
  if (const auto l = counts_.links.find(state); l != counts_.links.end()) {
    for (std::uint32_t n : l->second) {
      if (n != state && !nb.contains(n)) out.push_back(n);
    }
  }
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
  const auto g = counts_.transitions.find(goal);
  double total = 0.0;
  for (std::size_t k = 0; k < next.size(); ++k) {
    if (g != counts_.transitions.end()) {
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
  // Rows and columns of removed states go; so do the tables of removed
  // goals. One pass over each table for all the states removed at once: the
  // tables are most of what is learnt.
  const std::vector<std::uint32_t> removed_states = states_.takeRemoved();
  if (!removed_states.empty()) {
    const std::set<std::uint32_t> gone(removed_states.begin(), removed_states.end());
    const auto step_touches = [&](const auto& kv) { return gone.contains(kv.first.first) || gone.contains(kv.first.second); };
    for (auto& [goal, table] : counts_.transitions) std::erase_if(table, step_touches);
    for (auto& [journey, table] : counts_.journey_transitions) std::erase_if(table, step_touches);
    for (const std::uint32_t removed : gone) {
      counts_.links.erase(removed);
      for (auto& [from, to] : counts_.links) to.erase(removed);
      for (auto& [goal, paths] : counts_.onward) paths.erase(removed);
      for (auto& [journey, paths] : counts_.journey_onward) paths.erase(removed);
    }
    // (The built tables keep the removed ids until rebuilt: ids are never
    // reused, and nothing looks up a state that is not in the model.)
  }
  for (std::uint32_t removed : goals_.takeRemoved()) {
    counts_.transitions.erase(removed);
    counts_.ended.erase(removed);
    counts_.onward.erase(removed);
    const auto touches = [&](const auto& kv) { return kv.first.first == removed || kv.first.second == removed; };
    std::erase_if(counts_.journey_transitions, touches);
    std::erase_if(counts_.journeys, touches);
    std::erase_if(counts_.journey_onward, touches);
    std::erase_if(journey_models_, touches);
  }
}

std::uint32_t GrowingHmm::originOf(const Vec2& start) const {
  if (goals_.nodes().empty()) return 0;
  const std::uint32_t near = goals_.nearest(start);
  return (goals_.nodes().at(near).weight - start).norm() <= config_.origin_radius_m ? near : 0;
}

std::vector<std::uint32_t> GrowingHmm::stateSequence(std::uint32_t goal, const std::vector<Vec2>& trajectory) const {
  // Viterbi in log space over the states near each observation. A step that
  // no edge explains (the graph has a hole there) closes the sequence so far
  // and starts a new one; 0, never a GWR id, separates them.
  struct Cell {
    std::uint32_t state;
    double score;
    int back;  // index into the previous step's cells, -1 at a start
    double log_emission = 0.0;
  };
  std::vector<std::vector<Cell>> lattice;
  std::vector<std::uint32_t> out;
  std::unordered_map<std::uint32_t, double> sigma;
  // The states near the trajectory, bucketed in viterbi_radius squares:
  // each observation looks at the 3 x 3 around its own (walking every node
  // of the network for each would be a fifth of learning).
  const double r = config_.viterbi_radius, r2 = r * r;
  Eigen::AlignedBox2d box;
  for (const Vec2& z : trajectory) box.extend(z);
  const Vec2 corner = box.isEmpty() ? Vec2::Zero() : Vec2(box.min() - Vec2(r, r));
  const int cols = box.isEmpty() ? 1 : static_cast<int>((box.max().x() - corner.x() + r) / r) + 1;
  const int rows = box.isEmpty() ? 1 : static_cast<int>((box.max().y() - corner.y() + r) / r) + 1;
  std::vector<std::vector<std::pair<std::uint32_t, Vec2>>> buckets(static_cast<std::size_t>(cols * rows));
  const auto cellOf = [&](const Vec2& p, int& cx, int& cy) {
    cx = static_cast<int>(std::floor((p.x() - corner.x()) / r));
    cy = static_cast<int>(std::floor((p.y() - corner.y()) / r));
    return cx >= 0 && cy >= 0 && cx < cols && cy < rows;
  };
  for (const auto& [id, n] : states_.nodes()) {
    int cx = 0, cy = 0;
    if (cellOf(n.weight, cx, cy)) buckets[static_cast<std::size_t>(cy * cols + cx)].emplace_back(id, n.weight);
  }
  const auto candidates = [&](const Vec2& z) {
    std::vector<Cell> cells;
    int cx = 0, cy = 0;
    cellOf(z, cx, cy);  // (every observation is inside the box)
    for (int y = std::max(0, cy - 1); y <= std::min(rows - 1, cy + 1); ++y) {
      for (int x = std::max(0, cx - 1); x <= std::min(cols - 1, cx + 1); ++x) {
        for (const auto& [id, at] : buckets[static_cast<std::size_t>(y * cols + x)]) {
          if ((at - z).squaredNorm() <= r2) {
            cells.push_back({id, -std::numeric_limits<double>::infinity(), -1});
          }
        }
      }
    }
    // In id order, as walking the network gave them (ties keep their order).
    std::sort(cells.begin(), cells.end(), [](const Cell& a, const Cell& b) { return a.state < b.state; });
    if (cells.empty()) cells.push_back({states_.nearest(z), -std::numeric_limits<double>::infinity(), -1});
    for (Cell& c : cells) {
      // sigma walks the node's edges: once per state per trajectory.
      auto [it, fresh] = sigma.try_emplace(c.state, 0.0);
      if (fresh) it->second = states_.sigma(c.state);
      const double s2 = it->second * it->second;
      const double d2 = (states_.nodes().at(c.state).weight - z).squaredNorm();
      c.log_emission = -0.5 * d2 / s2 - std::log(2.0 * M_PI * s2);
    }
    return cells;
  };
  const auto start = [&](const Vec2& z) {
    auto cells = candidates(z);
    for (Cell& c : cells) c.score = c.log_emission;
    return cells;
  };
  const auto close = [&]() {
    if (lattice.empty()) return;
    std::vector<std::uint32_t> segment;
    const auto& last = lattice.back();
    int k = static_cast<int>(std::max_element(last.begin(), last.end(), [](const Cell& a, const Cell& b) {
                               return a.score < b.score;
                             }) - last.begin());
    for (std::size_t t = lattice.size(); t-- > 0;) {
      segment.push_back(lattice[t][static_cast<std::size_t>(k)].state);
      k = lattice[t][static_cast<std::size_t>(k)].back;
    }
    if (!out.empty()) out.push_back(0);
    out.insert(out.end(), segment.rbegin(), segment.rend());
    lattice.clear();
  };
  std::vector<std::uint32_t> next;
  std::vector<double> weight;
  for (const Vec2& z : trajectory) {
    if (lattice.empty()) {
      lattice.push_back(start(z));
      continue;
    }
    auto cells = candidates(z);
    const auto& prev = lattice.back();
    bool reached = false;
    // Along the row's successors, or to a state near enough that no edge
    // joins yet, at the weight a new successor would get.
    for (std::size_t i = 0; i < prev.size(); ++i) {
      const double total = row(goal, prev[i].state, next, weight);
      const Vec2& from = states_.nodes().at(prev[i].state).weight;
      for (Cell& c : cells) {
        const auto k = std::find(next.begin(), next.end(), c.state);
        double p = 0.0;
        if (k != next.end()) {
          p = weight[static_cast<std::size_t>(k - next.begin())] / total;
        } else if ((states_.nodes().at(c.state).weight - from).norm() <= config_.max_link_m) {
          p = config_.pseudo_count / (total + config_.pseudo_count);
        } else {
          continue;
        }
        const double score = prev[i].score + std::log(p);
        if (score > c.score) {
          c.score = score;
          c.back = static_cast<int>(i);
          reached = true;
        }
      }
    }
    if (!reached) {
      close();
      lattice.push_back(start(z));
      continue;
    }
    std::erase_if(cells, [](const Cell& c) { return c.back < 0; });
    for (Cell& c : cells) c.score += c.log_emission;
    lattice.push_back(std::move(cells));
  }
  close();
  return out;
}

void GrowingHmm::learn(const std::vector<Vec2>& trajectory) {
  if (trajectory.size() < 2) return;
  std::uint32_t origin = originOf(trajectory.front());  // among the goals known before its own end
  for (const Vec2& z : trajectory) states_.learn(z);
  goals_.learn(trajectory.back());
  dropRemoved();
  const std::uint32_t goal = goals_.nearest(trajectory.back());
  if (!goals_.nodes().contains(origin) || origin == goal) origin = 0;
  const Journey journey{origin, goal};
  auto& table = counts_.transitions[goal];
  auto* journey_table = origin != 0 ? &counts_.journey_transitions[journey] : nullptr;
  const auto sequence = stateSequence(goal, trajectory);
  for (std::size_t t = 1; t < sequence.size(); ++t) {
    if (sequence[t - 1] == 0 || sequence[t] == 0) continue;
    table[{sequence[t - 1], sequence[t]}] += 1.0;
    if (journey_table != nullptr) (*journey_table)[{sequence[t - 1], sequence[t]}] += 1.0;
    if (sequence[t - 1] != sequence[t] && !states_.neighbours(sequence[t - 1]).contains(sequence[t])) {
      counts_.links[sequence[t - 1]].insert(sequence[t]);
    }
  }
  std::vector<std::map<std::uint32_t, OnwardPath>*> onward{&counts_.onward[goal]};
  if (origin != 0) {
    onward.push_back(&counts_.journey_onward[journey]);
    counts_.journeys[journey] += 1.0;
    journey_changed_.insert(journey);
  }
  learnOnward(onward, trajectory, sequence);
  onward_changed_.insert(goal);
  counts_.ended[goal] += 1.0;
  ++learnt_;
  model_.reset();
}

void GrowingHmm::learnOnward(const std::vector<std::map<std::uint32_t, OnwardPath>*>& into,
                             const std::vector<Vec2>& trajectory, const std::vector<std::uint32_t>& sequence) {
  const auto K = static_cast<std::size_t>(std::max(0, config_.onward_points));
  const std::size_t T = trajectory.size();
  if (K == 0 || T < 2) return;
  std::vector<double> along(T, 0.0);
  for (std::size_t t = 1; t < T; ++t) along[t] = along[t - 1] + (trajectory[t] - trajectory[t - 1]).norm();
  // The point `s` along the trajectory (clamped to its ends).
  const auto pointAt = [&](double s) -> std::optional<Vec2> {
    if (s > along.back()) return std::nullopt;
    if (s <= 0.0) return trajectory.front();
    const std::size_t j = static_cast<std::size_t>(std::upper_bound(along.begin(), along.end(), s) - along.begin()) - 1;
    if (j + 1 >= T) return trajectory.back();
    const double span = along[j + 1] - along[j];
    const double f = span > 0.0 ? (s - along[j]) / span : 0.0;
    return trajectory[j] + f * (trajectory[j + 1] - trajectory[j]);
  };
  std::vector<OnwardPath*> paths(into.size());
  std::size_t t = 0;  // the observation of sequence[q]; 0 in the sequence separates its pieces
  for (std::size_t q = 0; q < sequence.size(); ++q) {
    if (sequence[q] == 0) continue;
    const std::size_t at = t++;
    // The walker's way is measured from where it crossed the state's
    // centroid (its along-track offset in the state taken off): a walker
    // 0.5 m past the centroid is 0.5 m further on, not 0.5 m aside.
    const Vec2 ahead = trajectory[std::min(at + 1, T - 1)] - trajectory[at > 0 ? at - 1 : 0];
    const Vec2 came = at >= config_.flow_steps ? Vec2(trajectory[at] - trajectory[at - config_.flow_steps]) : Vec2::Zero();
    const bool came_moving = came.norm() >= config_.onward_min_motion_m;
    const bool going_on = ahead.norm() >= config_.onward_min_motion_m;  // standing: no way to measure
    if (!came_moving && !going_on) continue;
    for (std::size_t n = 0; n < into.size(); ++n) {
      paths[n] = &(*into[n])[sequence[q]];
      paths[n]->holdPoints(K);  // (a path is as long wherever it was made)
      if (came_moving) paths[n]->came += came.normalized();
    }
    if (!going_on) continue;
    const Vec2 u = ahead.normalized();
    const double a = std::clamp((trajectory[at] - states_.nodes().at(sequence[q]).weight).dot(u), -2.0, 2.0);
    const Vec2 base = trajectory[at] - a * u;
    for (OnwardPath* path : paths) path->visits += 1.0;
    for (std::size_t k = 0; k < K; ++k) {
      const auto p = pointAt(along[at] - a + config_.onward_step_m * static_cast<double>(k + 1));
      if (!p) break;
      for (OnwardPath* path : paths) {
        path->sum[k] += *p - base;
        path->reached[k] += 1.0;
      }
    }
  }
}

void GrowingHmm::restore(GrowWhenRequired states, GrowWhenRequired goals, Counts counts, std::size_t learnt) {
  states_ = std::move(states);
  goals_ = std::move(goals);
  counts_ = std::move(counts);
  learnt_ = learnt;
  onward_paths_.clear();
  journey_models_.clear();
  journey_changed_.clear();
  model_.reset();
}

std::shared_ptr<const OnwardPathTable> GrowingHmm::onwardTable(const std::map<std::uint32_t, OnwardPath>& paths) const {
  auto table = std::make_shared<OnwardPathTable>();
  table->step = config_.onward_step_m;
  if (paths.empty()) return table;
  const std::uint32_t last = paths.rbegin()->first;
  table->first.assign(last + 2, 0);
  table->open.assign(last + 1, 0);
  table->heading.assign(last + 1, Vec2::Zero());
  // A path goes as far as half the walkers seen there went on.
  const auto length = [&](const OnwardPath& path) {
    std::size_t k = 0;
    if (path.visits < config_.onward_min_visits) return k;
    while (k < path.sum.size() && path.reached[k] >= 0.5 * path.visits) ++k;
    return k;
  };
  std::size_t total = 0;
  for (const auto& [id, path] : paths) total += length(path);
  table->points.reserve(total);  // one allocation: rebuilt after every learnt walk, it grew in steps
  std::uint32_t filled = 0;      // first[] is set up to here
  for (const auto& [id, path] : paths) {
    for (; filled <= id; ++filled) table->first[filled] = static_cast<std::uint32_t>(table->points.size());
    const std::size_t k = length(path);
    for (std::size_t n = 0; n < k; ++n) table->points.push_back(path.sum[n] / path.reached[n]);
    table->open[id] = k == path.sum.size() ? 1 : 0;
    if (path.came.norm() > 1e-9) table->heading[id] = path.came.normalized();
  }
  table->first[last + 1] = static_cast<std::uint32_t>(table->points.size());
  return table;
}

std::shared_ptr<const OnwardPathTable> GrowingHmm::onwardPaths(std::uint32_t goal) const {
  auto& cached = onward_paths_[goal];
  if (cached && !onward_changed_.contains(goal)) return cached;
  const auto paths = counts_.onward.find(goal);
  cached = onwardTable(paths != counts_.onward.end() ? paths->second : kNoPaths);
  onward_changed_.erase(goal);
  return cached;
}

std::shared_ptr<const JourneyModel> GrowingHmm::journeyModel(const Journey& journey) const {
  auto& cached = journey_models_[journey];
  if (cached && !journey_changed_.contains(journey)) return cached;
  auto j = std::make_shared<JourneyModel>();
  if (const auto t = counts_.journey_transitions.find(journey); t != counts_.journey_transitions.end() && !t->second.empty()) {
    // The counts are ordered by (from, to): each from's run is contiguous.
    const std::uint32_t last = t->second.rbegin()->first.first;
    j->first.assign(last + 2, 0);
    std::uint32_t filled = 0;
    for (const auto& [key, count] : t->second) {
      for (; filled <= key.first; ++filled) j->first[filled] = static_cast<std::uint32_t>(j->to.size());
      j->to.push_back(key.second);
      j->count.push_back(count);
    }
    j->first[last + 1] = static_cast<std::uint32_t>(j->to.size());
  }
  const auto paths = counts_.journey_onward.find(journey);
  j->paths = onwardTable(paths != counts_.journey_onward.end() ? paths->second : kNoPaths);
  journey_changed_.erase(journey);
  cached = std::move(j);
  return cached;
}

std::shared_ptr<const MotionModel> GrowingHmm::model() const {
  if (model_) return model_;
  auto m = std::make_shared<MotionModel>();
  std::vector<std::uint32_t> index(states_.nextId() + 1, MotionModel::kNone);
  for (const auto& [id, n] : states_.nodes()) {
    index[id] = static_cast<std::uint32_t>(m->state_ids.size());
    m->state_ids.push_back(id);
    m->centroid.push_back(n.weight);
    m->sigma.push_back(states_.sigma(id));
  }
  m->first.push_back(0);
  for (std::uint32_t id : m->state_ids) {
    for (std::uint32_t n : successors(id)) m->succ.push_back(index[n]);
    m->first.push_back(static_cast<std::uint32_t>(m->succ.size()));
  }
  double ended = 0.0;
  for (const auto& [id, n] : goals_.nodes()) {
    m->goal_ids.push_back(id);
    m->goal_centre.push_back(n.weight);
    const auto e = counts_.ended.find(id);
    m->goal_prior.push_back(config_.learnt_goal_prior ? 1.0 + (e == counts_.ended.end() ? 0.0 : e->second) : 1.0);
    ended += m->goal_prior.back();
  }
  for (double& p : m->goal_prior) p /= ended;
  const std::size_t S = m->states(), E = m->succ.size();
  m->prob.assign(m->goals() * E, config_.pseudo_count);
  m->next_hop.assign(m->goals() * S, MotionModel::kNone);
  m->flow.assign(m->goals() * S, Vec2::Zero());
  m->onward.assign(m->goals() * E, 0.0);
  std::vector<double> best(S);
  for (std::uint32_t id : m->goal_ids) m->paths.push_back(onwardPaths(id));
  for (std::uint32_t g = 0; g < m->goals(); ++g) {
    const OnwardPathTable* paths = m->paths[g].get();
    double* p = m->prob.data() + g * E;
    std::fill(best.begin(), best.end(), 0.0);
    if (const auto table = counts_.transitions.find(m->goal_ids[g]); table != counts_.transitions.end()) {
      for (const auto& [key, count] : table->second) {
        const std::uint32_t i = key.first < index.size() ? index[key.first] : MotionModel::kNone;
        const std::uint32_t j = key.second < index.size() ? index[key.second] : MotionModel::kNone;
        if (i == MotionModel::kNone || j == MotionModel::kNone) continue;
        for (std::uint32_t k = m->first[i]; k < m->first[i + 1]; ++k) {
          if (m->succ[k] != j) continue;
          p[k] += count;
          if (j != i) m->onward[g * E + k] += count;
          if (j != i && count > best[i]) {
            best[i] = count;
            m->next_hop[g * S + i] = j;
          }
        }
      }
    }
    double* onward = m->onward.data() + g * E;
    for (std::uint32_t i = 0; i < S; ++i) {
      // The counts of moves on (no self-loop) shared out over the row.
      double moved = 0.0;
      for (std::uint32_t k = m->first[i] + 1; k < m->first[i + 1]; ++k) moved += onward[k];
      if (moved > 0.0) {
        for (std::uint32_t k = m->first[i] + 1; k < m->first[i + 1]; ++k) onward[k] /= moved;
      }
      const std::uint32_t j = m->next_hop[g * S + i];
      if (const Vec2 came = paths->headingAt(m->state_ids[i]); came.squaredNorm() > 0.0) {
        m->flow[g * S + i] = came;
      } else if (j != MotionModel::kNone && (m->centroid[j] - m->centroid[i]).norm() > 1e-9) {
        m->flow[g * S + i] = (m->centroid[j] - m->centroid[i]).normalized();
      }
      double total = 0.0;
      for (std::uint32_t k = m->first[i]; k < m->first[i + 1]; ++k) total += p[k];
      for (std::uint32_t k = m->first[i]; k < m->first[i + 1]; ++k) p[k] /= total;
    }
  }
  m->origin_radius = config_.origin_radius_m;
  const std::size_t G = m->goals();
  std::map<std::uint32_t, std::uint32_t> goal_index;
  for (std::uint32_t g = 0; g < G; ++g) goal_index[m->goal_ids[g]] = g;
  m->journeys.assign(G * G, nullptr);
  for (const auto& [journey, n] : counts_.journeys) {
    const auto o = goal_index.find(journey.first), g = goal_index.find(journey.second);
    if (o != goal_index.end() && g != goal_index.end()) m->journeys[o->second * G + g->second] = journeyModel(journey);
  }
  std::erase_if(journey_models_, [&](const auto& kv) { return !counts_.journeys.contains(kv.first); });
  std::erase_if(onward_paths_, [&](const auto& kv) { return !goals_.nodes().contains(kv.first); });
  m->buildGrid();
  model_ = std::move(m);
  return model_;
}

}  // namespace avp::parking
