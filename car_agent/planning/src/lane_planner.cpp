#include "avp/car/lane_planner.hpp"

#include <algorithm>
#include <cmath>

namespace avp::car {
namespace {

// d(sigma) from (d0, slope0, 0) at 0 to (d1, 0, 0) at length: a quintic.
struct Quintic {
  double c0, c1, c3, c4, c5, length;
  Quintic(double d0, double slope0, double d1, double len) : c0(d0), c1(slope0), length(std::max(1e-6, len)) {
    const double h = d1 - d0, T = length;
    c3 = (10.0 * h - 6.0 * slope0 * T) / (T * T * T);
    c4 = (-15.0 * h + 8.0 * slope0 * T) / (T * T * T * T);
    c5 = (6.0 * h - 3.0 * slope0 * T) / (T * T * T * T * T);
  }
  double value(double x) const {
    if (x >= length) return c0 + c1 * length + c3 * std::pow(length, 3) + c4 * std::pow(length, 4) + c5 * std::pow(length, 5);
    return c0 + x * (c1 + x * x * (c3 + x * (c4 + x * c5)));
  }
  double slope(double x) const {
    if (x >= length) return 0.0;
    return c1 + x * x * (3.0 * c3 + x * (4.0 * c4 + 5.0 * x * c5));
  }
};

// The offset along a candidate: to `settle` first, then (with a stop) to
// the stop's offset, straight on its line for the last metres.
struct Lateral {
  Quintic first;
  std::optional<Quintic> second;
  double second_from = 0.0;
  double value(double x) const { return second && x >= second_from ? second->value(x - second_from) : first.value(x); }
  double slope(double x) const { return second && x >= second_from ? second->slope(x - second_from) : first.slope(x); }
};

// A profile cut short (every state blocked before the horizon) costs more
// than any complete one, and the more the sooner it ends: where nothing
// gets through, the way that holds out longest (say, part way aside from
// what comes from behind) is the one to start on, and a later cycle may
// find the rest of it.
double cutShortCost(const SpeedProfile& profile, double horizon_s, double cost) {
  if (profile.complete) return 0.0;
  const double lasted = profile.samples.empty() ? 0.0 : profile.samples.back().t;
  return cost * (2.0 - std::clamp(lasted / horizon_s, 0.0, 1.0));
}

// What every candidate of one plan shares: the car's state on the
// reference, how far the candidates reach, the stop, the map's steps.
struct Setting {
  const LanePlannerConfig& c;
  const VehicleParams& p;
  const FutureModel& future;
  const ReferencePath& ref;
  ReferencePath::Frenet f;
  Pose2 start;
  double t0 = 0.0, horizon_s = 0.0, max_speed = 0.0, a0 = 0.0, v0 = 0.0;
  double slope0 = 0.0;      // the car's heading off the reference's, as a slope of d
  double transition = 0.0;  // the least length of a gentle change of offset
  double sharpest = 0.0;    // the curvature a sharp change may reach
  double reach = 0.0;       // of the candidates, along the reference from the car
  double half_body = 0.0;
  std::optional<LaneStop> stop{};
  bool to_stop = false;    // the stop is within reach: every candidate ends on it
  bool near_stop = false;  // ...and too close to settle elsewhere
  double room_before_stop = 0.0;
  std::size_t times = 0;
  double accelerate = 0.0, brake = 0.0;  // the bounds of the search's accelerations
  double last_offset = std::numeric_limits<double>::quiet_NaN();
  double last_settled_at_s = std::numeric_limits<double>::quiet_NaN();

