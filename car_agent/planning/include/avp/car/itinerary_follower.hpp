#pragma once

#include <optional>
#include <vector>

#include "avp/car/partial_motion_planner.hpp"

namespace avp::car {

// Picks the planner's local goal along an itinerary (docs/design.md, PMP
// driver and trajectory tracker): the point `lookahead_m` ahead of the
// car's projection on the itinerary, and the final goal once that is within
// reach. Progress along the itinerary never goes back, so a loop in it is
// followed in order. From waypoint `precise_from` on (a parking manoeuvre),
// the lookahead shrinks to `precise_lookahead_m` and the local goals carry
// the path's heading.
class ItineraryFollower {
 public:
  ItineraryFollower(std::vector<Pose2> itinerary, PlanGoal final_goal, double lookahead_m = 8.0,
                    std::size_t precise_from = static_cast<std::size_t>(-1), double precise_lookahead_m = 3.0);

  PlanGoal localGoal(const Pose2& car);
  // The same, for a car whose speed and time are known: a car that has
  // stood still for `stuck_s` short of the goal (a manoeuvre gone wrong) is
  // sent back along the itinerary by `retreat_m` (the planner reverses to
  // get there), then resumes.
  PlanGoal localGoal(const VehicleState& car, double now);
  bool retreating() const { return retreat_.has_value(); }
  // Local goals along the aisle (not the manoeuvre's, not the final goal)
  // carry the itinerary near the car as their corridor (PlanGoal), this
  // wide each side; 0: none.
  void setCorridor(double half_width_m) { corridor_half_width_ = half_width_m; }
  // The car's projection has reached the precise part (the manoeuvre).
  bool inPrecisePart() const { return progress_ >= precise_arc_; }
  const PlanGoal& finalGoal() const { return final_; }
  double remaining() const;  // m along the itinerary from the car's projection to its end

 private:
  std::vector<Pose2> points_;
  std::vector<double> arc_;  // arc length at each point
  PlanGoal final_;
  double lookahead_;
  double precise_arc_;  // arc length where the precise part begins
  double precise_lookahead_;
  double progress_ = 0.0;
  double stuck_s_ = 3.0;
  double retreat_m_ = 3.0;
  double standing_since_ = -1.0;
  std::optional<PlanGoal> retreat_;
  double retreat_until_ = 0.0;
  double corridor_half_width_ = 0.0;

  PlanGoal at(double arc, bool precise) const;
};

}  // namespace avp::car
