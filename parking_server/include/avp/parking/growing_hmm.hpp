#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <vector>

#include "avp/parking/grow_when_required.hpp"
#include "avp/parking/motion_model.hpp"

namespace avp::parking {

struct GrowingHmmConfig {
  GwrConfig states;                      // over positions
  // Over end points: coarser, a new goal where the unexplained end is, and
  // no pull between goals (they are separate places, not a surface); an
  // end farther than 3 m from every goal is a new goal at once (dragging a
  // young goal metres across the car park towards it would misplace both).
  GwrConfig goals{3.0, 1.5, 1.01, 0.2, 0.0, 0.3, 1.05, 200, 1.0, true};
  double pseudo_count = 0.1;             // alpha: a new row is not 0/0
  // p(goal): the share of learnt trajectories that ended at each goal
  // (Laplace-smoothed), or uniform as in the paper. Walks share long
  // stretches; how often each goal is the end is what tells them apart there.
  bool learnt_goal_prior = true;
  double viterbi_radius = 2.5;           // m: states considered for an observation when learning
  // A step between states the GWR has not (or no longer) joined by an edge
  // is learnt as a link of its own when they are at most this far apart
  // (the network has holes where it is young); farther, the sequence splits.
  double max_link_m = 2.0;
  // Onward paths: where the walkers bound for a goal went on from a state,
  // every `onward_step_m` of the way up to `onward_points` of them.
  double onward_step_m = 0.5;
  int onward_points = 24;
  double onward_min_visits = 2.0;  // observations in a state before its onward path is used
  double onward_min_motion_m = 0.2;  // over two steps: a walker standing still says nothing of its way
  // The walkers' heading in a state (OnwardPath::came) is measured over
  // this many steps back, when they moved at least onward_min_motion_m:
  // as the filter measures an object's (MotionFilterConfig::direction_steps).
  std::size_t flow_steps = 2;
  // A trajectory that starts this near a goal (m) came from there: its
  // transitions and onward paths are counted for its (origin, goal) too.
  // At a junction a goal's walkers split by where they came from, which
  // per-goal counts cannot tell (MotionModel::journeys).
  double origin_radius_m = 3.0;
};

// The learning half of the growing HMM (docs/design.md, Growing HMM): a state
// GWR over the positions of finished trajectories and a goal GWR over their
// end points; per goal, transition counts between states, sparse along the
// state GWR's edges plus self-loops (and the links walkers were seen to take
// where the network has no edge), P(j | goal, i) = (A + alpha) / sum over
// i's successors; the emission N(mu_i, sigma_i^2 I). A finished trajectory
// (resampled to a fixed step by the caller) is learnt along its Viterbi state
// sequence, and so are its onward paths: from each state it passed, the way
// it went on, every onward_step_m, measured from where it crossed the
// state's centroid (summed per goal and state: the model's mean onward
// paths, which predictions follow). A trajectory that started at a goal
// is counted for its journey, (origin, goal), too: the filter steps an
// object that came from a goal by its journey's transitions and predicts
// along its journey's onward paths, where the goal's walkers from
// everywhere would blur a split by origin into one mean way (a lower 5 s
// ADE in bench/motion_eval). Counts, not probabilities, are kept so that
// rows and columns come and go with the GWRs' nodes. `model()` is the frozen copy that filtering
// and prediction (motion_filter.hpp, motion_prediction.hpp) run on.
class GrowingHmm {
 public:
  explicit GrowingHmm(GrowingHmmConfig config = {});

  // A finished trajectory (positions at the fixed step, its end last).
  void learn(const std::vector<Vec2>& trajectory);

  // The model learnt so far; rebuilt on the first call after a learn, shared
  // by every filter until the next.
  std::shared_ptr<const MotionModel> model() const;

  double transition(std::uint32_t goal, std::uint32_t from, std::uint32_t to) const;
  double emission(std::uint32_t state, const Vec2& z) const;
  const GrowWhenRequired& states() const { return states_; }
  const GrowWhenRequired& goals() const { return goals_; }
  Vec2 goalCentre(std::uint32_t goal) const { return goals_.nodes().at(goal).weight; }
  std::size_t learnt() const { return learnt_; }
  const GrowingHmmConfig& config() const { return config_; }

