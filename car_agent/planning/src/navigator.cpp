#include "avp/car/navigator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace avp::car {
namespace {

// The index of the pose of `points` nearest `p` (the first of equals).
std::size_t nearestPose(const std::vector<Pose2>& points, const Vec2& p) {
  std::size_t nearest = 0;
  for (std::size_t i = 1; i < points.size(); ++i) {
    if ((points[i].translation() - p).norm() < (points[nearest].translation() - p).norm()) nearest = i;
  }
  return nearest;
}

}  // namespace

void ProgressWatch::observe(double value, double now, double min_gain) {
  if (value < best_ - min_gain) {
    best_ = value;
    since_ = now;
  }
}

void ProgressWatch::restart(double now) {
  forget();
  since_ = now;
}

Navigator::Navigator(const VehicleModel& model, const FutureModel& future, PmpConfig pmp, NavigatorConfig config)
    : model_(model),
      future_(future),
      config_(config),
      driver_(std::make_unique<PmpDriver>(model, future, pmp, config.tracker, config.path_following, config.lane)) {}

std::vector<LaneWaypoint> Navigator::lanesOf(const std::vector<Pose2>& itinerary) const {
  std::vector<LaneWaypoint> out;
  for (const Pose2& p : itinerary) {
    out.push_back({p, driver_->planner().config().max_speed, config_.default_lane_width_m, 0.0});
  }
  return out;
}

void Navigator::toPlace(const std::vector<Pose2>& itinerary, const Place& place) { toPlace(lanesOf(itinerary), place); }

void Navigator::toPose(const std::vector<Pose2>& itinerary, const PlanGoal& goal, const Place* from_place,
                       const Pose2& parked) {
  toPose(lanesOf(itinerary), goal, from_place, parked);
}

void Navigator::planReference(const Pose2& stop, bool squeeze) {
  std::vector<LaneWaypoint> lanes = lanes_;
  if (!lanes.empty()) {
    // The itinerary up to the stop: its waypoints past the one nearest the
    // stop dropped, and that one too where the stop lies behind it.
    std::size_t nearest = 0;
    for (std::size_t i = 1; i < lanes.size(); ++i) {
      if ((lanes[i].pose.translation() - stop.translation()).norm() <
          (lanes[nearest].pose.translation() - stop.translation()).norm()) {
        nearest = i;
      }
    }
    const bool behind = (stop.translation() - lanes[nearest].pose.translation()).dot(lanes[nearest].pose.direction()) < 0.0;
    lanes.resize(behind && nearest > 0 ? nearest : nearest + 1);
    // Then on along the last lane to abreast of the stop, whose offset from
    // the lane there is the stop's d: a stop beside the lane is reached by
    // the candidates, not by a corner aslant to it (pinned by
    // Navigator.OnTheLaneBacksIntoA01PastTheItinerarysEnd).
    const LaneWaypoint last = lanes.back();
    const double ahead = (stop.translation() - last.pose.translation()).dot(last.pose.direction());
    if (ahead > config_.lane_end_min_m) {
      LaneWaypoint abreast = last;
      abreast.pose = Pose2(last.pose.translation() + ahead * last.pose.direction(), last.pose.heading());
      lanes.push_back(abreast);
    } else if (lanes.size() < 2) {
      LaneWaypoint at_end = last;  // one waypoint left: the stop itself makes the line
      at_end.pose = stop;
      at_end.keep_right_m = 0.0;
      lanes.push_back(at_end);
    }
  }
  reference_ = ReferencePath(lanes, config_.lane_radius_factor * model_.params().minTurningRadius());
  driver_->lanePlanner().forget();
  lane_stop_.reset();
  lane_s_known_ = false;
  if (reference_.empty()) return;
  const ReferencePath::Frenet f = reference_.project(stop);
  lane_stop_ = LaneStop{std::min(f.s, reference_.length()), f.d, squeeze};
}

