#include "avp/car/pmp_driver.hpp"

#include <algorithm>
#include <chrono>
#include <functional>
#include <cmath>
#include <limits>

#include "avp/car/parking_manoeuvre.hpp"

namespace avp::car {

PmpDriver::PmpDriver(const VehicleModel& model, const FutureModel& future, PmpConfig config,
                     TrajectoryTrackerConfig tracker, PathFollowingConfig path, LaneDrivingConfig lane)
    : model_(model),
      future_(future),
      planner_(model, future, config),
      lane_(model, future, lane.planner),
      lane_config_(lane),
      tracker_(model, tracker),
      path_config_(path) {}

bool PmpDriver::stillFree(double from) const {
  for (std::size_t i = 0; i < committed_.size(); ++i) {
    const TimedState& s = committed_[i];
    if (s.t < from) continue;
    if (future_.collides(s.state.pose(), s.t, s.state.speed)) return false;
    // Standing at the end until the horizon is the ICS check's idea: the
    // evaluation's baseline without it judges a trajectory on its own span.
    if (planner_.config().ics_check && i + 1 == committed_.size() && s.t < planner_.ics().horizonEnd() &&
        future_.collidesStanding(s.state.pose(), s.t, planner_.ics().horizonEnd())) {
      return false;
    }
  }
  return true;
}

void PmpDriver::recheck(const VehicleState& actual, double t) {
  ++stats_.cycles;
  IcsChecker& ics = planner_.ics();
  ics.setHorizonEnd(t + planner_.config().horizon_s);
  if (committed_.empty() || committed_.back().t < t) {
    // Nothing committed (the first cycle): brake from where the car is.
    committed_ = brakeFrom(actual, t);
    partial_end_ = t;
  } else if (!stillFree(t)) {
    ++stats_.emergencies;
    brake(actual, t);
  } else if (offTrack(actual, t)) {
    // The committed trajectory was checked, not the car's real motion: from
    // here the escape and the plan start where the car is.
    ++stats_.off_track;
    brake(actual, t);
  }
}

bool PmpDriver::followPath(double t) {
  if (!following_path_) return false;
  following_path_ = path_.back().t > t;  // until it has been driven
  if (following_path_ && commitPathPrefix(t + planner_.config().cycle_s)) {
    ++stats_.replaced;
  } else {
    ++stats_.kept;
  }
  return true;
}

void PmpDriver::cycle(const VehicleState& actual, double t, const PlanGoal& goal) {
  const auto start = std::chrono::steady_clock::now();
  const double cycle = planner_.config().cycle_s;
  recheck(actual, t);
  if (followPath(t)) {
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
  if (plan && (plan->goal_distance < committed_distance - 1e-3 || plan->reached || plan->out_of_ics)) {
    commitFrom(t0, std::move(plan->trajectory), plan->partial_end);
    ++stats_.replaced;
  } else {
    ++stats_.kept;
  }
  stats_.cycle_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

void PmpDriver::cycleOnLane(const VehicleState& actual, double t, const ReferencePath& reference, double from_s,
                            std::optional<LaneStop> stop) {
  const auto start = std::chrono::steady_clock::now();
  const double cycle = planner_.config().cycle_s;
  recheck(actual, t);
  ++stats_.lane_cycles;
  if (!followPath(t)) planOnLane(t + cycle, reference, from_s, stop);
  stats_.cycle_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

Trajectory PmpDriver::rollOut(const LaneCandidate& candidate, const VehicleState& from, double t0, double until) const {
  std::vector<Vec2> points;
  for (const Pose2& q : candidate.path) points.push_back(q.translation());
  // The profile's speed, and back toward its distance where the car is behind or ahead of it.
  const SpeedProfile& profile = candidate.profile;
  const double gain = lane_config_.position_gain;
  // A profile that comes to rest within `stop_snap_m` of its stop (the
  // stations are a grid) is driven on to the stop itself from the time it
  // comes to rest there, slowly: the rollout's own braking ends it on it.
  double length = 0.0;
  for (std::size_t i = 1; i < points.size(); ++i) length += (points[i] - points[i - 1]).norm();
  const bool snap = candidate.ends_at_stop && !profile.samples.empty() && profile.samples.back().v == 0.0 &&
                    profile.endS() >= length - lane_config_.stop_snap_m;
  double at_rest_from = std::numeric_limits<double>::infinity();  // when the profile stands at its end for good
  if (snap) {
    at_rest_from = profile.samples.back().t;
    for (std::size_t k = profile.samples.size(); k-- > 0;) {
      if (profile.samples[k].v > 0.0 || profile.samples[k].s < profile.endS() - 1e-9) break;
      at_rest_from = profile.samples[k].t;
    }
  }
  const double creep = lane_config_.stop_creep_mps;
  const auto speed = [&profile, t0, gain, creep, at_rest_from](double at, double along) {
    const double v = profile.vAt(at - t0) + gain * (profile.sAt(at - t0) - along);
    if (at - t0 >= at_rest_from && v < creep) return SpeedTarget{creep, 0.0, true};
    return SpeedTarget{v, profile.aAt(at - t0), true};
  };
  // A profile cut short is driven no longer than it lasts.
  if (!profile.complete && !profile.samples.empty()) until = std::min(until, t0 + profile.samples.back().t);
  Trajectory out;
  VehicleState s = from;
  double time = t0;
  driveStretch(points, 1.0, candidate.ends_at_stop, speed, s, time, until, out);
  s.speed = std::max(0.0, s.speed);
  out.push_back({time, s, {0.0, 0.0}});
  return out;
}

void PmpDriver::planOnLane(double t0, const ReferencePath& reference, double from_s, std::optional<LaneStop> stop) {
  // Planned from where the committed trajectory puts the car one cycle
  // ahead; each candidate, best first, is driven by the model (pure pursuit
  // along its path, the speed after its profile) and committed as far as it
  // is free and ends in an ICS-free state. The first whose committed part
  // lasts `min_commit_s` (or all of it) is taken; else the longest.
  const VehicleState from = stateAt(committed_, t0, model_);
  const double horizon_end = planner_.ics().horizonEnd();
  // The acceleration the committed trajectory has there: the profile's jerk bound counts from it.
  double a0 = 0.0;
  for (const TimedState& q : committed_) {
    if (q.t > t0 + 1e-9) break;
    a0 = q.control.acceleration;
  }
  const auto candidates =
      lane_.plan(from, t0, horizon_end - t0, reference, from_s, stop, planner_.config().max_speed, a0);
  const Trajectory before = committed_;
  const double before_end = partial_end_;
  const LaneCandidate* longest = nullptr;
  Trajectory longest_rollout;
  double longest_s = -1.0;
  const std::size_t tries = std::min(candidates.size(), lane_config_.max_rollouts);
  // At rest, its best candidate getting nowhere within the horizon (short
  // of a stop): the car is wedged, and no waiting helps; the control
  // planner, which can reverse, is asked first.
  const bool wedged = !candidates.empty() && candidates.front().profile.endS() < lane_config_.wedged_within_m &&
                      !(stop && std::abs(stop->s - from_s) < lane_config_.wedged_within_m + 0.5) && std::abs(from.speed) < 0.05;
  const std::size_t lane_tries = wedged ? 0 : tries;
  for (std::size_t i = 0; i < lane_tries; ++i) {
    path_ = rollOut(candidates[i], from, t0, horizon_end);
    if (!commitPathPrefix(t0)) continue;
    const double committed_s = partial_end_ - t0;
    if (committed_s >= std::min(lane_config_.min_commit_s, path_.back().t - t0 - 1e-6)) {
      lane_.chose(candidates[i]);
      ++stats_.replaced;
      return;
    }
    if (committed_s > longest_s) {
      longest_s = committed_s;
      longest = &candidates[i];
      longest_rollout = path_;
    }
    committed_ = before;
    partial_end_ = before_end;
  }
  // No candidate along the lane could be committed long enough: the
  // control planner searches the whole state space, reverse and sideways
  // included, toward the reference ahead.
  PlanGoal goal;
  const double ahead = std::min(reference.length(), from_s + lane_config_.fallback_lookahead_m);
  goal.pose = Pose2(reference.at(ahead).position, reference.at(ahead).heading);
  if (stop && stop->s <= ahead) goal.pose = reference.offsetPose(stop->s, stop->d);
  // Its rear axle within the drivable width (its body a little beyond, at worst): not through the places beside.
  goal.corridor = reference.drivableMiddle();
  goal.corridor_half_width_m = std::max(lane_config_.fallback_min_half_width_m,
                                        reference.drivableHalfWidth() - 0.5 * model_.params().width);
  if (auto plan = planner_.plan(from, t0, goal)) {
    stats_.nodes += plan->nodes;
    // Taken out of an ICS, when no lane candidate is safe at all, or wedged:
    // a short lane candidate still ends in its escape, and stays on the lane.
    if (plan->out_of_ics || longest == nullptr || (wedged && plan->trajectory.size() > 1)) {
      commitFrom(t0, std::move(plan->trajectory), plan->partial_end);
      ++stats_.lane_fallbacks;
      ++stats_.replaced;
      return;
    }
  }
  if (wedged && !candidates.empty()) {
    longest = &candidates.front();
    longest_rollout = rollOut(*longest, from, t0, horizon_end);
  }
  if (longest != nullptr) {
    path_ = std::move(longest_rollout);
    if (commitPathPrefix(t0)) {
      lane_.chose(*longest);
      ++stats_.replaced;
      return;
    }
  }
  ++stats_.kept;
}

bool PmpDriver::commitPath(const std::vector<Pose2>& path, double speed, const VehicleState& actual, double t,
                           bool reverse_allowed) {
  last_check_ = PathCheck{};
  last_check_.length_m = pathLength(path);
  if (path.size() < 2 || !(speed > 0.0)) return false;
  const VehicleParams& p = model_.params();
  // The path in stretches of one direction (a Reeds-Shepp path reverses at
  // its cusps): +1 forward, -1 in reverse.
  struct Stretch {
    std::size_t first, last;
    double direction;
  };
  std::vector<Stretch> stretches;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Vec2 d = path[i + 1].translation() - path[i].translation();
    if (d.norm() < 1e-9) continue;
    const double direction = d.dot(Vec2(std::cos(path[i].heading()), std::sin(path[i].heading()))) >= 0.0 ? 1.0 : -1.0;
    if (stretches.empty() || stretches.back().direction != direction) {
      stretches.push_back({i, i + 1, direction});
    } else {
      stretches.back().last = i + 1;
    }
  }
  if (stretches.empty()) return false;
  if (!reverse_allowed && (stretches.size() > 1 || stretches.front().direction < 0)) {
    last_check_.stopped_by = PathCheck::Stop::kReverse;
    return false;
  }
  // The trajectory the car will drive: the model from its state now,
  // steered by pure pursuit along each stretch (its curvature jumps, the
  // steering cannot; the same circle through the target serves forward and
  // in reverse), the speed eased to `speed` and down to a stop at the end of
  // each stretch. What is checked is then what is driven.
  Trajectory out;
  VehicleState s = actual;
  double time = t;
  for (const Stretch& st : stretches) {
    std::vector<Vec2> points;
    for (std::size_t i = st.first; i <= st.last; ++i) points.push_back(path[i].translation());
    const double top = st.direction > 0 ? speed : std::min(speed, p.max_reverse_speed);
    driveStretch(points, st.direction, true, [top](double, double) { return SpeedTarget{top, 0.0}; }, s, time,
                 std::numeric_limits<double>::infinity(), out);
    s.speed = 0.0;
  }
  out.push_back({time, s, {0.0, 0.0}});
  path_ = std::move(out);
  planner_.ics().setHorizonEnd(t + planner_.config().horizon_s);
  committed_.clear();
  if (!commitPathPrefix(t, true)) return false;
  following_path_ = true;
  return true;
}

void PmpDriver::driveStretch(const std::vector<Vec2>& points, double direction, bool stop_at_end,
                             const std::function<SpeedTarget(double, double)>& speed, VehicleState& s,
                             double& time, double until, Trajectory& out) const {
  const VehicleParams& p = model_.params();
  const PathFollowingConfig& c = path_config_;
  std::vector<double> arc{0.0};
  for (std::size_t i = 1; i < points.size(); ++i) arc.push_back(arc.back() + (points[i] - points[i - 1]).norm());
  const std::size_t n = arc.size();
  if (n < 2) return;
  std::size_t seg = 0;
  for (int step = 0; step < c.max_steps && time < until; ++step) {
    // The projection on the stretch, never going back.
    double best = std::numeric_limits<double>::infinity(), along = arc[seg];
    for (std::size_t i = seg; i + 1 < n && arc[i] < along + c.projection_window_m; ++i) {
      const Vec2 a = points[i], ab = points[i + 1] - a;
      const double u = std::clamp((s.pose().translation() - a).dot(ab) / std::max(1e-12, ab.squaredNorm()), 0.0, 1.0);
      const double d = (a + u * ab - s.pose().translation()).norm();
      if (d < best) {
        best = d;
        along = arc[i] + u * ab.norm();
        seg = i;
      }
    }
    const double left = arc.back() - along;
    if (left < c.end_tolerance_m && std::abs(s.speed) < c.end_speed) break;
    const double target_arc = std::min(arc.back(), along + c.lookahead_m);
    std::size_t j = seg;
    while (j + 1 < n && arc[j + 1] < target_arc) ++j;
    const double u = j + 1 < n ? (target_arc - arc[j]) / std::max(1e-9, arc[j + 1] - arc[j]) : 1.0;
    const Vec2 target = j + 1 < n ? Vec2(points[j] + u * (points[j + 1] - points[j])) : points[n - 1];
    const Vec2 local = s.pose().inverseTransformPoint(target);
    const double ld2 = std::max(c.min_lookahead_m * c.min_lookahead_m, local.squaredNorm());
    const double steer =
        std::clamp(std::atan(2.0 * p.wheelbase * local.y() / ld2), -p.max_steering_angle, p.max_steering_angle);
    const double gamma = std::clamp(c.steering_gain * (steer - s.steering), -p.max_steering_rate, p.max_steering_rate);
    // The speed asked for, and (at a stretch's end) a brake so as to stop where it ends.
    const SpeedTarget asked = speed(time, along);
    double v = std::max(0.0, asked.speed);
    double feedforward = asked.acceleration;
    if (stop_at_end) {
      const double stop_speed = std::sqrt(std::max(0.0, 2.0 * c.deceleration_share * p.max_deceleration * left));
      if (stop_speed < v) {
        // On the braking curve: its deceleration fed forward where the
        // caller feeds its own (a lane's profile), else the speed's error alone.
        v = stop_speed;
        feedforward = asked.feeds_forward ? -c.deceleration_share * p.max_deceleration : 0.0;
      }
    }
    const bool steer_first = std::abs(s.speed) < c.steer_first_speed &&
                             std::abs(steer - s.steering) > c.steer_first_gap_rad && along < c.steer_first_within_m;
    const double v_target = steer_first ? 0.0 : direction * v;
    const double a = std::clamp((steer_first ? 0.0 : direction * feedforward) + c.speed_gain * (v_target - s.speed),
                                -p.max_deceleration, p.max_acceleration);
    const VehicleControl u_cmd{a, gamma};
    out.push_back({time, s, u_cmd});
    s = model_.stepMidpoint(s, u_cmd, c.step_s);
    // Easing, never through standstill the wrong way.
    s.speed = direction > 0 ? std::max(0.0, s.speed) : std::min(0.0, s.speed);
    time += c.step_s;
  }
}

void PmpDriver::commitFrom(double from, Trajectory tail, double partial_end) {
  // The sample before `from` runs until `from`, where the tail starts.
  Trajectory next;
  for (const TimedState& s : committed_) {
    if (s.t < from - 1e-9) next.push_back(s);
  }
  next.insert(next.end(), tail.begin(), tail.end());
  committed_ = std::move(next);
  partial_end_ = partial_end;
}

bool PmpDriver::commitPathPrefix(double t0, bool from_the_car) {
  IcsChecker& ics = planner_.ics();
  // The samples of the path from t0 on that are free, as far as the
  // horizon allows; the last of them with an escape ends the prefix.
  std::size_t first = 0;
  while (first < path_.size() && path_[first].t < t0 - 1e-9) ++first;
  if (first >= path_.size()) return false;
  std::size_t last = first;
  PathCheck check;
  check.length_m = last_check_.length_m;
  check.samples = path_.size() - first;
  for (std::size_t i = first; i < path_.size(); ++i) {
    const TimedState& s = path_[i];
    if (s.t + model_.brakingTime(s.state.speed) > ics.horizonEnd()) {
      check.stopped_by = PathCheck::Stop::kHorizon;
      break;
    }
    // Where the car stands is not judged by what stands (the static slack
    // is set where the model was last updated; the car's estimate has moved
    // by a millimetre since, and every path out of an overlap was refused
    // at its first sample): only where it goes.
    const bool where_the_car_is = from_the_car && i == first;
    if (!where_the_car_is && future_.collidesStatic(s.state.pose(), s.state.speed)) {
      check.stopped_by = PathCheck::Stop::kStatic;
      break;
    }
    if (future_.collidesMoving(s.state.pose(), s.t, s.state.speed)) {
      check.stopped_by = PathCheck::Stop::kMoving;
      break;
    }
    last = i;
    ++check.free;
  }
  last_check_ = check;
  // The longest prefix with an escape, looked for from its far end back; at
  // most 40 escapes tried (each is a few braking trajectories checked), the
  // nearer ends in strides.
  const std::size_t stride = std::max<std::size_t>(1, (last + 1 - first) / 40);
  for (std::size_t k = last + 1; k-- > first;) {
    if (k != first && (last - k) % stride != 0) continue;
    auto escape = planner_.config().ics_check ? ics.escape(path_[k].state, path_[k].t)
                                              : std::optional<Trajectory>(ics.brakeStraight(path_[k].state, path_[k].t));
    if (!escape) continue;
    Trajectory tail(path_.begin() + static_cast<std::ptrdiff_t>(first), path_.begin() + static_cast<std::ptrdiff_t>(k));
    tail.insert(tail.end(), escape->begin(), escape->end());
    commitFrom(path_[first].t, std::move(tail), path_[k].t);
    last_check_.committed = true;
    return true;
  }
  return false;
}

bool PmpDriver::offTrack(const VehicleState& actual, double t) const {
  const VehicleState planned = stateAt(committed_, t, model_);
  const TrajectoryTrackerConfig& c = tracker_.config();
  if (std::abs(normalizeAngle(planned.heading - actual.heading)) > c.off_track_rad) return true;
  // The body's corners, not the rear axle: what was checked is the body, and
  // a heading error moves the front corners 3.6 m ahead of the axle (0.05
  // rad, 0.18 m) while the axle stays on its line, enough to meet a wall the
  // plan passes a few centimetres off.
  const auto a = model_.params().footprint(actual.pose()).corners();
  const auto b = model_.params().footprint(planned.pose()).corners();
  for (std::size_t i = 0; i < a.size(); ++i) {
    if ((a[i] - b[i]).norm() > c.off_track_m) return true;
  }
  return false;
}

void PmpDriver::brake(const VehicleState& actual, double t) {
  planner_.ics().setHorizonEnd(t + planner_.config().horizon_s);
  committed_ = brakeFrom(actual, t);
  partial_end_ = t;
  following_path_ = false;
}

Trajectory PmpDriver::brakeFrom(const VehicleState& actual, double t) const {
  // Without the ICS check (evaluations only) there is no escape to look for.
  const IcsChecker& ics = planner_.ics();
  if (!planner_.config().ics_check) return ics.brakeStraight(actual, t);
  auto escape = ics.escape(actual, t);
  return escape ? *escape : ics.brakeStraight(actual, t);
}

VehicleControl PmpDriver::command(const VehicleState& actual, double t) const {
  return tracker_.command(committed_, actual, t);
}

}  // namespace avp::car
