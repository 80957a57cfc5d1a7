#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include "avp/parking/grow_when_required.hpp"

namespace avp::parking {

struct GrowingHmmConfig {
  GwrConfig states;                      // over positions
  GwrConfig goals{3.0, 1.5, 0.3, 0.2, 0.02, 0.3, 1.05, 200, 1.0};  // over end points: coarser
  double pseudo_count = 0.1;             // alpha: a new row is not 0/0
};

// The growing HMM of DESIGN.md section 5.3: a state GWR over the positions
// of finished trajectories and a goal GWR over their end points; per goal,
// transition counts between states, sparse along the state GWR's edges plus
// self-loops, P(j | goal, i) = (A + alpha) / sum over i's successors; the
// emission N(mu_i, sigma_i^2 I). Trajectories are learnt as they end
// (resampled to a fixed step by the caller) and predicted with the model
// learnt so far: exact forward filtering over (goal, state) on the sparse
// graph, so no goal is lost as a particle filter's last particle can be.
class GrowingHmm {
 public:
  explicit GrowingHmm(GrowingHmmConfig config = {});

  // A finished trajectory (positions at the fixed step, its end last).
  void learn(const std::vector<Vec2>& trajectory);

  // P(goal, state | the observations so far), sparse.
  using Belief = std::map<std::pair<std::uint32_t, std::uint32_t>, double>;  // (goal, state) -> p
  Belief filter(const std::vector<Vec2>& observations) const;
  std::map<std::uint32_t, double> goalProbabilities(const Belief& belief) const;
  struct Prediction {
    Vec2 mean;
    double spread;  // m: sqrt of the expected squared distance from the mean
  };
  // `steps` steps ahead; the walker's offset from the state centroids at the
  // last observation is carried along.
  std::vector<Prediction> predict(const Belief& belief, const Vec2& last_observation, int steps) const;

  double transition(std::uint32_t goal, std::uint32_t from, std::uint32_t to) const;
  double emission(std::uint32_t state, const Vec2& z) const;
  const GrowWhenRequired& states() const { return states_; }
  const GrowWhenRequired& goals() const { return goals_; }
  Vec2 goalCentre(std::uint32_t goal) const { return goals_.nodes().at(goal).weight; }
  std::size_t learnt() const { return learnt_; }

 private:
  std::vector<std::uint32_t> successors(std::uint32_t state) const;
  // One row of goal's transition matrix: `from`'s successors and their
  // weights (count + alpha, each looked up once); returns the weights' sum.
  double row(std::uint32_t goal, std::uint32_t from, std::vector<std::uint32_t>& next, std::vector<double>& weight) const;
  Belief step(const Belief& belief) const;  // one transition, no observation
  void dropRemoved();

  GrowingHmmConfig config_;
  GrowWhenRequired states_;
  GrowWhenRequired goals_;
  // counts_[goal][(from, to)]
  std::map<std::uint32_t, std::map<std::pair<std::uint32_t, std::uint32_t>, double>> counts_;
  std::size_t learnt_ = 0;
};

}  // namespace avp::parking