bool Navigator::onLane(const VehicleState& ego) {
  if (!config_.lane_planning || reference_.empty()) return false;
  // Where the car is: looked for along the whole reference once (a new
  // reference: the car may be anywhere on it), then near where it was.
  const ReferencePath::Frenet f = lane_s_known_ ? reference_.project(ego.pose(), std::max(0.0, lane_s_ - 2.0), 20.0)
                                                : reference_.project(ego.pose());
  lane_s_ = f.s;
  lane_s_known_ = true;
  const ReferencePath::Point at = reference_.at(f.s);
  const double half_body = 0.5 * model_.params().width;
  const double room = f.d >= 0.0 ? at.left_m - half_body : at.right_m - half_body;
  return std::abs(f.d) <= std::max(0.0, room) + config_.off_lane_m && std::abs(f.heading_error) <= config_.off_lane_rad;
}

ClearanceAt Navigator::standingClearance() const {
  // The manoeuvres' geometry against what stands, with the slack where the
  // car stands overlapped (someone at its bumper, seen as points); what
  // moves is met in time, when a path is committed. (Against everything at
  // t = 0 and without the slack, a walker at the car's front leaves it no
  // way out.)
  return [this](const Pose2& p) { return future_.staticClearanceWithSlack(p); };
}

void Navigator::toPlace(const std::vector<LaneWaypoint>& itinerary, const Place& place) {
  place_ = place;
  leaving_.reset();
  lanes_ = itinerary;
  itinerary_.clear();
  for (const LaneWaypoint& w : itinerary) itinerary_.push_back(w.pose);
  entry_refreshed_ = false;
  planEntry(itinerary_);
  along_.forget();
  exit_.reset();
  exit_committed_ = false;
  phase_ = NavPhase::kDriving;
  stopped_ = false;
}

void Navigator::planEntry(const std::vector<Pose2>& itinerary) {
  const double aisle_heading = itinerary_.back().heading();
  entry_ = planPlaceEntry(
      *place_, aisle_heading, model_.params(), standingClearance(),
      config_.manoeuvre_min_room);
  final_ = entry_->final_goal;
  // The itinerary up to its pose nearest the manoeuvre's start, then the manoeuvre.
  const std::size_t nearest = nearestPose(itinerary, entry_->manoeuvre.start.translation());
  std::vector<Pose2> points(itinerary.begin(), itinerary.begin() + static_cast<std::ptrdiff_t>(nearest) + 1);
  points.push_back(entry_->manoeuvre.start);
  const std::size_t precise_from = points.size();
  points.insert(points.end(), entry_->manoeuvre.path.begin(), entry_->manoeuvre.path.end() - 1);
  follower_.emplace(points, final_, config_.lookahead_m, precise_from);
  follower_->setCorridor(config_.corridor_half_width_m);
  to_place_.forget();
  planReference(entry_->manoeuvre.start, true);
}

void Navigator::refreshEntry(const VehicleState& ego) {
  // Planned from afar, the manoeuvre knew only the map; near the place the
  // car has seen its neighbours. Planned again from here: the car, then
  // what is left of the itinerary.
  entry_refreshed_ = true;
  const std::size_t nearest = nearestPose(itinerary_, ego.pose().translation());
  std::vector<Pose2> rest{ego.pose()};
  rest.insert(rest.end(), itinerary_.begin() + static_cast<std::ptrdiff_t>(nearest) + 1, itinerary_.end());
  if (rest.size() < 2) rest.push_back(itinerary_.back());
  planEntry(rest);
}

void Navigator::toPose(const std::vector<LaneWaypoint>& itinerary, const PlanGoal& goal, const Place* from_place,
                       const Pose2& parked) {
  final_ = goal;
  entry_.reset();
  exit_.reset();
  exit_committed_ = false;
  leaving_.reset();
  lanes_ = itinerary;
  itinerary_.clear();
  for (const LaneWaypoint& w : itinerary) itinerary_.push_back(w.pose);
  planReference(goal.pose, false);
  if (from_place != nullptr && !itinerary.empty()) leaving_ = Leaving{*from_place, parked, -1.0};
  planExit();
  along_.forget();
  phase_ = leaving_ ? NavPhase::kLeaving : NavPhase::kDriving;
  stopped_ = false;
}

