#pragma once

#include <limits>
#include <optional>
#include <vector>

#include "avp/car/distance_time_search.hpp"
#include "avp/car/future_model.hpp"
#include "avp/car/reference_path.hpp"
#include "avp/premises/lane_graph.hpp"
#include "avp/protocol/messages.hpp"
#include "avp/vehicle/vehicle_model.hpp"

namespace avp::car {

struct LanePlannerConfig {
  double station_step_m = 0.25;  // of the candidates' paths, and the distance-time map's stations
  double time_step_s = 0.2;      // of the distance-time map
  // Candidates settle this far apart sideways, within the drivable width
  // (the car's whole body inside it) and at most `max_offset_m` off the
  // lane's centre.
  double lateral_step_m = 0.5;
  double max_offset_m = 3.0;
  // A change of offset takes this long at the car's speed, and no less than
  // `min_transition_m` (a quintic in the offset: no jump in curvature).
  double transition_time_s = 3.0;
  double min_transition_m = 6.0;
  // ...and long enough that the offset changes by at most this per metre
  // (the heading off the lane's by atan of it): the body's corners swing
  // out by the heading, and a sharp return leaves the lane.
  double max_lateral_slope = 0.35;
  // Each offset is also tried by a sharp change, as short as this share of
  // the car's tightest curvature allows (and no shorter than
  // `min_sharp_transition_m`), where no gentle change gets on without a yield.
  double sharp_curvature_share = 0.6;
  double min_sharp_transition_m = 3.0;
  double stop_straight_m = 1.5;  // the last metres to a stop are on its line
  // The curve bounds the speed: v^2 |curvature| <= this (m/s^2).
  double max_lateral_acceleration = 0.8;
  // Cost: per metre off the lane's centre, per metre from the last cycle's
  // offset (the plan is warm-started), per square metre the body comes
  // within `static_clearance_m` of what stands, per metre of path.
  double offset_weight = 3.0;
  double change_weight = 2.0;
  double clearance_weight = 8.0;
  double static_clearance_m = 0.3;
  // Per metre of path, per metre a body corner is outside the drivable
  // width less `lane_margin_m` (what the car's tracking may be off by).
  double off_lane_weight = 400.0;
  double lane_margin_m = 0.15;
  // Per second standing (slower than `standing_speed`) and per metre the
  // body is in the other half of a two-way lane.
  double oncoming_standing_weight = 30.0;
  // A pass holds its offset this long before it turns back to the lane's centre.
  double pass_hold_m = 6.0;
  // A candidate whose speed profile was cut short (every state blocked
  // before the horizon) costs this more, times 2 less the share of the
  // horizon it lasts: it is taken only when nothing else is, and then the
  // one that lasts longest.
  double cut_short_cost = 1000.0;
  double standing_speed = 0.1;
  // The work budget of a plan: at most this many candidates get a speed
  // profile (in the order they are tried; the last cycle's offset besides),
  // so a cycle's time is bounded by construction, not by what the car meets.
  std::size_t max_profiles = 10;
  DistanceTimeSearchConfig speed{};
};

// A stop on the reference: at arc length s, d to its left, on its heading.
struct LaneStop {
  double s = 0.0;
  double d = 0.0;
  // A change onto the stop's line that does not fit before it is squeezed
  // into the room left (a manoeuvre's start: nearer is what the join needs),
  // or else kept no sharper than the sharp change (a goal: its heading holds).
  bool squeeze = false;
};

// One way along the lane: a path that settles at `offset` (and reaches the
// stop, when there is one), and its speed profile.
struct LaneCandidate {
  double offset = 0.0;
  bool returns = false;     // a pass: back to the lane's centre after the offset
  std::vector<Pose2> path;  // every station_step_m of arc from the start state
  bool ends_at_stop = false;
  // Where (the reference's arc) its change to `offset` ends: a later plan
  // for the same offset ends its change there too.
  double settled_at_s = std::numeric_limits<double>::quiet_NaN();
  SpeedProfile profile;
  double cost = 0.0;
};

// The lane planner (docs/design.md, Lane planner): path-velocity
// decomposition along a reference path. Candidates are lateral offsets
// joined to the car's state by smooth transitions; each gets the least-cost
// speed profile of a distance-time search against the model of the future
// (what moves, by time; what stands, by station), so that it yields to what
// will cross its path, passes before it where the margin allows, and stops
// exactly at a stop. Candidates come back best first; the same inputs give
// the same candidates.
class LanePlanner {
 public:
  LanePlanner(const VehicleModel& model, const FutureModel& future, LanePlannerConfig config = {});

  const LanePlannerConfig& config() const { return config_; }

  // From `start` (accelerating at `a0`) at t0 over `horizon_s`, along
  // `reference` from about `from_s` on, no faster than `max_speed`.
  std::vector<LaneCandidate> plan(const VehicleState& start, double t0, double horizon_s,
                                  const ReferencePath& reference, double from_s, std::optional<LaneStop> stop,
                                  double max_speed, double a0 = 0.0) const;
  // The candidate the driver committed: the next plan is measured from it,
  // and a candidate for the same offset ends its change where this one's
  // does: a change that starts flat, planned afresh each cycle, never gets
  // there (LanePlanner.AChangeOfOffsetPlannedAgainEachCycleGetsThere).
  void chose(const LaneCandidate& candidate) {
    last_offset_ = candidate.returns ? 0.0 : candidate.offset;
    last_settled_at_s_ = candidate.returns ? std::numeric_limits<double>::quiet_NaN() : candidate.settled_at_s;
  }
  void forget() {
    last_offset_ = std::numeric_limits<double>::quiet_NaN();
    last_settled_at_s_ = last_offset_;
  }

 private:
  const VehicleModel& model_;
  const FutureModel& future_;
  LanePlannerConfig config_;
  double last_offset_ = std::numeric_limits<double>::quiet_NaN();
  double last_settled_at_s_ = std::numeric_limits<double>::quiet_NaN();
};

// The lane attributes of an itinerary's waypoints from the premises' lane
// graph: each waypoint takes the width of the nearest lane edge running its
// way (within half that width; else `default_width_m`), and keeps to the
// right half of a two-way edge.
std::vector<LaneWaypoint> laneWaypoints(const LaneGraph& lanes, const std::vector<Waypoint>& itinerary,
                                        double default_width_m = 3.0);

}  // namespace avp::car
