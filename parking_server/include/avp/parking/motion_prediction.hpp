#pragma once

#include <span>
#include <vector>

#include "avp/parking/motion_filter.hpp"

namespace avp::parking {

struct MotionPredictionConfig {
  double step_s = 0.5;          // the model's step: observations are this far apart
  int steps = 10;               // predicted points, one per step (5 s)
  double speed_window_s = 4.0;  // the object's speed: mean of its 1 s chords over this much of the past
  // ...leaving out the chords slower than this (m/s) while its last one is
  // at least as fast: a walker who paused walks on at their own pace, not
  // at its mean with the pause (a lower 5 s ADE on bench/motion_eval's
  // plaza walks; the car park's walkers, who never pause, the same at 0.6
  // and worse at 0.9).
  double walking_speed_mps = 0.6;
  int position_average = 3;     // the object is where the mean of its last observations says (noise)
  double mass = 0.99;           // hypotheses taken, heaviest first, until this share of the belief
  std::size_t max_hypotheses = 64;
  double smoothing_m = 1.0;     // m along a route: its smoothing kernel's standard deviation (0: none)
  double smoothing_spacing_m = 0.5;
  double goal_reach_m = 3.0;    // a route that ends this near its goal ends there (the object stops)
  // A route heading off the object's motion by angle counts exp(kappa (cos
  // - 1)). 2 rather than 4 with journeys: a lower 5 s ADE in
  // bench/motion_eval (1 and 8 worse).
  double direction_kappa = 2.0;
  double spread_growth = 0.1;   // m per s of doubt on top of the mixture's scatter
};

struct PredictedPoint {
  Vec2 mean;
  double spread;  // m: sqrt of the expected squared distance from the mean
};

// Where the object will be every step_s up to steps * step_s. Each (goal,
// state) hypothesis of the filter is a route: where the walkers bound for
// that goal who were in that state went on, as the model learnt it (those
// who made the object's journey, from the goal it came from, where enough
// of them were seen there; their mean onward path, measured from where each crossed the state's centroid,
// started where the object crosses it), or, where the model has no such
// path, the mean path the transitions without their self-loops lead along
// (the model says where, not when), moved onto the object and smoothed. It
// is travelled at the object's own recent speed — the self-loops' dwell
// times would spread the mass of a walker who keeps going and make it
// lag. A route that ends at its goal (where the walkers stopped) ends there;
// one the model cannot continue short of its goal goes on straight. A route
// that heads away from the object's motion counts less, and so does the
// whole model where the object is far from every state it knows; what they
// lose goes to constant velocity, the mixture's last component. The
// prediction is the mixture's mean with its spread.
std::vector<PredictedPoint> predictMotion(const MotionFilter& filter, const MotionPredictionConfig& config = {});

// The object's speed as predictMotion takes it (m/s).
double recentSpeed(std::span<const Vec2> observations, const MotionPredictionConfig& config);

}  // namespace avp::parking
