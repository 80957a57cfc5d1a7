#pragma once

#include <limits>
#include <memory>
#include <optional>

#include "avp/car/ics_checker.hpp"
#include "avp/geometry/polyline.hpp"

namespace avp::car {

struct PmpConfig {
  double cycle_s = 0.1;        // delta_c
  double edge_s = 0.4;         // epsilon: duration of one constant control on a tree edge
  double check_step_s = 0.05;  // samples of an edge checked for collision
  double horizon_s = 5.0;      // T_h: trajectories (and their braking) end within it
  double goal_bias = 0.15;
  // Half side of the square the tree samples, around the start: what the car
  // can reach within the horizon, and a little more (a sample out of reach
  // only wears out the nodes at the tree's frontier).
  double window_m = 12.0;
  double max_speed = 2.0;      // m/s: below the car's own bound, for a car park
  // A budget: nodes added to the tree, or wall time. In lockstep mode only
  // nodes count (reproducible); 0 means no bound of that kind.
  long max_nodes = 0;
  double max_wall_s = 0.1;
  // With a node budget, a cycle also ends after this many directed samples
  // per budgeted node: a car boxed in (every sample fails) must not spend
  // seconds on a cycle.
  long max_attempts_per_node = 10;
  // The search out of a state the ICS check condemns (PartialPlan::
  // out_of_ics) may add this many times max_nodes: it is what stands
  // between the car and a collision, and it ends at its first way out. (A
  // boxed-in car may find none within a cycle's nodes, and is hit when what
  // boxes it in moves on.) Pinned by
  // Pmp.FromAStateTheCheckCondemnsItFindsAWayOutWhenThereIsOne.
  long escape_node_factor = 8;
  std::uint32_t seed = 1;      // with the plan's time, every search's random streams: the same inputs, the same plan
  // Off only for evaluations: nodes are then checked for collision along
  // their edge but not for ICS, and the fallback is plain braking.
  bool ics_check = true;
};

// Where the planner is heading this cycle: a point along the itinerary
// (position only), or the final pose in the place (position and heading).
struct PlanGoal {
  Pose2 pose;
  bool heading_matters = false;
  double tolerance_m = 1.0;
  double tolerance_rad = 0.15;
  // m/s: slower than the planner's own bound near a manoeuvre (tracking
  // errors grow with speed, and the room there is small).
  double max_speed = std::numeric_limits<double>::infinity();
  // Along the aisle: the car's rear axle stays within `corridor_half_width_m`
  // of this line (the itinerary), or gets no farther from it than it is
  // (so that a car outside it can always come back). Empty: anywhere. The
  // empty places beside an aisle are free space: a car held up in the aisle
  // would drive on through a row of places, and stand in the mouth of one
  // another car is swinging into. Pinned by
  // Pmp.ACorridorHoldsTheCarNearTheItinerary.
  Polyline corridor{};
  double corridor_half_width_m = 0.0;
};

// What a cycle found: the partial motion (from the start state to a node
// whose state is ICS-free) followed by that node's braking escape.
struct PartialPlan {
  Trajectory trajectory;    // the partial motion then the escape, 0.05 s samples
  double partial_end = 0.0; // time at which the partial motion ends and the escape begins
  double goal_distance = 0.0;
  bool reached = false;     // the partial motion ends within the goal's tolerance
  // The start was condemned by the check, and this is a way out of it: a
  // collision-free motion through condemned states to a free one, however
  // far from the goal (the driver takes it over what it has committed to,
  // whose end is condemned too).
  bool out_of_ics = false;
  long nodes = 0;           // nodes added to the tree this cycle
  long attempts = 0;        // directed samples tried (nodes + those no control could reach)
  double wall_s = 0.0;
};

// Partial Motion Planning (docs/design.md, Partial Motion Planning) on
// OMPL's control-based planning: the state is (x, y, theta) x (v, xi) x
// (t), time weighing nothing in the metric; RRT grows the tree with a
// directed control sampler that tries the nine constant controls {a_max, 0,
// a_min} x {gamma_max, 0, gamma_min} for one edge, closest end first, and
// keeps the first whose motion is collision-free and whose end state is
// ICS-free. Negative speeds (reverse gear) come from the same controls:
// braking through standstill.
class PartialMotionPlanner {
 public:
  PartialMotionPlanner(const VehicleModel& model, const FutureModel& future, PmpConfig config = {});
  ~PartialMotionPlanner();
  PartialMotionPlanner(const PartialMotionPlanner&) = delete;
  PartialMotionPlanner& operator=(const PartialMotionPlanner&) = delete;

  const PmpConfig& config() const { return config_; }
  PmpConfig& config() { return config_; }

  // One cycle from `start` at time `t0`: the best partial plan found within
  // the budget. From a start the check condemns, the first way out found
  // (PartialPlan::out_of_ics), or nothing when none was found within the
  // budget (then only braking is left: see IcsChecker::escape).
  std::optional<PartialPlan> plan(const VehicleState& start, double t0, const PlanGoal& goal);

  const IcsChecker& ics() const { return ics_; }
  IcsChecker& ics() { return ics_; }
  double icsMicrosMean() const;

 private:
  struct Ompl;
  const VehicleModel& model_;
  const FutureModel& future_;
  PmpConfig config_;
  IcsChecker ics_;
  std::unique_ptr<Ompl> ompl_;
};

// The distance of a state to a goal, as the planner measures it, and
// whether the goal is reached (within its tolerances).
double goalDistance(const PlanGoal& goal, const Pose2& pose);
bool goalSatisfied(const PlanGoal& goal, const Pose2& pose);

}  // namespace avp::car