  // The Viterbi state sequence of a trajectory bound for `goal`, as learning
  // sees it (GWR ids; a jump the graph has no edge for splits it: there the
  // sequence starts again).
  std::vector<std::uint32_t> stateSequence(std::uint32_t goal, const std::vector<Vec2>& trajectory) const;

  // The sums of one (goal, state)'s onward path: `visits` observations of
  // walkers in the state; sum[k] of their displacements once they had gone
  // (k + 1) * onward_step_m on, over the reached[k] of them that went so far.
  struct OnwardPath {
    double visits = 0.0;
    // The sum of the unit directions they had come in over their last
    // second (flow_steps observations) there.
    Vec2 came = Vec2::Zero();
    std::vector<Vec2> sum;
    std::vector<double> reached;
    // `points` steps, all zero, unless it has them already.
    void holdPoints(std::size_t points) {
      if (sum.size() == points) return;
      sum.assign(points, Vec2::Zero());
      reached.assign(points, 0.0);
    }
  };
  using Journey = std::pair<std::uint32_t, std::uint32_t>;  // (origin goal, goal), GWR ids
  // Everything learnt, for saving and loading.
  struct Counts {
    std::map<std::uint32_t, std::map<std::pair<std::uint32_t, std::uint32_t>, double>> transitions;  // [goal][(from, to)]
    std::map<std::uint32_t, double> ended;  // trajectories per goal
    // Steps walkers took between states the GWR had not joined (from -> to).
    std::map<std::uint32_t, std::set<std::uint32_t>> links;
    // [goal][state]: the walkers' displacements from where they were in
    // the state, summed at each onward_step_m of the way they went on.
    std::map<std::uint32_t, std::map<std::uint32_t, OnwardPath>> onward;
    // The same for the trajectories that started at a goal, by (origin,
    // goal); one that started near no goal is in its goal's counts only.
    std::map<Journey, std::map<std::pair<std::uint32_t, std::uint32_t>, double>> journey_transitions;
    std::map<Journey, double> journeys;  // trajectories
    std::map<Journey, std::map<std::uint32_t, OnwardPath>> journey_onward;
  };
  const Counts& counts() const { return counts_; }
  // The goal (GWR id) a trajectory starting at `start` came from: the
  // nearest within origin_radius_m, else 0.
  std::uint32_t originOf(const Vec2& start) const;
  void restore(GrowWhenRequired states, GrowWhenRequired goals, Counts counts, std::size_t learnt);

 private:
  // i itself, its GWR neighbours, then its links.
  std::vector<std::uint32_t> successors(std::uint32_t state) const;
  // One row of goal's transition matrix: `from`'s successors and their
  // weights (count + alpha, each looked up once); returns the weights' sum.
  double row(std::uint32_t goal, std::uint32_t from, std::vector<std::uint32_t>& next, std::vector<double>& weight) const;
  void dropRemoved();
  // Into each of `into` (a goal's onward paths, its journey's).
  void learnOnward(const std::vector<std::map<std::uint32_t, OnwardPath>*>& into, const std::vector<Vec2>& trajectory,
                   const std::vector<std::uint32_t>& sequence);
  std::shared_ptr<const OnwardPathTable> onwardPaths(std::uint32_t goal) const;
  std::shared_ptr<const OnwardPathTable> onwardTable(const std::map<std::uint32_t, OnwardPath>& paths) const;
  // A journey's part of the model (rebuilt when a trajectory of it is learnt).
  std::shared_ptr<const JourneyModel> journeyModel(const Journey& journey) const;

  GrowingHmmConfig config_;
  GrowWhenRequired states_;
  GrowWhenRequired goals_;
  Counts counts_;
  std::size_t learnt_ = 0;
  mutable std::shared_ptr<const MotionModel> model_;
  // Each goal's onward paths as the last model saw them, and the goals
  // learnt since (only theirs are built again).
  mutable std::map<std::uint32_t, std::shared_ptr<const OnwardPathTable>> onward_paths_;
  mutable std::set<std::uint32_t> onward_changed_;
  mutable std::map<Journey, std::shared_ptr<const JourneyModel>> journey_models_;
  mutable std::set<Journey> journey_changed_;
};

}  // namespace avp::parking