bool Navigator::planExit() {
  if (leaving_) {
    // No less room than the manoeuvres keep, nor (by more than a centimetre,
    // sliding along it) than where the car stands: a car parked a few
    // centimetres from what the laser saw beside it would find no way out at
    // all. (Below 0, within its own margins, planPlaceExit still takes only
    // ways with room > 0: such a car finds none.)
    const ClearanceAt clearance = standingClearance();
    const double min_room =
        std::min(config_.manoeuvre_min_room, clearance(leaving_->parked) - config_.exit_room_slack_m);
    exit_ = planPlaceExit(leaving_->place, leaving_->parked, itinerary_.front().heading(), model_.params(), clearance,
                          min_room);
  }
  std::vector<Pose2> points = itinerary_;
  if (exit_) points.insert(points.begin(), exit_->final_goal.pose);
  follower_.emplace(points, final_, config_.lookahead_m);
  follower_->setCorridor(config_.corridor_half_width_m);
  return exit_.has_value();
}

void Navigator::stop(const VehicleState& ego, double now) {
  if (!stopped_) driver_->brake(ego, now);
  stopped_ = true;
}

void Navigator::cycle(const VehicleState& ego, double now) {
  if (stopped_ || !follower_ || phase_ == NavPhase::kIdle) return;
  if (phase_ == NavPhase::kArrived) {
    driver_->cycle(ego, now, final_);  // stands, and keeps checking what it stands in
    return;
  }
  if (phase_ == NavPhase::kLeaving && !leave(ego, now)) return;
  driveOn(ego, now);
}

bool Navigator::leave(const VehicleState& ego, double now) {
  bool again = false;
  if (exit_committed_ && !driver_->followingPath() && !nearlyOut(ego)) {
    // Cut short (an emergency stop, an off-track restart, a stop order):
    // planned again from where the car stands, not left to the planner,
    // which takes a car half out of its place anywhere but along the aisle.
    leaving_->parked = ego.pose();
    exit_committed_ = false;
    again = true;
  }
  if (!exit_committed_) {
    // The way out with the most room from where the car stands, planned
    // every cycle until one is free to drive; the planner after
    // `crowd_patience_s` without.
    if (planExit()) {
      // Slower where the way out has less room than the speed's margin: a
      // car parked close beside its neighbour is refused every path out at
      // the manoeuvre speed.
      double speed = config_.manoeuvre_speed;
      if (future_.speedMargin() > 0.0) {
        speed = std::clamp(config_.exit_room_share * exit_->room / future_.speedMargin(), config_.exit_min_speed,
                           config_.manoeuvre_speed);
      }
      exit_committed_ = driver_->commitPath(exit_->manoeuvre.path, speed, ego, now, true);
      if (again || leaving_->since >= 0.0) last_remedy_ = Remedy{now, "the way out, again", driver_->lastPathCheck()};
    }
    if (exit_committed_) {
      leaving_->since = -1.0;
    } else {
      if (leaving_->since < 0.0) leaving_->since = now;
      if (now - leaving_->since < config_.crowd_patience_s) return false;
      phase_ = NavPhase::kDriving;
      return true;
    }
  }
  driver_->cycle(ego, now, exit_->final_goal);
  if (driver_->followingPath() || !nearlyOut(ego)) return false;
  phase_ = NavPhase::kDriving;
  return true;
}

