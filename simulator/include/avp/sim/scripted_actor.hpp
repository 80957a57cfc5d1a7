#pragma once

#include <optional>
#include <string>
#include <vector>

#include "avp/geometry/oriented_box.hpp"
#include "avp/time/clock.hpp"

namespace avp::sim {

// An actor that follows a timed path exactly and reacts to nothing (a car
// backing out, an oncoming car, a pedestrian crossing): what a planner
// evaluation needs for "exact predictions", since its future is known.
class ScriptedActor {
 public:
  enum class Kind { kPedestrian, kCar };
  struct Waypoint {
    TimeNs t;
    Vec2 position;
    std::optional<double> heading;  // rad; none: the direction of travel
  };

  ScriptedActor(std::string id, Kind kind, std::vector<Waypoint> waypoints, double length, double width,
                double radius);

  const std::string& id() const { return id_; }
  Kind kind() const { return kind_; }
  double radius() const { return radius_; }

  // Exact, at any time (before the first waypoint it stands at it, after the last likewise).
  Pose2 poseAt(TimeNs t) const;
  Vec2 velocityAt(TimeNs t) const;
  OrientedBox footprintAt(TimeNs t) const;

 private:
  std::size_t segmentAt(TimeNs t) const;

  std::string id_;
  Kind kind_;
  std::vector<Waypoint> waypoints_;
  double length_;
  double width_;
  double radius_;
};

}  // namespace avp::sim
