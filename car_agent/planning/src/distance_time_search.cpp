#include "avp/car/distance_time_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace avp::car {

DistanceTimeMap::DistanceTimeMap(std::size_t times, std::size_t stations, double dt_s, double ds_m)
    : times_(times),
      stations_(stations),
      dt_(dt_s),
      ds_(ds_m),
      blocked_(times * stations, 0),
      speed_limit_(stations, std::numeric_limits<double>::infinity()),
      static_limit_(stations) {}

namespace {

// Moves (s, v) on by `a` for `dt`, standing once the speed reaches 0.
void advance(double& s, double& v, double a, double dt) {
  if (v + a * dt < 0.0) {
    const double tau = a < 0.0 ? v / -a : 0.0;
    s += 0.5 * v * tau;
    v = 0.0;
    return;
  }
  s += v * dt + 0.5 * a * dt * dt;
  v += a * dt;
}

}  // namespace

double SpeedProfile::sAt(double t) const {
  if (samples.empty()) return 0.0;
  if (t <= samples.front().t) return samples.front().s;
  if (t >= samples.back().t) return samples.back().s + samples.back().v * (t - samples.back().t);
  const double dt = samples.size() > 1 ? samples[1].t - samples[0].t : 1.0;
  const std::size_t k = std::min(samples.size() - 2, static_cast<std::size_t>((t - samples.front().t) / dt));
  double s = samples[k].s, v = samples[k].v;
  advance(s, v, samples[k].a, t - samples[k].t);
  return std::min(s, samples[k + 1].s);
}

double SpeedProfile::vAt(double t) const {
  if (samples.empty()) return 0.0;
  if (t <= samples.front().t) return samples.front().v;
  if (t >= samples.back().t) return samples.back().v;
  const double dt = samples.size() > 1 ? samples[1].t - samples[0].t : 1.0;
  const std::size_t k = std::min(samples.size() - 2, static_cast<std::size_t>((t - samples.front().t) / dt));
  double s = samples[k].s, v = samples[k].v;
  advance(s, v, samples[k].a, t - samples[k].t);
  return v;
}

double SpeedProfile::aAt(double t) const {
  if (samples.size() < 2 || t < samples.front().t || t >= samples.back().t) return 0.0;
  const double dt = samples[1].t - samples[0].t;
  const std::size_t k = std::min(samples.size() - 2, static_cast<std::size_t>((t - samples.front().t) / dt));
  return vAt(t) > 0.0 ? samples[k].a : 0.0;
}