void Navigator::driveOn(const VehicleState& ego, double now) {
  if (entry_ && !entry_refreshed_ && !driver_->followingPath() &&
      (ego.pose().translation() - final_.pose.translation()).norm() < config_.refresh_within_m) {
    refreshEntry(ego);
  }
  const PlanGoal goal = follower_->localGoal(ego, now);
  // The recoveries are not for a car that waits for someone: backing out or
  // turning among people is no remedy.
  const bool alone = future_.movingClearance(ego.pose(), now) > config_.retry_clear_m;
  const bool on_lane = onLane(ego);
  if (entry_ && !driver_->followingPath()) retryEntry(ego, now, alone);
  if (!on_lane && !driver_->followingPath() && !(entry_ && follower_->inPrecisePart())) unstick(ego, now, goal, alone);
  if (entry_) joinManoeuvre(ego, now);
  if (entry_ && follower_->inPrecisePart() && !retrying_) phase_ = NavPhase::kManoeuvring;
  if (on_lane && !driver_->followingPath()) {
    driver_->cycleOnLane(ego, now, reference_, lane_s_, lane_stop_);
  } else {
    if (!driver_->followingPath()) ++control_fallbacks_;
    driver_->cycle(ego, now, goal);
  }
  // Along the lane the stop is driven to exactly: arrived once at rest
  // there (or wherever within the goal's tolerance it came to rest), not
  // while it still rolls up to it. Pinned by
  // Navigator.OnTheLaneStopsWithinTwentyCentimetresAndThreeDegreesOfTheGoalInOneApproach.
  const double arrived_speed = on_lane && !entry_ ? config_.path_following.end_speed : config_.arrived_speed;
  if (std::abs(ego.speed) < arrived_speed && (goalSatisfied(final_, ego.pose()) || withinTheLines(ego))) {
    phase_ = NavPhase::kArrived;
  }
}

void Navigator::retryEntry(const VehicleState& ego, double now, bool alone) {
  // Near the place (on the manoeuvre's part of the itinerary, or close) but
  // no nearer it for a while (the car missed the manoeuvre's start, and the
  // planner cannot correct it forward): square up, shunt, or back out to
  // the start along a Reeds-Shepp path and try again from there.
  const double d = (ego.pose().translation() - final_.pose.translation()).norm();
  to_place_.observe(d, now, config_.retry_min_gain_m);
  const bool near_place = follower_->inPrecisePart() || d < config_.retry_within_m;
  const double stalled = to_place_.stalledFor(now);
  if (!near_place || stalled <= config_.retry_after_s || (!alone && stalled <= config_.crowd_patience_s)) return;
  if (squareUp(ego, now) || shunt(ego, now)) {
    ++retries_;
    phase_ = NavPhase::kManoeuvring;
  } else if (tryRemedy("back to the manoeuvre's start",
                       reedsShepp(ego.pose(), entry_->manoeuvre.start, entry_->turning_radius, config_.path_step_m).path,
                       ego, now)) {
    ++retries_;
    retrying_ = true;
    phase_ = NavPhase::kDriving;
  } else {
    // No way back to the start (it may lie ahead, out of reach): the
    // manoeuvre from here, cusps and all.
    const auto direct = reedsShepp(ego.pose(), final_.pose, entry_->turning_radius, config_.path_step_m);
    if (tryRemedy("the manoeuvre from here", direct.path, ego, now)) {
      ++retries_;
      phase_ = NavPhase::kManoeuvring;
    }
  }
  to_place_.restart(now);
}

void Navigator::unstick(const VehicleState& ego, double now, const PlanGoal& goal, bool alone) {
  // Along the itinerary, no progress for a while with nobody about (the car
  // faces the wrong way, or is wedged): a Reeds-Shepp path, cusps and all,
  // to the local goal on the itinerary's heading (a three-point turn).
  along_.observe(follower_->remaining(), now, config_.unstick_min_gain_m);
  const double stalled = along_.stalledFor(now);
  if (stalled <= config_.unstick_after_s || (!alone && stalled <= config_.crowd_patience_s)) return;
  const double radius = config_.unstick_radius_factor * model_.params().minTurningRadius();
  if (tryRemedy("unstick", reedsShepp(ego.pose(), goal.pose, radius, config_.path_step_m).path, ego, now)) ++unsticks_;
  along_.restart(now);
}

