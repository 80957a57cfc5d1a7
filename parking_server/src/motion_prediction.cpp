#include "avp/parking/motion_prediction.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "avp/geometry/polyline.hpp"
#include "sparse_accumulator.hpp"

namespace avp::parking {

double recentSpeed(std::span<const Vec2> z, const MotionPredictionConfig& config) {
  const std::size_t n = z.size();
  if (n < 2) return 0.0;
  const std::size_t chord = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(1.0 / config.step_s)));
  if (n <= chord) return (z[n - 1] - z[0]).norm() / (config.step_s * static_cast<double>(n - 1));
  const std::size_t window = std::max(chord, static_cast<std::size_t>(std::lround(config.speed_window_s / config.step_s)));
  const double span = config.step_s * static_cast<double>(chord);
  const bool walking = (z[n - 1] - z[n - 1 - chord]).norm() / span >= config.walking_speed_mps;
  double sum = 0.0;
  int count = 0;
  for (std::size_t t = n - 1; t >= chord && t + window >= n - 1 + chord; --t) {
    const double v = (z[t] - z[t - chord]).norm() / span;
    if (walking && v < config.walking_speed_mps) continue;  // where it stood, or set off
    sum += v;
    ++count;
  }
  return sum / static_cast<double>(count);
}

namespace {

thread_local SparseAccumulator accumulator;

// A route from the object, and whether it goes on straight past its end.
struct Route {
  Polyline line;
  bool open_end = false;
  Vec2 heading = Vec2::Zero();
  Vec2 first_metre = Vec2::Zero();  // where the route is 1 m on, before smoothing, from its start

