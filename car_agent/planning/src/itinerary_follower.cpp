#include "avp/car/itinerary_follower.hpp"

#include <algorithm>
#include <limits>

namespace avp::car {

ItineraryFollower::ItineraryFollower(std::vector<Pose2> itinerary, PlanGoal final_goal, double lookahead_m,
                                     std::size_t precise_from, double precise_lookahead_m)
    : points_(std::move(itinerary)), final_(final_goal), lookahead_(lookahead_m), precise_lookahead_(precise_lookahead_m) {
  points_.push_back(final_.pose);
  arc_.assign(points_.size(), 0.0);
  for (std::size_t i = 1; i < points_.size(); ++i) {
    arc_[i] = arc_[i - 1] + (points_[i].translation() - points_[i - 1].translation()).norm();
  }
  precise_arc_ = precise_from < points_.size() ? arc_[precise_from] : arc_.back() + 1.0;
  if (final_.heading_matters) final_.max_speed = std::min(final_.max_speed, 1.0);
}

double ItineraryFollower::remaining() const { return arc_.back() - progress_; }

PlanGoal ItineraryFollower::localGoal(const Pose2& car) {
  // The projection: the nearest point of the segments from the current
  // progress on (a few metres back are allowed, the car may have been pushed back).
  double best = std::numeric_limits<double>::infinity(), best_arc = progress_;
  for (std::size_t i = 0; i + 1 < points_.size(); ++i) {
    if (arc_[i + 1] < progress_ - 3.0) continue;
    const Vec2 a = points_[i].translation(), b = points_[i + 1].translation();
    const Vec2 ab = b - a;
    const double len = ab.norm();
    const double s = len > 0 ? std::clamp((car.translation() - a).dot(ab) / (len * len), 0.0, 1.0) : 0.0;
    const double d = (a + s * ab - car.translation()).norm();
    if (d < best) {
      best = d;
      best_arc = arc_[i] + s * len;
    }
    if (arc_[i] > progress_ + 2.0 * lookahead_) break;  // far enough ahead
  }
  progress_ = std::max(progress_, best_arc);
  const bool precise = progress_ + lookahead_ >= precise_arc_;
  const double target = precise ? std::max(precise_arc_, progress_ + precise_lookahead_) : progress_ + lookahead_;
  if (target >= arc_.back()) return final_;
  return at(target, precise);
}

PlanGoal ItineraryFollower::at(double target, bool precise) const {
  target = std::clamp(target, 0.0, arc_.back());
  auto it = std::upper_bound(arc_.begin(), arc_.end(), target);
  if (it == arc_.end()) --it;
  const std::size_t i = static_cast<std::size_t>(it - arc_.begin()) - 1;
  const double s = (target - arc_[i]) / std::max(1e-9, arc_[i + 1] - arc_[i]);
  const Vec2 p = points_[i].translation() + s * (points_[i + 1].translation() - points_[i].translation());
  PlanGoal g;
  g.pose = Pose2(p.x(), p.y(), points_[i + 1].heading());
  g.heading_matters = precise;
  g.tolerance_m = precise ? 0.6 : 1.0;
  g.tolerance_rad = 0.35;
  if (precise) g.max_speed = 1.0;
  if (!precise && corridor_half_width_ > 0.0) {
    // The itinerary from a little behind the car's projection to past the goal.
    std::vector<Vec2> line;
    for (std::size_t k = 0; k < points_.size(); ++k) {
      if (arc_[k] >= progress_ - 10.0 && arc_[k] <= target + 10.0) line.push_back(points_[k].translation());
    }
    if (line.size() >= 2) {
      g.corridor = Polyline(std::move(line));
      g.corridor_half_width_m = corridor_half_width_;
    }
  }
  return g;
}

}  // namespace avp::car

namespace avp::car {

PlanGoal ItineraryFollower::localGoal(const VehicleState& car, double now) {
  const PlanGoal ahead = localGoal(car.pose());
  if (retreat_) {
    const bool there = (car.pose().translation() - retreat_->pose.translation()).norm() <= retreat_->tolerance_m;
    if (!there && now < retreat_until_) return *retreat_;
    retreat_.reset();
    standing_since_ = -1.0;
  }
  const bool at_goal = (car.pose().translation() - final_.pose.translation()).norm() <= final_.tolerance_m;
  if (std::abs(car.speed) > 0.05 || at_goal) {
    standing_since_ = -1.0;
    return ahead;
  }
  if (standing_since_ < 0.0) standing_since_ = now;
  if (now - standing_since_ < stuck_s_) return ahead;
  PlanGoal back = at(progress_ - retreat_m_, true);
  back.tolerance_m = 0.8;
  back.tolerance_rad = 0.4;
  retreat_ = back;
  retreat_until_ = now + 8.0;
  return back;
}

}  // namespace avp::car
