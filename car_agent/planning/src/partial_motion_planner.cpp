#include "avp/car/partial_motion_planner.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <mutex>

#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/control/DirectedControlSampler.h>
#include <ompl/control/PathControl.h>
#include <ompl/control/SpaceInformation.h>
#include <ompl/control/planners/rrt/RRT.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

namespace avp::car {

namespace ob = ompl::base;
namespace oc = ompl::control;

namespace {

using Clock = std::chrono::steady_clock;

// The state (x, y, theta) x (v, xi) x (t), and back.
void toOmpl(const VehicleState& s, double t, ob::State* out) {
  auto* c = out->as<ob::CompoundState>();
  auto* se2 = c->as<ob::SE2StateSpace::StateType>(0);
  se2->setXY(s.x, s.y);
  se2->setYaw(std::remainder(s.heading, 2.0 * M_PI));
  auto* vx = c->as<ob::RealVectorStateSpace::StateType>(1);
  vx->values[0] = s.speed;
  vx->values[1] = s.steering;
  c->as<ob::RealVectorStateSpace::StateType>(2)->values[0] = t;
}

VehicleState fromOmpl(const ob::State* in, double* t = nullptr) {
  const auto* c = in->as<ob::CompoundState>();
  const auto* se2 = c->as<ob::SE2StateSpace::StateType>(0);
  const auto* vx = c->as<ob::RealVectorStateSpace::StateType>(1);
  if (t) *t = c->as<ob::RealVectorStateSpace::StateType>(2)->values[0];
  return {se2->getX(), se2->getY(), se2->getYaw(), vx->values[0], vx->values[1]};
}

// b - a wrapped to [-pi, pi] (std::remainder: exact, where normalizeAngle's
// fmod and shifts round; the planner's outcomes depend on every last bit).
double headingGap(double a, double b) { return std::remainder(a - b, 2.0 * M_PI); }

// |a - b| on the circle, for angles within [-pi, pi].
double angleGap(double a, double b) {
  const double d = std::abs(a - b);
  return d > M_PI ? 2.0 * M_PI - d : d;
}

// The compound space with its metric written out: the planner's nearest
// neighbour queries spend most of their time here, and the generic compound
// distance goes through a virtual call per component. The sum of a
// Euclidean distance, an angle gap and a weighted Euclidean distance is a
// metric, as GNAT requires; time weighs nothing.
class CarStateSpace : public ob::CompoundStateSpace {
 public:
  double distance(const ob::State* a, const ob::State* b) const override {
    const auto* ca = a->as<ob::CompoundState>();
    const auto* cb = b->as<ob::CompoundState>();
    const auto* pa = ca->as<ob::SE2StateSpace::StateType>(0);
    const auto* pb = cb->as<ob::SE2StateSpace::StateType>(0);
    const auto* va = ca->as<ob::RealVectorStateSpace::StateType>(1);
    const auto* vb = cb->as<ob::RealVectorStateSpace::StateType>(1);
    return std::hypot(pa->getX() - pb->getX(), pa->getY() - pb->getY()) + 0.5 * angleGap(pa->getYaw(), pb->getYaw()) +
           0.2 * std::hypot(va->values[0] - vb->values[0], va->values[1] - vb->values[1]);
  }
};

// Where the model takes the car under a constant control, for propagation
// by OMPL when it interpolates paths.
class CarPropagator : public oc::StatePropagator {
 public:
  CarPropagator(const oc::SpaceInformationPtr& si, const VehicleModel& model, double step)
      : oc::StatePropagator(si), model_(model), step_(step) {}
  void propagate(const ob::State* state, const oc::Control* control, double duration, ob::State* result) const override {
    double t = 0.0;
    const VehicleState s = fromOmpl(state, &t);
    const auto* u = control->as<oc::RealVectorControlSpace::ControlType>();
    // The sampler's own steps, so that what OMPL propagates is what was checked.
    VehicleState end = s;
    const int steps = std::max(1, static_cast<int>(std::ceil(duration / step_ - 1e-9)));
    for (int k = 0; k < steps; ++k) end = model_.stepMidpoint(end, {u->values[0], u->values[1]}, duration / steps);
    toOmpl(end, t + duration, result);
  }

