#pragma once

#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "avp/car/itinerary_follower.hpp"
#include "avp/car/place_manoeuvres.hpp"
#include "avp/car/pmp_driver.hpp"

namespace avp::car {

struct NavigatorConfig {
  // On: along the lanes the lane planner drives (PmpDriver::cycleOnLane);
  // the control planner only where the car is off every lane: its rear
  // axle `off_lane_m` beyond where the drivable width leaves its body room,
  // or `off_lane_rad` off the lane's heading. Off (the default, until the
  // lane planner is as safe on every scenario family: docs/performance.md):
  // the control planner everywhere.
  bool lane_planning = false;
  LaneDrivingConfig lane{};
  double off_lane_m = 0.5;
  double off_lane_rad = 0.8;
  // The reference's corners are arcs of this factor of the least turning radius.
  double lane_radius_factor = 1.2;
  // The reference runs on along its last lane to abreast of its end (a
  // stop) when that lies more than this ahead of the last waypoint.
  double lane_end_min_m = 0.25;
  // An itinerary given as poses only: this drivable width about it.
  double default_lane_width_m = 3.0;
  double lookahead_m = 8.0;
  // Along the aisle the car's rear axle keeps within this of the itinerary
  // (or comes no farther from it): not through a row of empty places. 0:
  // off, the default until a width is shown to help.
  double corridor_half_width_m = 0.0;
  // A Reeds-Shepp manoeuvre changes curvature at once; the steering cannot: slowly.
  double manoeuvre_speed = 0.5;
  // The least room a manoeuvre keeps, as the model's speed margin at that speed.
  double manoeuvre_min_room = 0.08 * 0.5;
  double arrived_speed = 0.2;  // m/s: at the goal and slower than this is arrived
  // The driver's tracker, and how far off what was committed the car may
  // get before the driver starts again from where it is.
  TrajectoryTrackerConfig tracker{};
  // How manoeuvres and remedies, geometric paths, are turned into trajectories.
  PathFollowingConfig path_following{};
  // Reeds-Shepp and Dubins paths (manoeuvres, joins, remedies) are sampled
  // every this many metres.
  double path_step_m = 0.25;
  // The way out of a place keeps no less room than where the car stands,
  // less this (sliding along a neighbour), and is driven slower where it has
  // less room than the speed's margin: at `exit_room_share` of the speed
  // whose margin is its room, and no slower than `exit_min_speed`.
  double exit_room_slack_m = 0.01;
  double exit_room_share = 0.9;
  double exit_min_speed = 0.1;  // m/s
  // Within this factor of the way out's tolerances the car is out: the rest
  // is the planner's (a path of a few centimetres is no path to commit).
  double nearly_out_factor = 2.0;
  // On the manoeuvre's part of the itinerary or within `retry_within_m` of
  // the place's goal, and no 0.1 m nearer it for `retry_after_s`: back out
  // to the manoeuvre's start and try again — when nothing moving is within
  // `retry_clear_m`.
  double retry_within_m = 5.0;
  double retry_after_s = 5.0;
  double retry_clear_m = 4.0;
  double retry_min_gain_m = 0.1;
  // Stalled within `square_up_within_m` of the place's goal, within
  // `square_up_within_rad` of its heading and `square_up_beside_m` or more
  // beside its line: first back out straight along the place onto its
  // middle line (each of these distances in turn) and drive in again (out
  // forward and in reverse, for a place entered tail first).
  double square_up_within_m = 3.5;
  double square_up_within_rad = 0.35;
  double square_up_beside_m = 0.2;
  std::vector<double> square_up_back_m{3.0, 4.0, 2.0};
  // Then (or where that does not apply) back up each of these distances,
  // straight or on full lock either way, and go in forward from there.
  std::vector<double> shunt_back_m{1.0, 1.5, 2.0, 2.5, 3.0, 3.5};
  // ...on paths of this factor of the least turning radius: wider than the
  // least turn, so that the steering's lag has room to catch up.
  double shunt_radius_factor = 1.2;
  // Along the itinerary, no 0.2 m of progress for this long with nothing
  // moving near: a Reeds-Shepp path (cusps allowed) to the local goal.
  double unstick_after_s = 8.0;
  double unstick_min_gain_m = 0.2;
  double unstick_radius_factor = 1.02;  // of the least turning radius
  // Stalled this long along the itinerary with people about, the Reeds-Shepp
  // remedy goes ahead all the same: near a crowd's path (the drop-off's
  // door) someone is always within `retry_clear_m`, and waiting got the car
  // nowhere. Its path is committed only where the model of the future finds
  // it free. So does the retry into a place (backing out to try again),
  // since walkers no longer step into a car that moves.
  double crowd_patience_s = 30.0;
  // The manoeuvre is planned again (with what the car has seen of the
  // place's neighbours) once the car is this near the place (0: never).
  double refresh_within_m = 10.0;
  // A car this near the manoeuvre's path and its heading drives the rest
  // of the manoeuvre as a path (forward only) from where it is.
  double join_within_m = 1.0;
  double join_within_rad = 0.35;
  // A car this near the manoeuvre's start and its heading drives to the
  // place on a forward (Dubins) path from where it is, when no Reeds-Shepp
  // path without a cusp will do.
  double join_start_within_m = 3.0;
  double join_start_within_rad = 0.6;
  // A car this near the manoeuvre's start and on its heading (or backing
  // out to it) joins the manoeuvre from where it stands.
  double at_start_m = 0.8;
  double at_start_rad = 0.15;
  // A join (and a shunt's way in) at most this factor of the manoeuvre's
  // length: a longer one turns tighter and ends against a neighbour.
  double join_max_length_factor = 1.6;
  // At rest with the whole footprint within the place's markings grown by
  // this (the lines' width) and square to them is parked too.
  double lines_margin_m = 0.1;
};

// Whether a quantity that should fall (a distance to go) still does: its
// best value, and since when it has not fallen by the gain asked.
class ProgressWatch {
 public:
  void observe(double value, double now, double min_gain);
  double stalledFor(double now) const { return now - since_; }
  // A new quantity: the next observation is progress.
  void forget() { best_ = std::numeric_limits<double>::infinity(); }
  // After a remedy: forget, and count the stall from now.
  void restart(double now);

