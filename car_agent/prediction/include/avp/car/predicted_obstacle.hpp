#pragma once

#include <string>
#include <vector>

#include "avp/geometry/pose2.hpp"
#include "avp/vehicle/vehicle_params.hpp"

// What perception predicts and planning checks against: a shape as discs,
// and something that moves with where it will be. Its own target
// (avp_car_prediction) so that perception need not include the planner.
namespace avp::car {

// Discs covering a shape: what turns every collision check into distances
// of points.
struct DiscCover {
  std::vector<Vec2> centres;   // in the body frame
  std::vector<double> radii;   // one per centre
  double bound = 0.0;          // radius of a circle around the body origin holding every disc

  // A box of `length` x `width` whose centre is `centre_ahead` in front of
  // the body origin. Two large discs at the ends, centred `end_inset` from
  // each end (they reach past the end by sqrt(e^2 + w^2/4) - e and past the
  // sides by sqrt(e^2 + w^2/4) - w/2), and small ones between them (at most
  // 0.9 m apart: they reach past the sides by a few centimetres). `margin`
  // is added to every radius.
  static DiscCover ofBox(double length, double width, double centre_ahead, double end_inset, double margin);
  static DiscCover ofDisc(double radius);
};

// The car's cover: rear-axle frame, ends inset 0.45 m (for the default car
// five discs of 1.006 m: 0.56 m past the bumpers, 0.11 m past the sides:
// slim enough to enter a place between two parked cars), `margin` of
// safety added.
DiscCover carCover(const VehicleParams& params, double margin, double end_inset = 0.45);

struct TimedPose {
  double t;  // s, absolute
  Pose2 pose;
};

// Something that moves, and where it will be: a path of timed poses
// (linearly interpolated, standing at its ends), a body of discs, and an
// uncertainty that grows with time after `since` (the prediction's time).
struct PredictedObstacle {
  std::string id;
  DiscCover body;
  std::vector<TimedPose> path;  // times strictly increasing
  double since = 0.0;
  double spread = 0.0;       // m at `since`
  double spread_rate = 0.0;  // m/s
  // Where it is at t, and the speed bound between path samples.
  Pose2 poseAt(double t) const;
  // Where it is at t without the heading (the same point as poseAt's): what
  // the distance bounds need, which rule out most obstacles before their
  // heading's angle and sine and cosine are worth computing.
  Vec2 positionAt(double t) const;
  double spreadAt(double t) const { return spread + spread_rate * std::max(0.0, t - since); }
};

}  // namespace avp::car
