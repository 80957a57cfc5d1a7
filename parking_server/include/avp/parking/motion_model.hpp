#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "avp/geometry/pose2.hpp"

namespace avp::parking {

// Where the walkers bound for one goal went on from each state: for the
// state with GWR id `id`, points[first[id] .. first[id + 1]) are their mean
// displacements, every `step` m of their way, from where they crossed the
// state's centroid (empty where too few were seen there); open[id]: they
// went on past the last point (else they stopped there); heading[id]: the
// unit mean of the directions they had come in over their last second
// there (zero where none was seen moving). Kept by id, not by
// the model's dense index, so that a goal's table is rebuilt only when a
// walker bound for it is learnt.
struct OnwardPathTable {
  double step = 0.5;
  std::vector<std::uint32_t> first{0};
  std::vector<Vec2> points;
  std::vector<std::uint8_t> open;
  std::vector<Vec2> heading;
  std::span<const Vec2> of(std::uint32_t id) const {
    if (id + 1 >= first.size()) return {};
    return {points.data() + first[id], first[id + 1] - first[id]};
  }
  bool goesOn(std::uint32_t id) const { return id < open.size() && open[id] != 0; }
  Vec2 headingAt(std::uint32_t id) const { return id < heading.size() ? heading[id] : Vec2::Zero(); }
};

// What the walkers who started at one goal and ended at another did, by GWR
// state id: their transitions out of the state with id `id`, to[k] counted
// count[k] times for k in first[id] .. first[id + 1), and their onward paths.
struct JourneyModel {
  std::vector<std::uint32_t> first{0}, to;
  std::vector<double> count;
  std::shared_ptr<const OnwardPathTable> paths;
  std::span<const std::uint32_t> targets(std::uint32_t id) const {
    if (id + 1 >= first.size()) return {};
    return {to.data() + first[id], first[id + 1] - first[id]};
  }
  std::span<const double> counts(std::uint32_t id) const {
    if (id + 1 >= first.size()) return {};
    return {count.data() + first[id], first[id + 1] - first[id]};
  }
};

// A frozen, densely indexed copy of what the growing HMM has learnt, built
// after each learnt trajectory: filtering and prediction run on it many
// times per second, and the GWRs' maps keyed by stable ids are too slow to
// walk there. States and goals are numbered 0..n-1; `state_ids` and
// `goal_ids` give the GWR ids back.
struct MotionModel {
  std::vector<std::uint32_t> state_ids, goal_ids;
  std::vector<Vec2> centroid;          // per state
  std::vector<double> sigma;           // per state, m
  std::vector<Vec2> goal_centre;       // per goal
  std::vector<double> goal_prior;      // per goal, sums to 1: the share of learnt trajectories that ended there
  // Successors of state i: succ[first[i] .. first[i + 1]), i itself first.
  std::vector<std::uint32_t> first, succ;
  // prob[g * succ.size() + k]: P(succ[k] | goal g, its row's state).
  std::vector<double> prob;
  // Where most walkers bound for g went next from state i, never i itself
  // (what the filter's direction of flow below is taken from):
  // next_hop[g * states + i], or kNone where no learnt walker went on.
  static constexpr std::uint32_t kNone = 0xffffffffu;
  std::vector<std::uint32_t> next_hop;
  // Which way the walkers bound for g were going in state i, a unit vector
  // (zero where nothing was learnt): the heading they had come in over
  // their last second there (OnwardPathTable::heading), else the direction
  // to next_hop. The object's own last second is compared with it.
  std::vector<Vec2> flow;
  // How the walkers bound for g who moved on from a state shared out among
  // its successors (the state itself, first in its row, never):
  // onward[g * succ.size() + k], summing to 1 over a row, or all 0 where no
  // learnt walker went on. Predicted routes follow these.
  std::vector<double> onward;
  // Per goal (null where none was learnt): where its walkers went on from
  // each state.
  std::vector<std::shared_ptr<const OnwardPathTable>> paths;
  // Journeys: a trajectory that starts within origin_radius of a goal came
  // from there. journeys[o * goals + g] (null where none was learnt): what
  // the walkers from goal o to goal g did.
  double origin_radius = 3.0;
  std::vector<std::shared_ptr<const JourneyModel>> journeys;
  // The goal a trajectory that starts at `start` came from, or kNone.
  std::uint32_t originOf(const Vec2& start) const;
  const JourneyModel* journey(std::uint32_t origin, std::uint32_t goal) const {
    const std::size_t k = static_cast<std::size_t>(origin) * goals() + goal;
    return origin < goals() && k < journeys.size() ? journeys[k].get() : nullptr;
  }
  // Row i of goal's transitions for a walker who came from `origin`: the
  // journey's own counts where it has them, with `backoff` steps' worth of
  // the goal's row (its shares where the journey has none); over
  // successors(i), into `out`.
  void journeyRow(std::uint32_t origin, std::uint32_t goal, std::uint32_t i, double backoff,
                  std::vector<double>& out) const;

  // A coarse grid of states for the states near a point.
  Vec2 grid_origin = Vec2::Zero();
  double grid_cell = 2.0;
  int grid_cols = 0, grid_rows = 0;
  std::vector<std::uint32_t> cell_first, cell_states;

  std::size_t states() const { return centroid.size(); }
  std::size_t goals() const { return goal_centre.size(); }
  bool empty() const { return states() == 0 || goals() == 0; }
  std::span<const std::uint32_t> successors(std::uint32_t i) const {
    return {succ.data() + first[i], succ.data() + first[i + 1]};
  }
  std::span<const double> row(std::uint32_t goal, std::uint32_t i) const {
    return {prob.data() + goal * succ.size() + first[i], first[i + 1] - first[i]};
  }
  std::span<const double> onwardRow(std::uint32_t goal, std::uint32_t i) const {
    return {onward.data() + goal * succ.size() + first[i], first[i + 1] - first[i]};
  }
  // The onward paths a walker from `origin` (kNone: from anywhere) bound
  // for `goal` follows from state i: its journey's where they have a path
  // there, else the goal's; null where there is no table.
  const OnwardPathTable* onwardPathsFor(std::uint32_t origin, std::uint32_t goal, std::uint32_t i) const {
    const JourneyModel* j = journey(origin, goal);
    if (j != nullptr && !j->paths->of(state_ids[i]).empty()) return j->paths.get();
    return goal < paths.size() ? paths[goal].get() : nullptr;
  }
  // The goal's own (all its walkers').
  std::span<const Vec2> onwardPath(std::uint32_t goal, std::uint32_t i) const {
    const OnwardPathTable* t = onwardPathsFor(kNone, goal, i);
    return t != nullptr ? t->of(state_ids[i]) : std::span<const Vec2>{};
  }
  // The walkers went on past the end of the onward path (else they stopped there).
  bool onwardPathGoesOn(std::uint32_t goal, std::uint32_t i) const {
    const OnwardPathTable* t = onwardPathsFor(kNone, goal, i);
    return t != nullptr && t->goesOn(state_ids[i]);
  }
  double emission(std::uint32_t i, const Vec2& z) const;
  // States whose emission at z is not negligible (within `radius`); the
  // nearest state when there are none.
  void statesNear(const Vec2& z, double radius, std::vector<std::uint32_t>& out) const;

  void buildGrid();
};

}  // namespace avp::parking