 private:
  double best_ = std::numeric_limits<double>::infinity();
  double since_ = 0.0;
};

// Where the car is in a drive.
enum class NavPhase { kIdle, kLeaving, kDriving, kManoeuvring, kArrived };

// A drive to a destination, in PMP cycles (docs/design.md, Navigator): out of
// the place the car stands in (a Reeds-Shepp path, reversing), along an
// itinerary (the planner toward local goals), and into a place (the
// planner to the start of a Reeds-Shepp manoeuvre, which is then driven as
// a path while the model of the future finds it free). A stop brakes along
// the first free escape and stands.
class Navigator {
 public:
  Navigator(const VehicleModel& model, const FutureModel& future, PmpConfig pmp = {}, NavigatorConfig config = {});

  // Along `itinerary` (its last pose's heading: the way the car drives
  // along the aisle there) and into `place`: along the lanes to the start
  // of the manoeuvre into it, stopping there.
  void toPlace(const std::vector<LaneWaypoint>& itinerary, const Place& place);
  // Along `itinerary` to `goal`, stopping there; first out of `from_place`
  // when the car stands in it at `parked`.
  void toPose(const std::vector<LaneWaypoint>& itinerary, const PlanGoal& goal, const Place* from_place = nullptr,
              const Pose2& parked = {});
  // The same for itineraries of poses only: the lanes `default_lane_width_m`
  // wide, limited by the planner's top speed.
  void toPlace(const std::vector<Pose2>& itinerary, const Place& place);
  void toPose(const std::vector<Pose2>& itinerary, const PlanGoal& goal, const Place* from_place = nullptr,
              const Pose2& parked = {});
  // Those lanes: what an itinerary of poses only is taken to be.
  std::vector<LaneWaypoint> lanesOf(const std::vector<Pose2>& itinerary) const;
  // Brake (ICS-safe) and stand, until a destination is given again.
  void stop(const VehicleState& ego, double now);
  // Stand where the car is (after a stop, or arrived): keep the destination, plan again.
  void resume() { stopped_ = false; }

  void cycle(const VehicleState& ego, double now);
  VehicleControl command(const VehicleState& ego, double now) const;