 private:
  const VehicleModel& model_;
  double step_;
};

// The speed one plan allows (m/s, either way), read by whichever sampler
// OMPL holds: its RRT drops the sampler at clear() and allocates another in
// solve(), so a limit set on the sampler itself before a solve would be
// lost (it would go to one already freed).
struct SamplerLimits {
  double speed = 2.0;
  const Polyline* corridor = nullptr;  // the goal's, when it has one
  double corridor_half_width = 0.0;
  // Off in the search out of an ICS (see EscapeGoal): there the tree grows
  // through states the conservative check condemns, and only its end must
  // be free.
  bool ics_free_nodes = true;
};

struct SamplerStats {
  long nodes = 0;
  long attempts = 0;
  long ics_checks = 0;
  double ics_us = 0.0;
};

// The directed control sampler (docs/design.md, Partial Motion Planning):
// the nine constant controls, sorted by how close one edge of each ends to
// the target, checked lazily, the first valid one kept.
class NineControlSampler : public oc::DirectedControlSampler {
 public:
  NineControlSampler(const oc::SpaceInformation* si, const VehicleModel& model, const FutureModel& future,
                     const IcsChecker& ics, const PmpConfig& config, SamplerStats& stats, const SamplerLimits& limits)
      : oc::DirectedControlSampler(si),
        model_(model),
        future_(future),
        ics_(ics),
        config_(config),
        stats_(stats),
        limits_(limits) {
    const VehicleParams& p = model.params();
    int i = 0;
    for (double a : {p.max_acceleration, 0.0, -p.max_deceleration}) {
      for (double g : {0.0, p.max_steering_rate, -p.max_steering_rate}) controls_[i++] = {a, g};
    }
  }

  unsigned int sampleTo(oc::Control* control, const ob::State* source, ob::State* dest) override {
    return sampleTo(control, nullptr, source, dest);
  }

  unsigned int sampleTo(oc::Control* control, const oc::Control* /*previous*/, const ob::State* source,
                        ob::State* dest) override {
    ++stats_.attempts;
    double t0 = 0.0;
    const VehicleState s0 = fromOmpl(source, &t0);
    const VehicleState target = fromOmpl(dest);
    const double t_end = t0 + config_.edge_s;
    if (t_end > ics_.horizonEnd()) return 0;
    // Where each control ends, coarsely, and how close that is to the target.
    std::array<std::pair<double, int>, 9> order;
    for (int i = 0; i < 9; ++i) {
      const VehicleState e = model_.stepMidpoint(s0, controls_[i], config_.edge_s);  // roughly: for the order only
      const double heading = angleGap(std::remainder(e.heading, 2.0 * M_PI), target.heading);
      order[i] = {std::hypot(e.x - target.x, e.y - target.y) + 0.5 * heading + 0.2 * std::abs(e.speed - target.speed),
                  i};
    }
    std::sort(order.begin(), order.end());
    const VehicleParams& p = model_.params();
    const int steps = std::max(1, static_cast<int>(std::lround(config_.edge_s / config_.check_step_s)));
    const double h = config_.edge_s / steps;
    double start_off = -1.0;  // the start's distance from the corridor, once needed
    for (const auto& [distance, i] : order) {
      VehicleState s = s0;
      bool valid = true;
      for (int k = 1; k <= steps && valid; ++k) {
        s = model_.stepMidpoint(s, controls_[i], h);
        // Above the planner's speed only while slowing down to it.
        // Likewise in reverse.
        valid = (s.speed <= limits_.speed + 1e-9 || s.speed < s0.speed) &&
                (s.speed >= -limits_.speed - 1e-9 || s.speed > s0.speed) && s.speed >= -p.max_reverse_speed - 1e-9 &&
                !future_.collides(s.pose(), t0 + k * h, s.speed);
      }
      if (!valid || t_end + model_.brakingTime(s.speed) > ics_.horizonEnd()) continue;
      if (limits_.corridor != nullptr) {
        const double off = limits_.corridor->project(s.pose().translation()).distance;
        if (off > limits_.corridor_half_width) {
          if (start_off < 0.0) start_off = limits_.corridor->project(s0.pose().translation()).distance;
          if (off > start_off) continue;
        }
      }
      // The end must be ICS-free (off only for the baseline of evaluations).
      if (config_.ics_check && limits_.ics_free_nodes) {
        const auto start = Clock::now();
        const bool ics = ics_.isIcs(s, t_end);
        stats_.ics_us += std::chrono::duration<double, std::micro>(Clock::now() - start).count();
        ++stats_.ics_checks;
        if (ics) continue;
      }
      auto* u = control->as<oc::RealVectorControlSpace::ControlType>();
      u->values[0] = controls_[i].acceleration;
      u->values[1] = controls_[i].steering_rate;
      toOmpl(s, t_end, dest);
      ++stats_.nodes;
      return 1;
    }
    return 0;
  }

