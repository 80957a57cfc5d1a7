#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <span>
#include <vector>

#include "avp/parking/motion_model.hpp"

namespace avp::parking {

struct MotionFilterConfig {
  enum class Method {
    kExact,      // forward filtering over every (goal, state) pair with mass: no goal is ever lost
    kParticles,  // the paper's particle filter over (goal, state), resampled every step
  };
  Method method = Method::kExact;
  int particles = 1000;
  std::uint64_t seed = 1;
  double prune = 1e-7;        // exact: pairs lighter than this share of the mass are dropped
  double start_radius = 2.5;  // m: states a first observation may be in
  std::size_t history = 240;  // observations kept to start again on a newer model (2 min at 0.5 s)
  // The direction of motion is observed too (over the last `direction_steps`
  // observations, when the object moved at least `direction_min_m`): a
  // (goal, state) pair whose learnt flow points elsewhere is less likely by
  // exp(kappa (cos angle - 1)); a pair with no learnt flow counts as
  // `unlearnt_cos`. kappa 0: positions alone, as in the paper.
  // 4 suits a learnt flow that is the walkers' heading in the state: better
  // goal and 5 s predictions in bench/motion_eval (with the way to the next
  // state as the flow, 2 is no better than 1).
  double direction_kappa = 4.0;
  double unlearnt_cos = 0.5;
  std::size_t direction_steps = 2;
  double direction_min_m = 0.2;
  // Each observation's likelihood is raised to this power (tempering):
  // successive observations are far from independent given the state, so
  // the full product makes the belief over goals overconfident. 0.5 rather
  // than 1: better goal and position predictions in bench/motion_eval.
  double likelihood_power = 0.5;
  // Each transition's probability is raised to this power (the row
  // normalised again), for the same reason: a walker keeps to its lane, so
  // one learnt walker's successive steps are not independent evidence, and
  // a goal few walkers were learnt for, its rows peaked on their states,
  // outweighed a frequent one that an object followed as well. 0.5 rather
  // than 1: better goal and position predictions in bench/motion_eval (0.3
  // and 0.7 are worse at 5 s).
  double transition_power = 0.5;
  // An object whose first observation is near a goal came from there
  // (MotionModel::originOf) and steps by the transitions of the walkers who
  // made the same journey, with this many steps' worth of the goal's own
  // (MotionModel::journeyRow; in bench/motion_eval 0.5-2 score alike, 0 and
  // 10 worse).
  // Negative: origins are not used.
  double journey_backoff = 1.0;
};

// Where one tracked object is in the growing HMM and where it is going: the
// belief over (goal, state) given its observations so far (one per model
// step, docs/design.md, Growing HMM), updated one observation at a time.
class MotionFilter {
 public:
  struct Hypothesis {
    std::uint32_t goal, state;  // indices into the model
    double p;
  };
  MotionFilter(std::shared_ptr<const MotionModel> model, MotionFilterConfig config = {});

  void observe(const Vec2& z);
  // The same observations again on a newer model (indices change with it).
  void rebase(std::shared_ptr<const MotionModel> model);

  // The belief, heaviest first; sums to 1 (empty before an observation or
  // on an empty model).
  const std::vector<Hypothesis>& hypotheses() const { return hypotheses_; }
  std::vector<double> goalProbabilities() const;  // per goal index
  const std::vector<Vec2>& observations() const { return observations_; }
  const MotionModel& model() const { return *model_; }
  const std::shared_ptr<const MotionModel>& sharedModel() const { return model_; }
  // The goal (a model index) the object came from, or MotionModel::kNone.
  std::uint32_t origin() const { return origin_; }

 private:
  void start(const Vec2& z, const std::vector<double>* goal_weights);
  void restart(const Vec2& z);  // from z, with the current goal marginal
  void stepExact(const Vec2& z);
  void stepParticles(const Vec2& z);
  void summariseParticles();
  void sortHypotheses();
  // Row `state` of `goal`'s transitions for this object (its journey's).
  std::span<const double> transitions(std::uint32_t goal, std::uint32_t state);
  // The observed direction of motion, or zero when it is not known.
  Vec2 direction() const;
  double agreement(std::uint32_t goal, std::uint32_t state, const Vec2& direction) const;
  double likelihood(std::uint32_t goal, std::uint32_t state, const Vec2& z, const Vec2& direction) const;

  std::shared_ptr<const MotionModel> model_;
  MotionFilterConfig config_;
  std::mt19937_64 rng_;
  std::vector<Vec2> observations_;
  std::optional<Vec2> first_;  // the first observation ever (the history forgets it)
  std::uint32_t origin_ = MotionModel::kNone;
  std::vector<Hypothesis> hypotheses_;
  struct Particle {
    std::uint32_t goal, state;
  };
  std::vector<Particle> particles_;
  std::vector<double> row_;  // transitions()'s
};

}  // namespace avp::parking
