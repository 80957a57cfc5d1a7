#include "avp/sim/pedestrians.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "avp/sim/collision_monitor.hpp"

namespace avp::sim {

PedestrianCrowd::PedestrianCrowd(const PedestrianConfig& config, const WalkPlanner& planner,
                                 std::vector<PedestrianGoal> goals, std::uint64_t seed)
    : config_(config), planner_(planner), goals_(std::move(goals)), rng_(seed) {
  for (int i = 0; i < config_.count && goals_.size() >= 2; ++i) {
    for (int attempt = 0; attempt < 10 && !spawn({}); ++attempt) {
    }
  }
}

bool PedestrianCrowd::spawn(const std::vector<SceneBox>& cars) {
  std::uniform_int_distribution<std::size_t> pick(0, goals_.size() - 1);
  const std::size_t from = pick(rng_);
  std::size_t to = pick(rng_);
  if (to == from) to = (to + 1) % goals_.size();
  // Walkers start and end at goals, so the paths between them are planned once.
  auto [cached, fresh] = paths_.try_emplace({from, to});
  if (fresh) cached->second = planner_.plan(goals_[from].position, goals_[to].position);
  const auto& path = cached->second;
  if (!path || path->size() < 2) return false;
  for (const SceneBox& car : cars) {
    if (distanceToBox(car.box, path->front()) < config_.spawn_clearance) return false;
  }
  Pedestrian p;
  p.id = fmt::format("ped-{}", next_id_++);
  p.position = path->front();
  std::uniform_real_distribution<double> speed(config_.min_speed, config_.max_speed);
  p.preferred_speed = speed(rng_);
  p.speed = p.preferred_speed;
  p.path = *path;
  p.next = 1;
  p.goal = goals_[to].name;
  pedestrians_.push_back(std::move(p));
  return true;
}

void PedestrianCrowd::walk(Pedestrian& p, double dt, const std::vector<SceneBox>& cars) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  // Speed: a mean-reverting random walk around the preferred speed.
  p.speed += -0.5 * (p.speed - p.preferred_speed) * dt + config_.speed_noise * std::sqrt(dt) * normal(rng_);
  p.speed = std::clamp(p.speed, 0.5 * config_.min_speed, 1.2 * config_.max_speed);
  if (p.pause_left > 0.0) {
    p.pause_left -= dt;
    p.velocity = Vec2::Zero();
    return;
  }
  if (uniform(rng_) < config_.pause_rate_hz * dt) {
    std::uniform_real_distribution<double> pause(config_.min_pause_s, config_.max_pause_s);
    p.pause_left = pause(rng_);
    p.velocity = Vec2::Zero();
    return;
  }
  const Vec2 to_next = p.path[p.next] - p.position;
  const Vec2 heading = to_next.norm() > 1e-9 ? Vec2(to_next.normalized()) : Vec2::Zero();
  if (config_.yield_to_cars) {
    for (const SceneBox& car : cars) {
      const Vec2 rel = car.box.pose().translation() - p.position;
      if (rel.norm() < config_.yield_distance + 0.5 * car.box.length() && rel.dot(heading) > 0.0 &&
          car.velocity.norm() > 0.05) {
        p.velocity = Vec2::Zero();  // wait for the car to pass
        return;
      }
    }
  }
  double budget = p.speed * dt;
  const Vec2 start = p.position;
  const std::size_t start_next = p.next;
  while (budget > 0.0 && p.next < p.path.size()) {
    const Vec2 d = p.path[p.next] - p.position;
    const double len = d.norm();
    if (len <= budget) {
      p.position = p.path[p.next++];
      budget -= len;
    } else {
      p.position += d * (budget / len);
      budget = 0.0;
    }
  }
  // Walkers do not yield to moving cars (unless configured), but nobody walks
  // into a car: they wait, then walk round it, and give up after a while.
  // (A walker stepping into a creeping car's flank would count as the car's
  // collision.) A car that drives into a walker still does. Pinned by
  // Pedestrians.NobodyStepsIntoACarEvenACreepingOne.
  for (const SceneBox& car : cars) {
    if (stepsInto(car, start, p.position)) {
      p.position = start;
      p.next = start_next;
      p.blocked_s += dt;
      p.velocity = Vec2::Zero();
      if ((p.blocked_s >= config_.walk_round_after_s || p.rounding_s > 0.0) && walkRound(p, dt, car, cars)) {
        p.rounding_s = 2.0;  // its corner passed, the walker's way may meet the car's end: on round it
      }
      return;
    }
  }
  p.blocked_s = 0.0;
  p.rounding_s = std::max(0.0, p.rounding_s - dt);
  p.velocity = (p.position - start) / dt;
}