  NavPhase phase() const { return phase_; }
  bool stopped() const { return stopped_; }
  double remaining() const { return follower_ ? follower_->remaining() : 0.0; }
  const PlanGoal& finalGoal() const { return final_; }
  const std::optional<PlaceEntry>& entry() const { return entry_; }
  ItineraryFollower* follower() { return follower_ ? &*follower_ : nullptr; }
  int retries() const { return retries_; }
  // The reference along the lanes, where on it the car is, and its stop.
  const ReferencePath& reference() const { return reference_; }
  double laneProgress() const { return lane_s_; }
  const std::optional<LaneStop>& laneStop() const { return lane_stop_; }
  // Cycles driven by the control planner while the car was off every lane
  // (those it drove on the lane are PmpDriver::Stats::lane_fallbacks).
  long controlFallbacks() const { return control_fallbacks_; }
  int unsticks() const { return unsticks_; }
  // The last remedy tried (backing out to retry, the manoeuvre from where
  // the car stands, the Reeds-Shepp unstick) and what the driver's check of
  // its path found: for the logs, when a car stands for long.
  struct Remedy {
    double t = -1.0;           // when (-1: none yet)
    const char* what = "";
    PmpDriver::PathCheck check;
  };
  const Remedy& lastRemedy() const { return last_remedy_; }
  const PmpDriver& driver() const { return *driver_; }
  PmpDriver& driver() { return *driver_; }

 private:
  // The entry into place_ from `itinerary`, and the follower along them.
  void planEntry(const std::vector<Pose2>& itinerary);
  bool withinTheLines(const VehicleState& ego) const;
  // The reference along lanes_ up to abreast of `stop`, and its stop there
  // (LaneStop::squeeze: a manoeuvre's start, not a goal).
  void planReference(const Pose2& stop, bool squeeze);
  // Where the car is along the reference; whether it is on the lane there.
  bool onLane(const VehicleState& ego);
  // Near enough the end of the way out of the place (exit_) to leave the rest to the planner.
  bool nearlyOut(const VehicleState& ego) const;
  // The way out of leaving_'s place (exit_, if one keeps the room) and the follower along it and itinerary_.
  bool planExit();
  ClearanceAt standingClearance() const;
  void refreshEntry(const VehicleState& ego);
  // One cycle's phases: out of the place (true once out, to drive on in the
  // same cycle), along the itinerary and into the place with the remedies.
  bool leave(const VehicleState& ego, double now);
  void driveOn(const VehicleState& ego, double now);
  void retryEntry(const VehicleState& ego, double now, bool alone);
  void unstick(const VehicleState& ego, double now, const PlanGoal& goal, bool alone);
  void joinManoeuvre(const VehicleState& ego, double now);

  const VehicleModel& model_;
  const FutureModel& future_;
  NavigatorConfig config_;
  std::optional<Place> place_;
  std::vector<Pose2> itinerary_;
  std::vector<LaneWaypoint> lanes_;  // the itinerary with its lanes' attributes
  ReferencePath reference_;
  std::optional<LaneStop> lane_stop_;
  double lane_s_ = 0.0;
  bool lane_s_known_ = false;
  long control_fallbacks_ = 0;
  bool entry_refreshed_ = false;
  std::unique_ptr<PmpDriver> driver_;
  std::optional<ItineraryFollower> follower_;
  std::optional<PlaceEntry> entry_;  // into the destination place
  std::optional<PlaceEntry> exit_;   // out of the place the car stands in
  struct Leaving {
    Place place;        // the car stands in it
    // Where the way out starts: where the car stood when the drive was
    // given, or when the way out was cut short.
    Pose2 parked;
    double since;       // since when it has stood without a way out it could drive (-1: it has one)
  };
  std::optional<Leaving> leaving_;
  PlanGoal final_;
  NavPhase phase_ = NavPhase::kIdle;
  bool stopped_ = false;
  bool exit_committed_ = false;
  ProgressWatch to_place_;  // the distance to the place's goal
  int retries_ = 0;
  ProgressWatch along_;     // what is left of the itinerary
  int unsticks_ = 0;
  bool retrying_ = false;  // backing out to the manoeuvre's start
  Remedy last_remedy_;
  // The square-up remedy (NavigatorConfig::square_up_within_m), when the car is where it applies.
  bool squareUp(const VehicleState& ego, double now);
  // How many poses of `path` keep the manoeuvres' room from what stands
  // (manoeuvre_min_room, or less where the entry's manoeuvre or the path's
  // first pose has less): all of them, or the index of the first that does not.
  std::size_t roomyFor(const std::vector<Pose2>& path) const;
  // The shunt remedy (NavigatorConfig::shunt_back_m).
  bool shunt(const VehicleState& ego, double now);
  // Commits `path` through the driver, and keeps what its check found as the last remedy.
  bool tryRemedy(const char* what, const std::vector<Pose2>& path, const VehicleState& ego, double now);
};

}  // namespace avp::car