 private:
  const VehicleModel& model_;
  const FutureModel& future_;
  const IcsChecker& ics_;
  const PmpConfig& config_;
  SamplerStats& stats_;
  std::array<VehicleControl, 9> controls_;
  const SamplerLimits& limits_;
};

class LocalGoal : public ob::GoalSampleableRegion {
 public:
  LocalGoal(const ob::SpaceInformationPtr& si, const PlanGoal& goal, double t_mid, double cruise)
      : ob::GoalSampleableRegion(si), goal_(goal), t_mid_(t_mid), cruise_(cruise) {
    setThreshold(goal.tolerance_m);
  }
  double distanceGoal(const ob::State* st) const override { return goalDistance(goal_, fromOmpl(st).pose()); }
  bool isSatisfied(const ob::State* st, double* distance) const override {
    const Pose2 pose = fromOmpl(st).pose();
    if (distance) *distance = goalDistance(goal_, pose);
    return satisfied(pose);
  }
  bool isSatisfied(const ob::State* st) const override { return satisfied(fromOmpl(st).pose()); }
  void sampleGoal(ob::State* st) const override {
    toOmpl({goal_.pose.x(), goal_.pose.y(), goal_.pose.heading(), goal_.heading_matters ? 0.0 : cruise_, 0.0}, t_mid_,
           st);
  }
  unsigned int maxSampleCount() const override { return 1; }

 private:
  bool satisfied(const Pose2& pose) const { return goalSatisfied(goal_, pose); }
  PlanGoal goal_;
  double t_mid_;
  double cruise_;
};

// The goal of the search out of a state the check condemns: any state from
// which a braking trajectory is free. The check only knows braking, so a car
// standing where something will come (a car swinging into its lane beyond
// the last cycle's horizon) is condemned, and so is every state a few edges
// of reversing or swerving take it through on its way out; a tree of
// ICS-free nodes cannot grow from there. This one grows through them, on
// collision-free edges, and a plan is only the path to a free state: the car
// then again has a way out at the end of what it commits to.
class EscapeGoal : public ob::Goal {
 public:
  EscapeGoal(const ob::SpaceInformationPtr& si, const IcsChecker& ics, SamplerStats& stats)
      : ob::Goal(si), ics_(ics), stats_(stats) {}
  bool isSatisfied(const ob::State* st) const override {
    double t = 0.0;
    const VehicleState s = fromOmpl(st, &t);
    const auto start = Clock::now();
    const bool free = !ics_.isIcs(s, t);
    stats_.ics_us += std::chrono::duration<double, std::micro>(Clock::now() - start).count();
    ++stats_.ics_checks;
    return free;
  }