void Navigator::joinManoeuvre(const VehicleState& ego, double now) {
  // Near the start of the manoeuvre, its geometric path from where the car
  // is gets committed as soon as the model of the future finds it free.
  const ParkingManoeuvre& m = entry_->manoeuvre;
  const auto close_to = [&](const Pose2& p, double within_m, double within_rad) {
    return (ego.pose().translation() - p.translation()).norm() < within_m &&
           std::abs(normalizeAngle(ego.heading - p.heading())) < within_rad;
  };
  // Or anywhere along the manoeuvre's own path, nearly on its heading: the
  // planner, steering toward local goals, took the car past the start; the
  // rest of the way is driven as a path too, which the planner's goal
  // tolerance would not be.
  const bool on_manoeuvre_path =
      follower_->inPrecisePart() &&
      close_to(m.path[nearestPose(m.path, ego.pose().translation())], config_.join_within_m, config_.join_within_rad);
  // Or near the start but off its line or heading (the planner's goal
  // tolerance, a detour round someone): forward from here on a Dubins path,
  // where only a Reeds-Shepp path with a cusp would join.
  const bool near_start = close_to(m.start, config_.join_start_within_m, config_.join_start_within_rad);
  // After backing out (retrying_) the car stands near the start, rarely on
  // its heading: from wherever it stands.
  const bool at_start = close_to(m.start, config_.at_start_m, config_.at_start_rad);
  const bool near_manoeuvre = !driver_->followingPath() && (retrying_ || at_start || on_manoeuvre_path || near_start) &&
                              (ego.pose().translation() - final_.pose.translation()).norm() > final_.tolerance_m;
  if (!near_manoeuvre) return;
  // Either join only where it keeps the manoeuvres' room from what stands,
  // and is not much longer than the manoeuvre: a join from beside the start
  // turns tighter than the manoeuvre and ends against the neighbour's car.
  const auto join = [&](const ParkingManoeuvre& path, bool reverse_allowed) {
    return path.length < config_.join_max_length_factor * m.length && roomyFor(path.path) == path.path.size() &&
           driver_->commitPath(path.path, config_.manoeuvre_speed, ego, now, reverse_allowed);
  };
  // (In reverse where needed only after backing out, the cusp then in the
  // aisle, or into a place entered tail first.)
  bool committed = join(reedsShepp(ego.pose(), final_.pose, entry_->turning_radius, config_.path_step_m),
                        retrying_ || entry_->reverse_in);
  if (!committed && !retrying_ && near_start && !entry_->reverse_in) {
    committed = join(dubins(ego.pose(), final_.pose, entry_->turning_radius, config_.path_step_m), false);
  }
  if (committed) phase_ = NavPhase::kManoeuvring;
  retrying_ = false;
}

bool Navigator::squareUp(const VehicleState& ego, double now) {
  // Nearly in, square to the place but beside its line (the tracking cut
  // the turn's corner, or the car kept off a neighbour it saw): back out
  // along the place onto its middle line, and in again straight: going
  // back to the manoeuvre's start instead, the car drives the same turn
  // and ends as far off again.
  // (Short of the goal on its line, it would only drive in to the same stop.)
  const Vec2 off = final_.pose.inverseTransformPoint(ego.pose().translation());
  const bool square = std::abs(normalizeAngle(ego.heading - final_.pose.heading())) < config_.square_up_within_rad;
  const bool nearly_in = off.norm() < config_.square_up_within_m;
  if (!square || !nearly_in || std::abs(off.y()) < config_.square_up_beside_m) return false;
  // Out of the place is backward for a car that went in forward, forward for one that backed in.
  const double outward = entry_->reverse_in ? 1.0 : -1.0;
  for (double out : config_.square_up_back_m) {
    const Pose2 on_line = final_.pose * Pose2(outward * out, 0.0, 0.0);
    auto path = reedsShepp(ego.pose(), on_line, entry_->turning_radius, config_.path_step_m).path;
    const auto in = reedsShepp(on_line, final_.pose, entry_->turning_radius, config_.path_step_m).path;
    path.insert(path.end(), in.begin() + 1, in.end());
    if (tryRemedy("square up", path, ego, now)) return true;
  }
  return false;
}

std::size_t Navigator::roomyFor(const std::vector<Pose2>& path) const {
  // No less than the manoeuvre into the place had (among what the car had
  // seen then; where none kept the least room, the quarter circle it fell
  // back on may have less), nor than where the car stands.
  const ClearanceAt clearance = standingClearance();
  double least = config_.manoeuvre_min_room;
  if (entry_) least = std::min(least, entry_->room);
  if (!path.empty()) least = std::min(least, clearance(path.front()));
  least -= 1e-3;
  for (std::size_t i = 1; i < path.size(); ++i) {
    if (clearance(path[i]) < least) return i;
  }
  return path.size();
}