  // The length of a change of offset by `delta`: gentle (the slope bound),
  // or sharp (the curvature bound: a quintic's peak curvature is about
  // 5.77 delta / length^2), for when the gentle one meets something.
  double changeLength(double delta, bool sharp) const {
    const double gentle = std::max(transition, 1.875 * std::abs(delta) / c.max_lateral_slope);
    return sharp ? std::min(gentle, std::max(c.min_sharp_transition_m, std::sqrt(5.77 * std::abs(delta) / sharpest)))
                 : gentle;
  }
};

// The offsets candidates settle at: the lane's centre and steps either side
// within the drivable width (and `max_offset_m`), its edges, the last
// cycle's; nearest the centre first (the right before the left). Near a
// stop, only the stop's line.
std::vector<double> candidateOffsets(const Setting& s) {
  const LanePlannerConfig& c = s.c;
  if (s.near_stop) return {s.stop->d};
  double left_edge = std::numeric_limits<double>::infinity(), right_edge = left_edge;
  for (double x = 0.0; x <= s.reach; x += 1.0) {
    const ReferencePath::Point q = s.ref.at(s.f.s + x);
    left_edge = std::min(left_edge, q.left_m - s.half_body);
    right_edge = std::min(right_edge, q.right_m - s.half_body);
  }
  const double left = std::min(c.max_offset_m, left_edge), right = std::min(c.max_offset_m, right_edge);
  std::vector<double> offsets{0.0};
  for (double d = c.lateral_step_m; d <= c.max_offset_m + 1e-9; d += c.lateral_step_m) {
    if (d <= left + 1e-9) offsets.push_back(d);
    if (d <= right + 1e-9) offsets.push_back(-d);
  }
  // The edges: the body its tracking margin inside the drivable width (the
  // farthest offsets without an off-lane cost: room for what passes beside).
  const double left_most = left_edge - c.lane_margin_m, right_most = right_edge - c.lane_margin_m;
  if (left_most > 0.0 && left_most < c.max_offset_m) offsets.push_back(left_most);
  if (right_most > 0.0 && right_most < c.max_offset_m) offsets.push_back(-right_most);
  if (std::isfinite(s.last_offset) && s.last_offset <= left + 1e-9 && -s.last_offset <= right + 1e-9) {
    offsets.push_back(s.last_offset);
  }
  std::sort(offsets.begin(), offsets.end(), [](double a, double b) {
    return std::abs(a) != std::abs(b) ? std::abs(a) < std::abs(b) : a < b;
  });
  offsets.erase(std::unique(offsets.begin(), offsets.end(), [](double a, double b) { return std::abs(a - b) < 1e-6; }),
                offsets.end());
  return offsets;
}

// The offset along a candidate that settles at `settle` (a pass: back to
// the centre `pass_hold_m` later; with a stop: back onto its line), or none
// where its changes do not both fit before the stop.
std::optional<Lateral> lateralOf(const Setting& s, double settle, bool returns, bool sharp) {
  const LanePlannerConfig& c = s.c;
  double first_length = s.changeLength(settle - s.f.d, sharp);
  // The last cycle's change to this offset ends where it did (no shorter
  // than the sharp change: what the steering can do).
  if (!returns && std::abs(settle - s.last_offset) < 1e-6 && std::isfinite(s.last_settled_at_s)) {
    first_length = std::clamp(s.last_settled_at_s - s.f.s, s.changeLength(settle - s.f.d, true), first_length);
  }
  Lateral lateral{Quintic(s.f.d, s.slope0, settle, first_length), std::nullopt, 0.0};
  if (returns) {
    lateral.second = Quintic(settle, 0.0, 0.0, s.changeLength(settle, sharp));
    lateral.second_from = first_length + c.pass_hold_m;
  }
  if (s.near_stop) {
    // Straight onto the stop's line, ending `stop_straight_m` before it (or
    // at once where there is less room than that); unless the stop says
    // squeeze, no sharper than the sharp change, so that a goal is reached
    // on the lane's heading (Navigator.OnTheLaneLeavesAPlaceItStandsTooDeepInForThePickUp).
    const double delta = s.stop->d - s.f.d;
    const double room = std::max(0.1, std::min(s.reach, s.room_before_stop));
    const double squeezed = std::clamp(s.changeLength(delta, sharp), 0.1, room);
    lateral.first = Quintic(s.f.d, s.slope0, s.stop->d,
                            s.stop->squeeze ? squeezed : std::max(s.changeLength(delta, true), squeezed));
  } else if (s.to_stop) {
    // Settled, then back onto the stop's line: the second change starts
    // once the first has ended, and is skipped where they do not both fit.
    const double back = s.changeLength(s.stop->d - settle, sharp);
    if (first_length + back > s.room_before_stop) return std::nullopt;
    lateral.second = Quintic(settle, 0.0, s.stop->d, back);
    lateral.second_from = s.room_before_stop - back;
  }
  return lateral;
}

// The candidate's path, densely in the reference's arc, then every
// station_step_m of its own arc (and its end, at a stop); `along` is the
// reference's arc from the car at each station.
void samplePath(const Setting& s, const Lateral& lateral, LaneCandidate& cand, std::vector<double>& along) {
  const LanePlannerConfig& c = s.c;
  std::vector<Pose2> dense;
  std::vector<double> dense_x;  // the reference's arc (from the car's) at each
  const double dx = 0.5 * c.station_step_m;
  for (double x = 0.0;; x += dx) {
    x = std::min(x, s.reach);
    dense_x.push_back(x);
    const ReferencePath::Point q = s.ref.at(s.f.s + x);
    const double d = lateral.value(x);
    const double heading = q.heading + std::atan2(lateral.slope(x), std::max(0.2, 1.0 - q.curvature * d));
    dense.emplace_back(q.position + d * Vec2(-std::sin(q.heading), std::cos(q.heading)), heading);
    if (x >= s.reach) break;
  }
  dense.front() = s.start;
  cand.path.push_back(dense.front());
  along.push_back(0.0);
  double arc = 0.0, next = c.station_step_m;
  for (std::size_t i = 1; i < dense.size(); ++i) {
    const double step = (dense[i].translation() - dense[i - 1].translation()).norm();
    while (arc + step >= next - 1e-9 && step > 1e-12) {
      const double u = (next - arc) / step;
      const Vec2 at = dense[i - 1].translation() + u * (dense[i].translation() - dense[i - 1].translation());
      cand.path.emplace_back(at, dense[i - 1].heading() + u * normalizeAngle(dense[i].heading() - dense[i - 1].heading()));
      along.push_back(dense_x[i - 1] + u * (dense_x[i] - dense_x[i - 1]));
      next += c.station_step_m;
    }
    arc += step;
  }
  if (s.to_stop && (cand.path.back().translation() - dense.back().translation()).norm() > 1e-3) {
    cand.path.push_back(dense.back());
    along.push_back(dense_x.back());
  }
}

// A candidate's distance-time map: each station's limit (the lane's, the
// curve's), what stands (by station), what moves (by station and time);
// and the cost of where its body is (what stands near, corners outside the
// drivable width). Clear: nothing blocks it and nothing costs.
struct CandidateMap {
  DistanceTimeMap map;
  double place_cost = 0.0;
  bool clear = false;
};

CandidateMap mapOf(const Setting& s, const Lateral& lateral, const LaneCandidate& cand, const std::vector<double>& along) {
  const LanePlannerConfig& c = s.c;
  const VehicleParams& p = s.p;
  const std::size_t stations = cand.path.size();
  CandidateMap out{DistanceTimeMap(s.times, stations, c.time_step_s, c.station_step_m)};
  DistanceTimeMap& map = out.map;
  std::vector<double> fastest(stations, 0.0);
  for (std::size_t j = 0; j < stations; ++j) {
    const std::size_t a = j == 0 ? 0 : j - 1, b = std::min(stations - 1, j + 1);
    const double curvature =
        b > a ? std::abs(normalizeAngle(cand.path[b].heading() - cand.path[a].heading())) / ((b - a) * c.station_step_m) : 0.0;
    const ReferencePath::Point q = s.ref.at(s.f.s + along[j]);
    double limit = std::min(s.max_speed, q.speed_limit);
    if (curvature > 1e-6) limit = std::min(limit, std::sqrt(c.max_lateral_acceleration / curvature));
    map.speedLimit(j) = limit;
    // The speed margin for the fastest the car can be there: near where it
    // is, its own slow speed (at the limit, a car creeping beside a van or
    // a parked car is in its margin where it stands).
    fastest[j] = std::min(limit, std::sqrt(s.v0 * s.v0 + 2.0 * p.max_acceleration * j * c.station_step_m));
    if (j > 0 && map.staticLimit() == stations && s.future.collidesStatic(cand.path[j], fastest[j])) map.blockFrom(j);
    if (j >= map.staticLimit()) continue;
    const double inside = c.static_clearance_m - s.future.staticClearance(cand.path[j]);
    if (inside > 0.0) out.place_cost += c.clearance_weight * inside * inside * c.station_step_m;
    // The body's corners beside the reference, against the drivable width there.
    const double psi = normalizeAngle(cand.path[j].heading() - q.heading);
    const double d = lateral.value(along[j]);
    double most = -1e9, least = 1e9;
    for (const double x : {-p.rear_overhang, p.length - p.rear_overhang}) {
      for (const double y : {-s.half_body, s.half_body}) {
        const double lateral_at = d + x * std::sin(psi) + y * std::cos(psi);
        most = std::max(most, lateral_at);
        least = std::min(least, lateral_at);
      }
    }
    const double outside = std::max({0.0, most - (q.left_m - c.lane_margin_m), -least - (q.right_m - c.lane_margin_m)});
    out.place_cost += c.off_lane_weight * outside * c.station_step_m;
  }
  out.clear = map.staticLimit() == stations && out.place_cost == 0.0;
  // What moves is checked only where the car can be about each time:
  // between braking at once and accelerating all the way from v0 (the
  // search's accelerations lie within both), over the step before and the
  // step after (the search checks a step's stations at both its ends), and
  // as far beyond as the search looks for what blocks the way ahead.
  const double v0 = s.v0, brake = s.brake, accelerate = s.accelerate;
  const auto nearest = [&](double t) { return t < v0 / brake ? v0 * t - 0.5 * brake * t * t : 0.5 * v0 * v0 / brake; };
  const auto farthest = [&](double t) { return v0 * t + 0.5 * accelerate * t * t; };
  for (std::size_t k = 0; k < s.times; ++k) {
    const double t = k * c.time_step_s;
    const double from = nearest(std::max(0.0, t - c.time_step_s));
    const double to = farthest(t + c.time_step_s) + c.speed.clearance_m + c.station_step_m;
    const auto first = static_cast<std::size_t>(std::max(0.0, std::floor(from / c.station_step_m) - 1.0));
    const std::size_t last =
        std::min({stations, map.staticLimit(), static_cast<std::size_t>(std::ceil(to / c.station_step_m)) + 2});
    for (std::size_t j = first; j < last; ++j) {
      if (s.future.collidesMoving(cand.path[j], s.t0 + t, fastest[j])) {
        map.block(k, j);
        out.clear = false;
      }
    }
  }
  return out;
}

// One candidate: its path, map, speed profile and cost (none where its
// changes do not fit or no profile leaves its start), and whether its map
// was clear.
struct Evaluation {
  std::optional<LaneCandidate> candidate;
  bool clear = false;
};

Evaluation evaluate(const Setting& s, double settle, bool returns, bool sharp) {
  const LanePlannerConfig& c = s.c;
  Evaluation out;
  const std::optional<Lateral> lateral = lateralOf(s, settle, returns, sharp);
  if (!lateral) return out;
  LaneCandidate cand;
  cand.offset = settle;
  cand.returns = returns;
  cand.ends_at_stop = s.to_stop;
  cand.settled_at_s = s.f.s + lateral->first.length;
  std::vector<double> along;  // the reference's arc (from the car's) at each station
  samplePath(s, *lateral, cand, along);
  CandidateMap m = mapOf(s, *lateral, cand, along);
  out.clear = m.clear;
  // The stop is the path's end (its last station may be nearer than a station step).
  double path_length = 0.0;
  for (std::size_t j = 1; j < cand.path.size(); ++j) {
    path_length += (cand.path[j].translation() - cand.path[j - 1].translation()).norm();
  }
  const std::optional<double> stop_s = s.to_stop ? std::optional<double>(path_length) : std::nullopt;
  auto profile = searchSpeedProfile(m.map, s.v0, s.a0, stop_s, c.speed, s.p.max_acceleration, s.p.max_deceleration);
  if (!profile) return out;
  cand.profile = std::move(*profile);
  // Progress is along the reference, not the candidate's own arc (a swerve
  // is longer, and gets no further along the route).
  const double end = cand.profile.endS() / c.station_step_m;
  const std::size_t j = std::min(along.size() - 1, static_cast<std::size_t>(end));
  const double u = j + 1 < along.size() ? end - static_cast<double>(j) : 0.0;
  const double progress = j + 1 < along.size() ? along[j] + u * (along[j + 1] - along[j]) : along[j];
  cand.profile.cost += c.speed.progress_weight * (cand.profile.endS() - progress);
  // Standing with the body in the other half of a two-way lane (where
  // the lane's centre is right of the drivable middle): what comes the
  // other way is then stood in front of, and the car boxed in.
  double place_cost = m.place_cost;
  for (const SpeedProfile::Sample& q : cand.profile.samples) {
    if (q.v > c.standing_speed) continue;
    const std::size_t jq = std::min(along.size() - 1, static_cast<std::size_t>(std::lround(q.s / c.station_step_m)));
    const ReferencePath::Point at = s.ref.at(s.f.s + along[jq]);
    if (at.left_m <= at.right_m + 1e-6) continue;
    const double intrusion = lateral->value(along[jq]) + s.half_body - 0.5 * (at.left_m - at.right_m);
    if (intrusion > 0.0) place_cost += c.oncoming_standing_weight * intrusion * c.time_step_s;
  }
  const double change = std::isfinite(s.last_offset) ? std::abs(settle - s.last_offset) : 0.0;
  cand.cost = cand.profile.cost + c.offset_weight * std::abs(settle) + c.change_weight * change + place_cost +
              cutShortCost(cand.profile, s.horizon_s, c.cut_short_cost);
  out.candidate = std::move(cand);
  return out;
}

}  // namespace

LanePlanner::LanePlanner(const VehicleModel& model, const FutureModel& future, LanePlannerConfig config)
    : model_(model), future_(future), config_(std::move(config)) {}

std::vector<LaneCandidate> LanePlanner::plan(const VehicleState& start, double t0, double horizon_s,
                                             const ReferencePath& ref, double from_s, std::optional<LaneStop> stop,
                                             double max_speed, double a0) const {
  std::vector<LaneCandidate> out;
  if (ref.empty() || horizon_s <= 0.0) return out;
  const LanePlannerConfig& c = config_;
  const VehicleParams& p = model_.params();
  Setting s{c, p, future_, ref, ref.project(start.pose(), std::max(0.0, from_s - 2.0), 20.0), start.pose(), t0, horizon_s,
            max_speed, a0, std::max(0.0, start.speed)};
  s.slope0 = std::tan(std::clamp(s.f.heading_error, -0.8, 0.8));
  s.transition = std::max(c.min_transition_m, c.transition_time_s * s.v0);
  s.sharpest = c.sharp_curvature_share * std::tan(p.max_steering_angle) / p.wheelbase;
  // How far the candidates reach: what the car could drive within the horizon, and its length.
  s.reach = std::min(ref.length() - s.f.s, max_speed * horizon_s + p.length);
  s.stop = stop;
  s.to_stop = stop.has_value() && stop->s - s.f.s <= s.reach + 1e-6;
  if (s.to_stop) s.reach = std::max(0.0, stop->s - s.f.s);
  s.half_body = 0.5 * p.width;
  // Close to a stop there is no room to settle elsewhere: only the stop's line.
  s.room_before_stop = s.reach - c.stop_straight_m;
  s.near_stop = s.to_stop && s.room_before_stop < 2.0 * s.transition;
  s.times = static_cast<std::size_t>(std::floor(horizon_s / c.time_step_s + 1e-9)) + 1;
  const auto [least_a, most_a] = std::minmax_element(c.speed.accelerations.begin(), c.speed.accelerations.end());
  s.accelerate = std::max(p.max_acceleration, *most_a);
  s.brake = std::max({p.max_deceleration, -*least_a, 1e-3});
  s.last_offset = last_offset_;
  s.last_settled_at_s = last_settled_at_s_;
  const std::vector<double> offsets = candidateOffsets(s);

  // The first candidate with nothing in its way ends the search, since every
  // farther one pays more for its offset and goes no farther; so does the
  // budget of `max_profiles` (the last cycle's is tried all the same).
  bool clear_found = false;
  std::size_t evaluated = 0;
  // The gentle changes first; the sharp ones only when no gentle one gets
  // the car on without a yield.
  bool gentle_goes_on = false;
  // In the other half of a two-way lane, an offset is also tried as a pass:
  // held for `pass_hold_m`, then back to the lane's centre.
  const ReferencePath::Point here = ref.at(s.f.s);
  const bool two_way_here = here.left_m > here.right_m + 1e-6;
  const double other_half = 0.5 * (here.left_m - here.right_m);  // where the other half of the lane begins
  for (const bool sharp : {false, true}) {
    if (sharp && gentle_goes_on) break;
    for (const bool returns : {false, true}) {
      for (const double settle : offsets) {
        if (returns && (s.to_stop || !two_way_here || settle + s.half_body <= other_half)) continue;
        const bool is_last_offset = std::isfinite(last_offset_) && std::abs(settle - last_offset_) < 1e-6 && !returns;
        if (clear_found && !is_last_offset) continue;
        // A sharp change only where it is sharper than the gentle one.
        if (sharp && s.changeLength(settle - s.f.d, true) >= s.changeLength(settle - s.f.d, false) - 0.5) continue;
        if (evaluated >= c.max_profiles && !is_last_offset) continue;  // the budget spent
        ++evaluated;
        Evaluation e = evaluate(s, settle, returns, sharp);
        clear_found = clear_found || e.clear;
        if (!e.candidate) continue;
        const SpeedProfile& profile = e.candidate->profile;
        gentle_goes_on = gentle_goes_on || (!sharp && !profile.yields && profile.samples.back().v > 0.0);
        out.push_back(std::move(*e.candidate));
      }
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const LaneCandidate& a, const LaneCandidate& b) {
    if (a.cost != b.cost) return a.cost < b.cost;
    return std::abs(a.offset) < std::abs(b.offset);
  });
  return out;
}

std::vector<LaneWaypoint> laneWaypoints(const LaneGraph& lanes, const std::vector<Waypoint>& itinerary,
                                        double default_width_m) {
  std::vector<LaneWaypoint> out;
  const auto& nodes = lanes.nodes();
  for (std::size_t i = 0; i < itinerary.size(); ++i) {
    const Waypoint& w = itinerary[i];
    LaneWaypoint lw{w.pose, w.speed_limit, default_width_m, 0.0};
    // The lane of the segment the waypoint begins (the last: ends), by its
    // middle: a waypoint on a node lies on every edge that meets there.
    Vec2 at = w.pose.translation();
    if (i + 1 < itinerary.size()) {
      at = 0.5 * (at + itinerary[i + 1].pose.translation());
    } else if (i > 0) {
      at = 0.5 * (at + itinerary[i - 1].pose.translation());
    }
    double best = std::numeric_limits<double>::infinity();
    for (const LaneGraph::Edge& e : lanes.edges()) {
      const Vec2 a = nodes[e.from].position, ab = nodes[e.to].position - a;
      if (ab.squaredNorm() < 1e-12 || ab.normalized().dot(w.pose.direction()) < std::cos(M_PI / 4)) continue;
      const double u = std::clamp((at - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      const double dist = (a + u * ab - at).norm();
      if (dist > 0.5 * e.width || dist >= best) continue;
      best = dist;
      lw.width = e.width;
      const bool two_way = std::any_of(lanes.outgoing(e.to).begin(), lanes.outgoing(e.to).end(),
                                       [&](std::size_t r) { return lanes.edges()[r].to == e.from; });
      lw.keep_right_m = two_way ? 0.25 * e.width : 0.0;
    }
    out.push_back(lw);
  }
  return out;
}

}  // namespace avp::car