  Vec2 at(double distance) const {
    if (!open_end || distance <= line.length()) return line.pointAt(distance);
    return line.points().back() + (distance - line.length()) * heading;
  }
};

// The chain of centroids zigzags across an aisle (the GWR covers its width,
// not one line): resampled every `smoothing_spacing_m` and smoothed along
// its length, it is the walkers' path rather than its nodes.
std::vector<Vec2> smooth(const Polyline& raw, const MotionPredictionConfig& config) {
  if (raw.size() < 3 || config.smoothing_m <= 0.0) return raw.points();
  std::vector<Vec2> even;
  for (double s = 0.0; s <= raw.length(); s += config.smoothing_spacing_m) even.push_back(raw.pointAt(s));
  if ((even.back() - raw.points().back()).norm() > 1e-9) even.push_back(raw.points().back());
  // Repeated 3-point averages with the start held (the far end, beyond what
  // is predicted, is free): a binomial kernel of standard deviation
  // smoothing_m that keeps the route's start where the object is.
  const double h = config.smoothing_spacing_m;
  const int passes = static_cast<int>(std::lround(config.smoothing_m * config.smoothing_m / (2.0 / 3.0 * h * h)));
  std::vector<Vec2> next = even;
  for (int pass = 0; pass < passes; ++pass) {
    for (std::size_t k = 1; k + 1 < even.size(); ++k) next[k] = (even[k - 1] + even[k] + even[k + 1]) / 3.0;
    next.back() = (even[even.size() - 2] + 2.0 * even.back()) / 3.0;
    even.swap(next);
  }
  return even;
}

// The learnt onward path of the hypothesis (goal, state), from the object:
// the walkers bound for that goal who were in that state went on so, each
// measured from where it crossed the state's centroid, so the object's own
// crossing, `a` behind or ahead of it along its motion, is where the path
// starts; the walkers' lanes and curves come with it, where a chain of
// states forgets them. None where too few were seen there, or the object
// stands (no way to tell where it crosses).
std::optional<Route> onwardRoute(const MotionModel& m, const MotionFilter::Hypothesis& h, std::uint32_t origin,
                                 const Vec2& z, const Vec2& direction) {
  if (direction.squaredNorm() == 0.0) return std::nullopt;
  // The walkers who made the object's journey, where enough of them were
  // seen in the state; else all those bound for its goal.
  const OnwardPathTable* table = m.onwardPathsFor(origin, h.goal, h.state);
  const auto path = table != nullptr ? table->of(m.state_ids[h.state]) : std::span<const Vec2>{};
  if (path.empty()) return std::nullopt;
  const double a = std::clamp((z - m.centroid[h.state]).dot(direction), -2.0, 2.0);
  const Vec2 base = z - a * direction;
  std::vector<Vec2> points{z};
  for (std::size_t k = 0; k < path.size(); ++k) {
    if (table->step * static_cast<double>(k + 1) > a) points.push_back(base + path[k]);
  }
  Route r{Polyline(std::move(points))};
  r.first_metre = r.line.pointAt(1.0) - z;
  if (table->goesOn(m.state_ids[h.state])) {  // else it ends where they stopped
    const auto& p = r.line.points();
    r.open_end = true;
    r.heading = p.size() >= 2 ? Vec2((p.back() - p[p.size() - 2]).normalized()) : direction;
  }
  return r;
}

// Where there is no onward path (a model saved before they were learnt, a
// state too young): where walkers bound for the hypothesis' goal went on
// from its state as the chain of transitions has it: the
// mean position of where they were after 1, 2, 3 ... moves, the learnt
// onward shares propagated from the state (self-loops left out: the model
// says where, not when), moved onto the object (its offset from the state's
// centroid is carried along). Where the walkers split (round both sides of
// a pillar, across a wide aisle) the mean keeps to the middle, where the
// chain of strongest successors would take one branch and zigzag from one
// side to the other with it. The route ends where fewer than kMinOnward of
// the walkers went on.
Route chainRoute(const MotionModel& m, const MotionFilter::Hypothesis& h, const Vec2& z, const Vec2& direction,
                 double needed, const MotionPredictionConfig& config) {
  constexpr double kMinOnward = 0.05;
  constexpr double kNegligible = 1e-4;  // of the mass: a state this light is dropped
  constexpr int kMaxMoves = 128;
  SparseAccumulator& acc = accumulator;
  std::vector<Vec2> points{z};
  const Vec2 offset = z - m.centroid[h.state];
  std::vector<std::pair<std::uint32_t, double>> mass{{h.state, 1.0}};
  double length = 0.0;
  bool ended = false;
  for (int move = 0; move < kMaxMoves && length < needed; ++move) {
    acc.reset(m.states());
    for (const auto& [i, p] : mass) {
      const auto next = m.successors(i);
      const auto share = m.onwardRow(h.goal, i);
      for (std::size_t k = 1; k < next.size(); ++k) {
        if (share[k] > 0.0) acc.add(next[k], p * share[k]);
      }
    }
    double onward = 0.0;
    for (std::uint32_t j : acc.touched) onward += acc.mass[j];
    if (onward < kMinOnward) {
      ended = true;
      break;
    }
    mass.clear();
    Vec2 mean = Vec2::Zero();
    double kept = 0.0;
    for (std::uint32_t j : acc.touched) {
      const double p = acc.mass[j];
      acc.mass[j] = 0.0;
      if (p < kNegligible * onward) continue;
      mass.emplace_back(j, p);
      mean += p * m.centroid[j];
      kept += p;
    }
    for (auto& e : mass) e.second /= kept;
    points.push_back(mean / kept + offset);
    length += (points.back() - points[points.size() - 2]).norm();
  }
  for (std::uint32_t j : acc.touched) acc.mass[j] = 0.0;
  const Polyline raw(std::move(points));
  Route r{Polyline(smooth(raw, config))};
  r.first_metre = raw.pointAt(1.0) - z;
  const auto& smoothed = r.line.points();
  // Where the walkers stopped, at the goal: the object stops there too.
  // (Going on straight instead scores better in bench/motion_eval, whose
  // walks pass through other walkers' goals and are scored only while they
  // walk on. But a walker who stops at its goal, a car door or the pick-up
  // zone, would be predicted walking on for seconds after, and the cars take
  // the car park's predictions over what their own laser makes of a tracked
  // walker.)
  if (ended && (smoothed.back() - m.goal_centre[h.goal]).norm() <= config.goal_reach_m) return r;
  // Not at its goal and nothing learnt beyond: straight on.
  r.open_end = true;
  r.heading = smoothed.size() >= 2 ? Vec2((smoothed.back() - smoothed[smoothed.size() - 2]).normalized()) : direction;
  return r;
}

// How well the model knows where the object is: 1 within one sigma of the
// nearest state, falling off as a Gaussian beyond.
double familiarity(const MotionModel& m, const Vec2& p) {
  std::vector<std::uint32_t> near;
  m.statesNear(p, 3.0, near);
  double d = std::numeric_limits<double>::infinity(), sigma = 1.0;
  for (std::uint32_t i : near) {
    if (const double e = (m.centroid[i] - p).norm(); e < d) {
      d = e;
      sigma = m.sigma[i];
    }
  }
  return std::exp(-0.5 * std::pow(std::max(0.0, d - sigma) / sigma, 2));
}

}  // namespace

