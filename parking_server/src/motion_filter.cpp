#include "avp/parking/motion_filter.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "sparse_accumulator.hpp"

namespace avp::parking {

namespace {
thread_local SparseAccumulator accumulator;
}  // namespace

MotionFilter::MotionFilter(std::shared_ptr<const MotionModel> model, MotionFilterConfig config)
    : model_(std::move(model)), config_(config), rng_(config.seed) {}

void MotionFilter::sortHypotheses() {
  std::sort(hypotheses_.begin(), hypotheses_.end(), [](const Hypothesis& a, const Hypothesis& b) {
    return a.p != b.p ? a.p > b.p : (a.goal != b.goal ? a.goal < b.goal : a.state < b.state);
  });
}

void MotionFilter::start(const Vec2& z, const std::vector<double>* goal_weights) {
  const MotionModel& m = *model_;
  hypotheses_.clear();
  std::vector<std::uint32_t> near;
  m.statesNear(z, config_.start_radius, near);
  std::vector<double> e(near.size());
  double e_total = 0.0;
  for (std::size_t k = 0; k < near.size(); ++k) e_total += e[k] = m.emission(near[k], z);
  if (!(e_total > 0.0)) {
    std::fill(e.begin(), e.end(), 1.0);
    e_total = static_cast<double>(e.size());
  }
  const std::vector<double>& goals = goal_weights != nullptr ? *goal_weights : m.goal_prior;
  if (config_.method == MotionFilterConfig::Method::kExact) {
    for (std::uint32_t g = 0; g < m.goals(); ++g) {
      for (std::size_t k = 0; k < near.size(); ++k) {
        const double p = goals[g] * e[k] / e_total;
        if (p > 0.0) hypotheses_.push_back({g, near[k], p});
      }
    }
    double total = 0.0;
    for (const Hypothesis& h : hypotheses_) total += h.p;
    for (Hypothesis& h : hypotheses_) h.p /= total;
    sortHypotheses();
    return;
  }
  std::discrete_distribution<std::uint32_t> goal(goals.begin(), goals.end());
  std::discrete_distribution<std::size_t> state(e.begin(), e.end());
  particles_.resize(static_cast<std::size_t>(config_.particles));
  for (Particle& p : particles_) p = {goal(rng_), near[state(rng_)]};
  summariseParticles();
}

void MotionFilter::observe(const Vec2& z) {
  if (!first_) first_ = z;
  if (observations_.size() >= config_.history) observations_.erase(observations_.begin());
  observations_.push_back(z);
  if (model_ == nullptr || model_->empty()) return;
  if (hypotheses_.empty()) {
    origin_ = config_.journey_backoff >= 0.0 ? model_->originOf(*first_) : MotionModel::kNone;
    start(z, nullptr);
  } else if (config_.method == MotionFilterConfig::Method::kExact) {
    stepExact(z);
  } else {
    stepParticles(z);
  }
}

std::span<const double> MotionFilter::transitions(std::uint32_t goal, std::uint32_t state) {
  if (origin_ == MotionModel::kNone && config_.transition_power == 1.0) return model_->row(goal, state);
  model_->journeyRow(origin_, goal, state, config_.journey_backoff, row_);  // the goal's row where no journey
  if (config_.transition_power == 1.0) return row_;
  double total = 0.0;
  for (double& p : row_) {
    total += p = config_.transition_power == 0.5 ? std::sqrt(p) : std::pow(p, config_.transition_power);
  }
  for (double& p : row_) p /= total;
  return row_;
}

void MotionFilter::rebase(std::shared_ptr<const MotionModel> model) {
  model_ = std::move(model);
  origin_ = MotionModel::kNone;
  hypotheses_.clear();
  particles_.clear();
  const std::vector<Vec2> seen = std::move(observations_);
  observations_.clear();
  for (const Vec2& z : seen) observe(z);
}

std::vector<double> MotionFilter::goalProbabilities() const {
  std::vector<double> out(model_ ? model_->goals() : 0, 0.0);
  for (const Hypothesis& h : hypotheses_) out[h.goal] += h.p;
  return out;
}

Vec2 MotionFilter::direction() const {
  if (config_.direction_kappa <= 0.0 || observations_.size() <= config_.direction_steps) return Vec2::Zero();
  const Vec2 moved = observations_.back() - observations_[observations_.size() - 1 - config_.direction_steps];
  return moved.norm() >= config_.direction_min_m ? Vec2(moved.normalized()) : Vec2::Zero();
}

double MotionFilter::agreement(std::uint32_t goal, std::uint32_t state, const Vec2& direction) const {
  if (direction.squaredNorm() == 0.0) return 1.0;
  // The goal's walkers' heading there, not its journey's: the few walkers
  // of a journey make it too sharp (a higher 5 s ADE in bench/motion_eval).
  const Vec2& flow = model_->flow[goal * model_->states() + state];
  const double c = flow.squaredNorm() > 0.0 ? flow.dot(direction) : config_.unlearnt_cos;
  return std::exp(config_.direction_kappa * (c - 1.0));
}

double MotionFilter::likelihood(std::uint32_t goal, std::uint32_t state, const Vec2& z, const Vec2& direction) const {
  const double l = model_->emission(state, z) * agreement(goal, state, direction);
  if (config_.likelihood_power == 1.0) return l;
  if (config_.likelihood_power == 0.5) return std::sqrt(l);  // the default: pow would be a fifth of a filter's time
  return std::pow(l, config_.likelihood_power);
}

void MotionFilter::restart(const Vec2& z) {
  // Nothing the model knows explains z (a jump, a new place): start again
  // from here, keeping what was known of the goal.
  const std::vector<double> goals = goalProbabilities();
  start(z, &goals);
}

void MotionFilter::stepExact(const Vec2& z) {
  const MotionModel& m = *model_;
  const std::size_t S = m.states();
  SparseAccumulator& acc = accumulator;
  acc.reset(m.goals() * S);
  for (const Hypothesis& h : hypotheses_) {
    const auto next = m.successors(h.state);
    const auto p = transitions(h.goal, h.state);
    for (std::size_t k = 0; k < next.size(); ++k) {
      acc.add(static_cast<std::uint32_t>(h.goal * S + next[k]), h.p * p[k]);
    }
  }
  std::vector<Hypothesis> before;
  before.swap(hypotheses_);
  double total = 0.0;
  const Vec2 heading = direction();
  for (std::uint32_t key : acc.touched) {
    const std::uint32_t g = static_cast<std::uint32_t>(key / S), s = static_cast<std::uint32_t>(key % S);
    const double p = acc.mass[key] * likelihood(g, s, z, heading);
    acc.mass[key] = 0.0;
    if (p > 0.0) {
      hypotheses_.push_back({g, s, p});
      total += p;
    }
  }
  if (!(total > 0.0)) {
    hypotheses_.swap(before);
    restart(z);
    return;
  }
  const double floor = config_.prune * total;
  std::erase_if(hypotheses_, [&](const Hypothesis& h) { return h.p < floor; });
  double kept = 0.0;
  for (const Hypothesis& h : hypotheses_) kept += h.p;
  for (Hypothesis& h : hypotheses_) h.p /= kept;
  sortHypotheses();
}

void MotionFilter::stepParticles(const Vec2& z) {
  const MotionModel& m = *model_;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> w(particles_.size());
  double total = 0.0;
  const Vec2 heading = direction();
  // Most particles share their (goal, state) with others: each row once.
  std::unordered_map<std::uint32_t, std::size_t> row_at;
  std::vector<double> rows;
  for (std::size_t n = 0; n < particles_.size(); ++n) {
    Particle& q = particles_[n];
    const auto next = m.successors(q.state);
    const auto [at, fresh] = row_at.try_emplace(static_cast<std::uint32_t>(q.goal * m.states() + q.state), rows.size());
    if (fresh) {
      const auto row = transitions(q.goal, q.state);
      rows.insert(rows.end(), row.begin(), row.end());
    }
    const double* p = rows.data() + at->second;
    double r = u(rng_);
    std::size_t k = 0;
    while (k + 1 < next.size() && r >= p[k]) r -= p[k++];
    q.state = next[k];
    total += w[n] = likelihood(q.goal, q.state, z, heading);
  }
  if (!(total > 0.0)) {
    restart(z);
    return;
  }
  // Systematic resampling: one uniform draw, N evenly spaced pointers.
  std::vector<Particle> resampled;
  resampled.reserve(particles_.size());
  const double spacing = total / static_cast<double>(particles_.size());
  double pointer = u(rng_) * spacing, cumulative = w[0];
  std::size_t n = 0;
  for (std::size_t k = 0; k < particles_.size(); ++k) {
    while (cumulative < pointer && n + 1 < particles_.size()) cumulative += w[++n];
    resampled.push_back(particles_[n]);
    pointer += spacing;
  }
  particles_.swap(resampled);
  summariseParticles();
}

void MotionFilter::summariseParticles() {
  const MotionModel& m = *model_;
  const std::size_t S = m.states();
  SparseAccumulator& acc = accumulator;
  acc.reset(m.goals() * S);
  const double share = 1.0 / static_cast<double>(particles_.size());
  for (const Particle& q : particles_) acc.add(static_cast<std::uint32_t>(q.goal * S + q.state), share);
  hypotheses_.clear();
  for (std::uint32_t key : acc.touched) {
    hypotheses_.push_back({static_cast<std::uint32_t>(key / S), static_cast<std::uint32_t>(key % S), acc.mass[key]});
    acc.mass[key] = 0.0;
  }
  sortHypotheses();
}

}  // namespace avp::parking