 private:
  const IcsChecker& ics_;
  SamplerStats& stats_;
};

// Every search draws from streams seeded by the configuration's seed and
// the plan's time, not from OMPL's process-wide stream: the same inputs give
// the same tree, whatever ran before in the process (pinned by
// Pmp.TheSameInputsGiveTheSamePlanWhateverRanBefore), and each cycle draws
// other samples than the last (one seed for every cycle repeats one tree's
// blind spots cycle after cycle).
std::uint32_t planSeed(std::uint32_t seed, double t0) {
  // splitmix64 of the seed and the time in microseconds.
  std::uint64_t z = (static_cast<std::uint64_t>(seed) << 32) ^ static_cast<std::uint64_t>(std::llround(t0 * 1e6));
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return static_cast<std::uint32_t>(z ^ (z >> 32));
}

class SeededRrt : public oc::RRT {
 public:
  using oc::RRT::RRT;
  void reseed(std::uint32_t seed) { rng_.setLocalSeed(seed); }
};

// Uniform states of the car's space (x, y, theta) x (v, xi) x (t) within
// its bounds, from a stream of its own.
class SeededCarSampler : public ob::StateSampler {
 public:
  SeededCarSampler(const ob::StateSpace* space, std::uint32_t seed) : ob::StateSampler(space) { rng_.setLocalSeed(seed); }
  void sampleUniform(ob::State* state) override {
    const auto* compound = space_->as<ob::CompoundStateSpace>();
    auto* c = state->as<ob::CompoundState>();
    const ob::RealVectorBounds& b2 = compound->getSubspace(0)->as<ob::SE2StateSpace>()->getBounds();
    auto* se2 = c->as<ob::SE2StateSpace::StateType>(0);
    se2->setXY(rng_.uniformReal(b2.low[0], b2.high[0]), rng_.uniformReal(b2.low[1], b2.high[1]));
    se2->setYaw(rng_.uniformReal(-M_PI, M_PI));
    for (unsigned int sub = 1; sub <= 2; ++sub) {
      const ob::RealVectorBounds& b = compound->getSubspace(sub)->as<ob::RealVectorStateSpace>()->getBounds();
      auto* v = c->as<ob::RealVectorStateSpace::StateType>(sub);
      for (std::size_t i = 0; i < b.low.size(); ++i) v->values[i] = rng_.uniformReal(b.low[i], b.high[i]);
    }
  }
  // RRT draws only uniform states; near a state is then anywhere.
  void sampleUniformNear(ob::State* state, const ob::State* /*near*/, double /*distance*/) override { sampleUniform(state); }
  void sampleGaussian(ob::State* state, const ob::State* /*mean*/, double /*stdDev*/) override { sampleUniform(state); }
};

}  // namespace

double goalDistance(const PlanGoal& goal, const Pose2& pose) {
  const double d = (pose.translation() - goal.pose.translation()).norm();
  if (!goal.heading_matters) return d;
  // A metre of position is worth a third of a radian: in a manoeuvre the
  // heading is what is hard to make up for later.
  return d + 3.0 * std::abs(headingGap(pose.heading(), goal.pose.heading()));
}

bool goalSatisfied(const PlanGoal& goal, const Pose2& pose) {
  if ((pose.translation() - goal.pose.translation()).norm() > goal.tolerance_m) return false;
  return !goal.heading_matters || std::abs(headingGap(pose.heading(), goal.pose.heading())) <= goal.tolerance_rad;
}

struct PartialMotionPlanner::Ompl {
  std::shared_ptr<ob::CompoundStateSpace> space;  // a CarStateSpace
  std::shared_ptr<ob::RealVectorBounds> se2_bounds;
  oc::SpaceInformationPtr si;
  std::shared_ptr<SeededRrt> rrt;
  SamplerStats stats;
  SamplerLimits limits;
  long ics_checks_total = 0;
  double ics_us_total = 0.0;
  std::uint32_t plan_seed = 0;  // this search's (planSeed)
};

PartialMotionPlanner::PartialMotionPlanner(const VehicleModel& model, const FutureModel& future, PmpConfig config)
    : model_(model), future_(future), config_(config), ics_(model, future), ompl_(std::make_unique<Ompl>()) {
  static std::once_flag quiet;
  std::call_once(quiet, [] { ompl::msg::setLogLevel(ompl::msg::LOG_ERROR); });
  const VehicleParams& p = model.params();
  auto& o = *ompl_;
  o.space = std::make_shared<CarStateSpace>();
  auto se2 = std::make_shared<ob::SE2StateSpace>();
  ob::RealVectorBounds b2(2);
  b2.setLow(0.0);
  b2.setHigh(1.0);
  se2->setBounds(b2);
  auto vx = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds bv(2);
  bv.setLow(0, -p.max_reverse_speed);
  bv.setHigh(0, p.max_speed);  // the car's bound: it may be a little over the planner's when a cycle starts
  bv.setLow(1, -p.max_steering_angle);
  bv.setHigh(1, p.max_steering_angle);
  vx->setBounds(bv);
  auto time = std::make_shared<ob::RealVectorStateSpace>(1);
  ob::RealVectorBounds bt(1);
  bt.setLow(0.0);
  bt.setHigh(1.0);
  time->setBounds(bt);
  o.space->addSubspace(se2, 1.0);
  o.space->addSubspace(vx, 0.2);
  o.space->addSubspace(time, 0.0);  // time weighs nothing: the tree grows in space
  o.space->setStateSamplerAllocator([ompl = &o](const ob::StateSpace* space) {
    return std::make_shared<SeededCarSampler>(space, ompl->plan_seed);
  });
  auto controls = std::make_shared<oc::RealVectorControlSpace>(o.space, 2);
  ob::RealVectorBounds bc(2);
  bc.setLow(0, -p.max_deceleration);
  bc.setHigh(0, p.max_acceleration);
  bc.setLow(1, -p.max_steering_rate);
  bc.setHigh(1, p.max_steering_rate);
  controls->setBounds(bc);
  o.si = std::make_shared<oc::SpaceInformation>(o.space, controls);
  // Validity is decided edge by edge in the sampler (motion and ICS); OMPL
  // only needs to accept the states the sampler hands it.
  o.si->setStateValidityChecker([](const ob::State*) { return true; });
  o.si->setStatePropagator(std::make_shared<CarPropagator>(o.si, model_, config_.check_step_s));
  o.si->setPropagationStepSize(config_.edge_s);
  o.si->setMinMaxControlDuration(1, 1);
  o.si->setDirectedControlSamplerAllocator([this](const oc::SpaceInformation* si) {
    return std::make_shared<NineControlSampler>(si, model_, future_, ics_, config_, ompl_->stats, ompl_->limits);
  });
  o.si->setup();
  o.rrt = std::make_shared<SeededRrt>(o.si);
  o.rrt->setGoalBias(config_.goal_bias);
  o.rrt->setIntermediateStates(false);
}

PartialMotionPlanner::~PartialMotionPlanner() = default;

double PartialMotionPlanner::icsMicrosMean() const {
  return ompl_->ics_checks_total > 0 ? ompl_->ics_us_total / static_cast<double>(ompl_->ics_checks_total) : 0.0;
}

std::optional<PartialPlan> PartialMotionPlanner::plan(const VehicleState& start, double t0, const PlanGoal& goal) {
  const auto wall_start = Clock::now();
  auto& o = *ompl_;
  ics_.setHorizonEnd(t0 + config_.horizon_s);
  // A start the check condemns: the search is for a way out (EscapeGoal).
  const bool condemned = config_.ics_check && ics_.isIcs(start, t0);

  // The sampling window: around the start, within the map.
  auto* se2 = o.space->getSubspace(0)->as<ob::SE2StateSpace>();
  const Eigen::AlignedBox2d& map = future_.field().bounds();
  ob::RealVectorBounds b2(2);
  for (int a = 0; a < 2; ++a) {
    const double lo = start.pose().translation()[a] - config_.window_m;
    const double hi = start.pose().translation()[a] + config_.window_m;
    b2.setLow(a, std::max(lo, map.min()[a]));
    b2.setHigh(a, std::min(hi, map.max()[a]));
  }
  se2->setBounds(b2);
  auto* time = o.space->getSubspace(2)->as<ob::RealVectorStateSpace>();
  ob::RealVectorBounds bt(1);
  bt.setLow(0, t0);
  bt.setHigh(0, t0 + config_.horizon_s);
  time->setBounds(bt);
  o.space->setup();

  auto pdef = std::make_shared<ob::ProblemDefinition>(o.si);
  ob::ScopedState<> s(o.space);
  VehicleState inside = start;  // within the state space's bounds (rounding of the steering at its stop)
  inside.speed = std::clamp(start.speed, -model_.params().max_reverse_speed, model_.params().max_speed);
  inside.steering = std::clamp(start.steering, -model_.params().max_steering_angle, model_.params().max_steering_angle);
  toOmpl(inside, t0, s.get());
  pdef->addStartState(s);
  if (condemned) {
    pdef->setGoal(std::make_shared<EscapeGoal>(o.si, ics_, o.stats));
  } else {
    pdef->setGoal(std::make_shared<LocalGoal>(o.si, goal, t0 + 0.5 * config_.horizon_s, 0.7 * config_.max_speed));
  }
  o.limits.ics_free_nodes = !condemned;
  o.rrt->clear();  // and its state sampler, allocated afresh (from plan_seed) by the search
  o.plan_seed = planSeed(config_.seed, t0);
  o.rrt->reseed(o.plan_seed ^ 0x5bd1e995U);
  o.rrt->setProblemDefinition(pdef);
  o.rrt->setup();
  o.limits.speed = std::min(config_.max_speed, goal.max_speed);
  const bool corridor = goal.corridor.size() >= 2 && goal.corridor_half_width_m > 0.0;
  o.limits.corridor = corridor ? &goal.corridor : nullptr;
  o.limits.corridor_half_width = goal.corridor_half_width_m;

  o.stats = {};
  const long max_nodes = condemned ? config_.escape_node_factor * config_.max_nodes : config_.max_nodes;
  const double max_wall = config_.max_wall_s;
  ob::PlannerTerminationCondition ptc([&] {
    if (max_nodes > 0 && (o.stats.nodes >= max_nodes || o.stats.attempts >= config_.max_attempts_per_node * max_nodes)) {
      return true;
    }
    if (max_wall > 0.0 && std::chrono::duration<double>(Clock::now() - wall_start).count() >= max_wall) return true;
    return max_nodes <= 0 && max_wall <= 0.0;
  });
  o.rrt->solve(ptc);
  o.limits.corridor = nullptr;  // the goal it points to is the caller's
  o.limits.ics_free_nodes = true;
  o.ics_checks_total += o.stats.ics_checks;
  o.ics_us_total += o.stats.ics_us;

  PartialPlan out;
  out.nodes = o.stats.nodes;
  out.attempts = o.stats.attempts;
  out.out_of_ics = condemned;
  if (condemned && !pdef->hasExactSolution()) return std::nullopt;  // no way out found: only braking is left
  // The partial motion: the edges of the path to the node closest to the goal.
  Trajectory partial;
  VehicleState end = start;
  double t_end = t0;
  if (pdef->hasSolution()) {
    const auto& path = *pdef->getSolutionPath()->as<oc::PathControl>();
    const int steps = std::max(1, static_cast<int>(std::lround(config_.edge_s / config_.check_step_s)));
    const double h = config_.edge_s / steps;
    VehicleState st = start;
    double t = t0;
    for (std::size_t e = 0; e < path.getControlCount(); ++e) {
      const auto* u = path.getControl(e)->as<oc::RealVectorControlSpace::ControlType>();
      const VehicleControl c{u->values[0], u->values[1]};
      for (int k = 0; k < steps; ++k) {
        partial.push_back({t, st, c});
        st = model_.stepMidpoint(st, c, h);  // as the sampler did: the states it checked
        t += h;
      }
    }
    end = st;
    t_end = t;
  }
  auto escape = ics_.escape(end, t_end);
  if (!escape && config_.ics_check) return std::nullopt;  // cannot happen: the end was ICS-checked
  if (!escape) escape = ics_.brakeStraight(end, t_end);
  out.trajectory = std::move(partial);
  out.partial_end = t_end;
  out.trajectory.insert(out.trajectory.end(), escape->begin(), escape->end());
  out.goal_distance = goalDistance(goal, end.pose());
  out.reached = !condemned && pdef->hasExactSolution();
  out.wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  return out;
}

}  // namespace avp::car