std::vector<PredictedPoint> predictMotion(const MotionFilter& filter, const MotionPredictionConfig& config) {
  std::vector<PredictedPoint> out;
  const auto& z = filter.observations();
  if (z.empty()) return out;
  const double speed = recentSpeed(z, config);
  const std::size_t chord = std::min<std::size_t>(z.size() - 1, static_cast<std::size_t>(std::lround(1.0 / config.step_s)));
  const Vec2 moved = z.back() - z[z.size() - 1 - chord];
  const Vec2 direction = moved.norm() > 1e-9 ? Vec2(moved.normalized()) : Vec2::Zero();
  const double horizon = config.step_s * config.steps;
  // The mean of the last few observations is where the object was
  // (n - 1) / 2 steps ago; moved on by the speed since, it is where the
  // object is, with less of the sensor's noise than the last observation.
  Vec2 here = z.back();
  const auto n = static_cast<std::size_t>(std::max(1, config.position_average));
  if (n > 1 && z.size() >= n) {
    Vec2 sum = Vec2::Zero();
    for (std::size_t k = 0; k < n; ++k) sum += z[z.size() - 1 - k];
    here = sum / static_cast<double>(n) + 0.5 * static_cast<double>(n - 1) * config.step_s * speed * direction;
  }
  std::vector<std::pair<double, Route>> routes;  // (weight, route)
  const MotionModel* m = filter.hypotheses().empty() ? nullptr : &filter.model();
  const double known = m != nullptr ? familiarity(*m, here) : 0.0;
  double taken = 0.0, model_weight = 0.0;
  for (const MotionFilter::Hypothesis& h : filter.hypotheses()) {
    if (taken >= config.mass || routes.size() >= config.max_hypotheses) break;
    auto learnt = onwardRoute(*m, h, filter.origin(), here, direction);
    Route r = learnt ? std::move(*learnt)
                     : chainRoute(*m, h, here, direction, speed * horizon + 1.0 + 3.0 * config.smoothing_m, config);
    double agree = 1.0;
    if (speed > 0.2 && direction.squaredNorm() > 0.0) {
      const Vec2 ahead = r.first_metre;
      if (ahead.norm() > 0.1) agree = std::exp(config.direction_kappa * (ahead.normalized().dot(direction) - 1.0));
    }
    taken += h.p;
    routes.emplace_back(known * h.p * agree, std::move(r));
    model_weight += routes.back().first;
  }
  if (const double rest = std::max(0.0, taken - model_weight); rest > 0.0 || routes.empty()) {
    routes.emplace_back(routes.empty() ? 1.0 : rest, Route{Polyline({here}), true, direction});
  }
  taken = 0.0;
  for (const auto& r : routes) taken += r.first;
  std::vector<Vec2> at(routes.size());
  for (int k = 1; k <= config.steps; ++k) {
    const double t = config.step_s * k;
    Vec2 mean = Vec2::Zero();
    for (std::size_t r = 0; r < routes.size(); ++r) {
      at[r] = routes[r].second.at(speed * t);
      mean += routes[r].first / taken * at[r];
    }
    double second = 0.0;
    for (std::size_t r = 0; r < routes.size(); ++r) second += routes[r].first / taken * (at[r] - mean).squaredNorm();
    out.push_back({mean, std::sqrt(second + std::pow(config.spread_growth * t, 2))});
  }
  return out;
}

}  // namespace avp::parking