bool Navigator::shunt(const VehicleState& ego, double now) {
  // Turned in too late (or wide), the car's front against the neighbour's
  // corner: back up a little, straight or on full lock either way, and go
  // in forward from there, as a driver would: the Reeds-Shepp path from
  // where it stands goes forward first, into the corner, and backing out to
  // the manoeuvre's start leads to the same place again.
  // Wider than the least turn: the steering's lag needs room to catch up.
  // (Dubins paths go forward only: no shunt into a place entered tail first.)
  if (entry_->reverse_in) return false;
  const double radius = config_.shunt_radius_factor * model_.params().minTurningRadius();
  for (const double back : config_.shunt_back_m) {
    for (const double curvature : {0.0, 1.0 / radius, -1.0 / radius}) {
      std::vector<Pose2> path{ego.pose()};
      for (double d = config_.path_step_m; d < back + 1e-9; d += config_.path_step_m) {
        // Along the arc of `curvature` in reverse, in the car's frame.
        const double a = -d * curvature;
        const Pose2 step = std::abs(curvature) < 1e-9 ? Pose2(-d, 0.0, 0.0)
                                                       : Pose2(std::sin(a) / curvature, (1.0 - std::cos(a)) / curvature, a);
        path.push_back(ego.pose() * step);
      }
      const auto in = dubins(path.back(), final_.pose, radius, config_.path_step_m);
      if (in.length > config_.join_max_length_factor * entry_->manoeuvre.length) continue;
      path.insert(path.end(), in.path.begin() + 1, in.path.end());
      if (tryRemedy("shunt", path, ego, now)) return true;
    }
  }
  return false;
}

bool Navigator::tryRemedy(const char* what, const std::vector<Pose2>& path, const VehicleState& ego, double now) {
  // The driver commits the prefix that is free now; a remedy must also be
  // free of what stands all along (no worse anywhere than where the car
  // stands), or it drives the car into the next dead end (a shunt out of a
  // corner that goes forward into it again).
  if (const std::size_t free = roomyFor(path); free < path.size()) {
    PmpDriver::PathCheck blocked;
    blocked.samples = path.size();
    blocked.free = free;
    blocked.stopped_by = PmpDriver::PathCheck::Stop::kStatic;
    blocked.length_m = pathLength(path);
    last_remedy_ = Remedy{now, what, blocked};
    return false;
  }
  const bool committed = driver_->commitPath(path, config_.manoeuvre_speed, ego, now, true);
  last_remedy_ = Remedy{now, what, driver_->lastPathCheck()};
  return committed;
}

bool Navigator::nearlyOut(const VehicleState& ego) const {
  // Twice the way out's tolerances: what is left the planner does (a path
  // of a few centimetres is no path to commit).
  const PlanGoal& out = exit_->final_goal;
  const double f = config_.nearly_out_factor;
  return (ego.pose().translation() - out.pose.translation()).norm() <= f * out.tolerance_m &&
         std::abs(normalizeAngle(ego.heading - out.pose.heading())) <= f * out.tolerance_rad;
}

bool Navigator::withinTheLines(const VehicleState& ego) const {
  // Short of the manoeuvre's goal, but inside the place's markings and
  // square to them (either way round): parked, as a driver would say.
  if (!entry_ || !place_) return false;
  const OrientedBox lines = place_->footprint().shrunk(-config_.lines_margin_m);
  for (const Vec2& corner : model_.params().footprint(ego.pose()).corners()) {
    if (!lines.contains(corner)) return false;
  }
  const double gap = std::remainder(ego.heading - place_->pose.heading(), M_PI);
  return std::abs(gap) <= final_.tolerance_rad;
}

VehicleControl Navigator::command(const VehicleState& ego, double now) const { return driver_->command(ego, now); }

}  // namespace avp::car
