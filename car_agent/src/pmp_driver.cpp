#include "avp/car/pmp_driver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace avp::car {

PmpDriver::PmpDriver(const VehicleModel& model, const FutureModel& future, PmpConfig config, TrackerConfig tracker)
    : model_(model), future_(future), planner_(model, future, config), tracker_(model, tracker) {}

bool PmpDriver::stillFree(double from) const {
  for (std::size_t i = 0; i < committed_.size(); ++i) {
    const TimedState& s = committed_[i];
    if (s.t < from) continue;
    if (future_.collides(s.state.pose(), s.t, s.state.speed)) return false;
    if (i + 1 == committed_.size() && s.t < planner_.ics().horizonEnd() &&
        future_.collidesStanding(s.state.pose(), s.t, planner_.ics().horizonEnd())) {
      return false;
    }
  }
  return true;
}

void PmpDriver::cycle(const VehicleState& actual, double t, const PlanGoal& goal) {
  const auto start = std::chrono::steady_clock::now();
  ++stats_.cycles;
  const double cycle = planner_.config().cycle_s;
  IcsChecker& ics = planner_.ics();
  if (committed_.empty() || committed_.back().t < t) {
    // Nothing committed (the first cycle): brake from where the car is.
    ics.setHorizonEnd(t + planner_.config().horizon_s);
    auto escape = ics.escape(actual, t);
    committed_ = escape ? *escape : ics.brakeStraight(actual, t);
    partial_end_ = t;
  } else {
    ics.setHorizonEnd(t + planner_.config().horizon_s);
    if (!stillFree(t)) {
      ++stats_.emergencies;
      auto escape = ics.escape(actual, t);
      committed_ = escape ? *escape : ics.brakeStraight(actual, t);
      partial_end_ = t;
      following_path_ = false;
    }
  }
  if (following_path_) {
    following_path_ = path_.back().t > t;  // until it has been driven
    if (following_path_ && commitPathPrefix(t + cycle)) {
      ++stats_.replaced;
    } else {
      ++stats_.kept;
    }
    stats_.cycle_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    return;
  }
  // Plan from where the committed trajectory puts the car one cycle ahead.
  const double t0 = t + cycle;
  const VehicleState from = stateAt(committed_, t0, model_);
  auto plan = planner_.plan(from, t0, goal);
  if (plan) stats_.nodes += plan->nodes;
  // What is committed gets the car to the end of its partial motion.
  const VehicleState committed_end = stateAt(committed_, std::max(partial_end_, t0), model_);
  const double committed_distance = goalDistance(goal, committed_end.pose());
  if (plan && (plan->goal_distance < committed_distance - 1e-3 || plan->reached)) {
    Trajectory next;
    for (const TimedState& s : committed_) {
      if (s.t < t0 - 1e-9) next.push_back(s);
    }
    // The sample before t0 runs until t0, where the new plan starts.
    next.insert(next.end(), plan->trajectory.begin(), plan->trajectory.end());
    committed_ = std::move(next);
    partial_end_ = plan->partial_end;
    ++stats_.replaced;
  } else {
    ++stats_.kept;
  }
  stats_.cycle_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

bool PmpDriver::commitPath(const std::vector<Pose2>& path, double speed, const VehicleState& actual, double t) {
  if (path.size() < 2 || !(speed > 0.0)) return false;
  const VehicleParams& p = model_.params();
  const double dt = 0.05;
  // Samples every dt at `speed` along the path (negative where the path
  // reverses: the heading then points against the motion), the steering
  // from the curvature, braking to a stop at the end.
  Trajectory out;
  double time = t;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Vec2 d = path[i + 1].translation() - path[i].translation();
    const double length = d.norm();
    if (length < 1e-6) continue;
    const Vec2 forward(std::cos(path[i].heading()), std::sin(path[i].heading()));
    const double direction = d.dot(forward) >= 0.0 ? 1.0 : -1.0;
    const double turn = std::remainder(path[i + 1].heading() - path[i].heading(), 2.0 * M_PI);
    const double curvature = direction * turn / length;
    const double steering = std::clamp(std::atan(curvature * p.wheelbase), -p.max_steering_angle, p.max_steering_angle);
    const int steps = std::max(1, static_cast<int>(std::ceil(length / (speed * dt))));
    for (int k = 0; k < steps; ++k) {
      const double s = static_cast<double>(k) / steps;
      const Vec2 at = path[i].translation() + s * d;
      const double heading = path[i].heading() + s * turn;
      out.push_back({time, {at.x(), at.y(), heading, direction * speed, steering}, {0.0, 0.0}});
      time += length / (speed * steps);
    }
  }
  VehicleState end{path.back().x(), path.back().y(), path.back().heading(), 0.0, out.empty() ? 0.0 : out.back().state.steering};
  out.push_back({time, end, {0.0, 0.0}});
  // Feedforward: the steering rate between samples.
  for (std::size_t i = 0; i + 1 < out.size(); ++i) {
    const double h = out[i + 1].t - out[i].t;
    out[i].control.steering_rate =
        std::clamp((out[i + 1].state.steering - out[i].state.steering) / h, -p.max_steering_rate, p.max_steering_rate);
  }
  (void)actual;
  path_ = std::move(out);
  planner_.ics().setHorizonEnd(t + planner_.config().horizon_s);
  committed_.clear();
  if (!commitPathPrefix(t)) return false;
  following_path_ = true;
  return true;
}

bool PmpDriver::commitPathPrefix(double t0) {
  IcsChecker& ics = planner_.ics();
  // The samples of the path from t0 on that are free, as far as the
  // horizon allows; the last of them with an escape ends the prefix.
  std::size_t first = 0;
  while (first < path_.size() && path_[first].t < t0 - 1e-9) ++first;
  if (first >= path_.size()) return false;
  std::size_t last = first;
  for (std::size_t i = first; i < path_.size(); ++i) {
    const TimedState& s = path_[i];
    if (s.t + model_.brakingTime(s.state.speed) > ics.horizonEnd()) break;
    if (future_.collides(s.state.pose(), s.t, s.state.speed)) break;
    last = i;
  }
  for (std::size_t k = last + 1; k-- > first;) {
    auto escape = ics.escape(path_[k].state, path_[k].t);
    if (!escape) continue;
    Trajectory next;
    for (const TimedState& s : committed_) {
      if (s.t < path_[first].t - 1e-9) next.push_back(s);
    }
    next.insert(next.end(), path_.begin() + static_cast<std::ptrdiff_t>(first), path_.begin() + static_cast<std::ptrdiff_t>(k));
    next.insert(next.end(), escape->begin(), escape->end());
    committed_ = std::move(next);
    partial_end_ = path_[k].t;
    return true;
  }
  return false;
}

VehicleControl PmpDriver::command(const VehicleState& actual, double t) const {
  return tracker_.command(committed_, actual, t);
}

}  // namespace avp::car