bool PedestrianCrowd::stepsInto(const SceneBox& car, const Vec2& from, const Vec2& to, double tolerance) const {
  const double gap = distanceToBox(car.box, to);
  return gap < config_.radius + 0.1 && gap < distanceToBox(car.box, from) - tolerance;
}

bool PedestrianCrowd::walkRound(Pedestrian& p, double dt, const SceneBox& blocker,
                                const std::vector<SceneBox>& cars) const {
  // As people do round a car that stands in their way: along its sides
  // (its axes: along a side the gap to it stays the same), toward the
  // nearer end of the side they stand at and never back the way they came;
  // never nearer any car than they may come, and in free space. (Walkers who
  // only wait at its bumper until they give up, one after another, can hold
  // a car for minutes.) Pinned by Pedestrians.WalkRoundACarStandingInTheirWay.
  if (p.next >= p.path.size()) return false;
  const Vec2 to_next = p.path[p.next] - p.position;
  if (to_next.norm() < 1e-9) return false;
  const Vec2 heading = to_next.normalized();
  const double h = blocker.box.pose().heading();
  const Vec2 u(std::cos(h), std::sin(h)), v(-std::sin(h), std::cos(h));
  const Vec2 from_middle = p.position - blocker.box.pose().translation();
  std::vector<Vec2> ways{u, Vec2(-u), v, Vec2(-v)};
  const auto preference = [&](const Vec2& d) { return d.dot(heading) + 0.5 * std::tanh(d.dot(from_middle)); };
  std::sort(ways.begin(), ways.end(), [&](const Vec2& a, const Vec2& b) { return preference(a) > preference(b); });
  const double step = p.speed * dt;
  for (const Vec2& way : ways) {
    if (way.dot(heading) < -0.5) continue;
    const Vec2 q = p.position + step * way;
    if (!planner_.isFree(q)) continue;
    // (1e-9: along a side the gap stays the same but for rounding.)
    const bool clear =
        std::none_of(cars.begin(), cars.end(), [&](const SceneBox& car) { return stepsInto(car, p.position, q, 1e-9); });
    if (!clear) continue;
    p.velocity = (q - p.position) / dt;
    p.position = q;
    return true;
  }
  return false;
}

void PedestrianCrowd::step(double dt, const std::vector<SceneBox>& cars) {
  for (Pedestrian& p : pedestrians_) walk(p, dt, cars);
  // Those at their goal end there; others start in their stead.
  const auto arrived = [](const Pedestrian& p) { return p.next >= p.path.size(); };
  const auto done = [&](const Pedestrian& p) { return arrived(p) || p.blocked_s > config_.give_up_s; };
  int ended = 0;
  for (const Pedestrian& p : pedestrians_) {
    if (arrived(p)) arrived_.push_back(p.id);
    if (done(p)) ++ended;
  }
  std::erase_if(pedestrians_, done);
  due_ += ended;
  for (int attempt = 0; due_ > 0 && attempt < 10 * due_; ++attempt) {
    if (spawn(cars)) --due_;
  }
}

void PedestrianCrowd::addTo(Scene& scene) const {
  for (const Pedestrian& p : pedestrians_) scene.circles.push_back({p.id, p.position, config_.radius, p.velocity});
}

}  // namespace avp::sim
