#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "avp/geometry/oriented_box.hpp"
#include "avp/geometry/polygon.hpp"
#include "avp/geometry/polyline.hpp"
#include "avp/premises/lane_graph.hpp"

namespace avp {

// The domain model of a car park, built from a validated map file
// (common/proto/premises.proto documents each field). Headings in radians.

enum class PlaceKind { kStandard, kWide, kAccessible, kEv };

struct Place {
  std::string id;
  Pose2 pose;  // centre; heading the way a parked car faces
  double length = 5.0;
  double width = 2.5;
  PlaceKind kind = PlaceKind::kStandard;
  std::string approach_node;
  bool out_of_service = false;

  OrientedBox footprint() const { return {pose, length, width}; }
};

enum class ObstacleKind { kPillar, kKerb, kFixture };

struct Obstacle {
  std::string id;
  ObstacleKind kind = ObstacleKind::kPillar;
  Polygon shape;
  std::optional<OrientedBox> box;  // set when the map gave a box
};

struct Wall {
  std::string id;
  Polyline line;
  double thickness = 0.2;

  // One box per segment of the line, for collision checks.
  std::vector<OrientedBox> segments() const;
};

struct Zone {
  std::string id;
  OrientedBox area;
  std::string lane_node;
};

enum class ExitKind { kDoor, kLift, kStairs };

struct PedestrianExit {
  std::string id;
  ExitKind kind = ExitKind::kDoor;
  Vec2 position = Vec2::Zero();
};

struct WalkableArea {
  std::string id;
  Polygon area;
};

struct Crossing {
  std::string id;
  Polygon area;
};

struct InfrastructureSensor {
  std::string id;
  Pose2 pose;
  Polygon coverage;
  double rate_hz = 10.0;
  double position_sigma_m = 0.15;
  double detection_probability = 0.95;
  double false_alarm_rate_hz = 0.05;
  double latency_s = 0.05;
};

struct Premises {
  std::string id;
  std::string name;
  Eigen::AlignedBox2d bounds;
  std::vector<Place> places;
  LaneGraph lane_graph;
  std::vector<Obstacle> obstacles;
  std::vector<Wall> walls;
  Zone drop_off;
  Zone pick_up;
  std::vector<PedestrianExit> exits;
  std::vector<WalkableArea> walkable;
  std::vector<Crossing> crossings;
  std::vector<InfrastructureSensor> sensors;

  const Place* findPlace(std::string_view place_id) const;
  // What nothing drives or walks through: the walls (a box per segment)
  // and the fixed obstacles, as polygons.
  std::vector<Polygon> solids() const;
};

std::string_view toString(PlaceKind kind);
std::string_view toString(ObstacleKind kind);
std::string_view toString(ExitKind kind);

}  // namespace avp