std::optional<SpeedProfile> searchSpeedProfile(const DistanceTimeMap& map, double v0, double a0,
                                               std::optional<double> stop_s, const DistanceTimeSearchConfig& c,
                                               double max_acceleration, double max_deceleration) {
  const std::size_t steps = map.times() > 0 ? map.times() - 1 : 0;
  const std::size_t stations = map.stations();
  if (steps == 0 || stations == 0) return std::nullopt;
  const double dt = map.dt(), ds = map.ds();
  v0 = std::max(0.0, v0);
  a0 = v0 == 0.0 ? 0.0 : std::clamp(a0, -max_deceleration, max_acceleration);
  std::vector<double> accelerations;
  for (double a : c.accelerations) {
    a = std::clamp(a, -max_deceleration, max_acceleration);
    if (std::find(accelerations.begin(), accelerations.end(), a) == accelerations.end()) accelerations.push_back(a);
  }
  std::sort(accelerations.begin(), accelerations.end());
  const double hardest = accelerations.front();
  double top_speed = v0;
  for (std::size_t j = 0; j < stations; ++j) {
    if (std::isfinite(map.speedLimit(j))) top_speed = std::max(top_speed, map.speedLimit(j));
  }
  const std::size_t speed_bins = static_cast<std::size_t>(std::ceil(top_speed / c.speed_bin_mps)) + 2;
  // The speed a station allows: its limit, and the stop ahead.
  const auto allowed = [&](double s, std::size_t j) {
    double v = map.speedLimit(j);
    if (stop_s) v = std::min(v, std::sqrt(2.0 * c.stop_deceleration * std::max(0.0, *stop_s - s)));
    return v;
  };

  // next[k * stations + j]: the first blocked station at or after j at step k (stations: none).
  std::vector<std::size_t> next_blocked(map.times() * stations);
  for (std::size_t k = 0; k < map.times(); ++k) {
    std::size_t first = stations;
    for (std::size_t j = stations; j-- > 0;) {
      if (map.blocked(k, j)) first = j;
      next_blocked[k * stations + j] = first;
    }
  }
  const auto blockedWithin = [&](std::size_t k, std::size_t from, std::size_t to) {
    return next_blocked[k * stations + from] <= to;
  };

  struct Node {
    double s, v;
    double a;       // what the jerk bound counts from: 0 at rest
    double step_a;  // the acceleration that reached it
    double cost;
    int parent;
  };
  std::vector<std::vector<Node>> layers(steps + 1);
  layers[0].push_back({0.0, v0, a0, a0, 0.0, -1});
  // bins[b]: the node of this step in bin b, where stamp[b] is this step.
  std::vector<int> bins(stations * speed_bins, -1);
  std::vector<std::size_t> stamp(stations * speed_bins, steps + 1);
  std::size_t deepest = 0;
  for (std::size_t k = 0; k < steps; ++k) {
    std::vector<Node>& next = layers[k + 1];
    next.reserve(2 * layers[k].size() + 8);
    for (std::size_t i = 0; i < layers[k].size(); ++i) {
      const Node& from = layers[k][i];
      // The hardest braking the jerk bound allows from here: it may exceed
      // a limit (braking as hard as it can is never refused for speed).
      double hardest_here = hardest;
      for (const double a : accelerations) {
        if (std::abs(a - from.a) <= c.max_jerk * dt + 1e-9) {
          hardest_here = a;
          break;
        }
      }
      for (const double a : accelerations) {
        if (std::abs(a - from.a) > c.max_jerk * dt + 1e-9) continue;
        double s = from.s, v = from.v;
        advance(s, v, a, dt);
        const auto j_from = static_cast<std::size_t>(std::floor(from.s / ds + 1e-9));
        if (stop_s && s > *stop_s + 1e-6) continue;
        // The last station stands for the path up to the stop.
        auto j_to = static_cast<std::size_t>(std::ceil(s / ds - 1e-9));
        if (stop_s && j_to >= stations) j_to = stations - 1;
        if (j_to >= stations) continue;
        const double limit = allowed(s, j_to);
        if (v > limit + 1e-6 && a != hardest_here) continue;
        if (blockedWithin(k, j_from, j_to) || blockedWithin(k + 1, j_from, j_to)) continue;
        const double jerk = (a - from.a) / dt;
        const double short_of = std::isfinite(limit) ? std::max(0.0, limit - v) : 0.0;
        double cost = from.cost + dt * (c.speed_weight * short_of * short_of + c.acceleration_weight * a * a +
                                        c.jerk_weight * jerk * jerk);
        // Closeness to what blocks the way ahead at the step's end.
        if (j_to + 1 < stations) {
          const std::size_t j = next_blocked[(k + 1) * stations + j_to + 1];
          const double gap = static_cast<double>(j) * ds - s;
          if (j < stations && gap < c.clearance_m) {
            const double inside = c.clearance_m - gap;
            cost += dt * c.clearance_weight * inside * inside;
          }
        }
        // (s and v are not negative: rounding is adding a half.)
        const std::size_t bin = static_cast<std::size_t>(s / ds + 0.5) * speed_bins +
                                std::min(speed_bins - 1, static_cast<std::size_t>(v / c.speed_bin_mps + 0.5));
        const double stored_a = v == 0.0 ? 0.0 : a;  // a car at rest does not accelerate
        if (stamp[bin] != k) {
          stamp[bin] = k;
          bins[bin] = static_cast<int>(next.size());
          next.push_back({s, v, stored_a, a, cost, static_cast<int>(i)});
        } else if (const Node& held = next[static_cast<std::size_t>(bins[bin])];
                   cost - c.progress_weight * s < held.cost - c.progress_weight * held.s) {
          // One bin holds states a station apart: compared as the end is, progress counted.
          next[static_cast<std::size_t>(bins[bin])] = {s, v, stored_a, a, cost, static_cast<int>(i)};
        }
      }
    }
    if (next.empty()) break;
    deepest = k + 1;
  }
  if (deepest == 0) return std::nullopt;
  // The best end: least cost less the progress it makes.
  const std::vector<Node>& last = layers[deepest];
  std::size_t best = 0;
  for (std::size_t i = 1; i < last.size(); ++i) {
    if (last[i].cost - c.progress_weight * last[i].s < last[best].cost - c.progress_weight * last[best].s) best = i;
  }
  SpeedProfile profile;
  profile.cost = last[best].cost - c.progress_weight * last[best].s;
  profile.complete = deepest == steps;
  profile.samples.resize(deepest + 1);
  int index = static_cast<int>(best);
  double successor_a = 0.0;  // each sample's acceleration is the one its successor was reached by
  for (std::size_t k = deepest + 1; k-- > 0;) {
    const Node& n = layers[k][static_cast<std::size_t>(index)];
    profile.samples[k] = {static_cast<double>(k) * dt, n.s, n.v, successor_a};
    successor_a = n.step_a;
    index = n.parent;
  }
  // A yield: standing a while short of where it ends (or of its stop).
  for (std::size_t k = 0; k + 1 < profile.samples.size(); ++k) {
    const auto& p = profile.samples[k];
    if (p.v < 1e-6 && profile.samples[k + 1].v < 1e-6 && (!stop_s || p.s < *stop_s - ds)) {
      profile.yields = true;
      break;
    }
  }
  return profile;
}

}  // namespace avp::car
