#pragma once

// The AVP protocol in domain types (docs/design.md, Protocol): what
// libraries and mains handle. common/dds converts them to and from the IDL
// types, and validates what arrives. Units SI, time stamps avp::TimeNs.

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "avp/geometry/pose2.hpp"
#include "avp/time/clock.hpp"
#include "avp/vehicle/vehicle_model.hpp"
#include "avp/vehicle/vehicle_params.hpp"

namespace avp {

// The id that addresses every car at once in a CarCommand.
inline constexpr std::string_view kAllCars = "*";
// The car id of a place occupied by a vehicle the system does not know.
inline constexpr std::string_view kUnknownVehicle = "unknown";

struct TimedState {
  TimeNs stamp = 0;
  VehicleState state;
};

enum class PlaceState { kFree, kReserved, kOccupied, kOutOfService };

struct PlaceStatus {
  TimeNs stamp = 0;
  std::string place_id;
  PlaceState state = PlaceState::kFree;
  std::string car_id;  // RESERVED / OCCUPIED
  bool car_unresponsive = false;  // the holder has gone silent; the place stays held
};

enum class RequestKind { kPark, kRetrieve };

struct ParkingRequest {
  TimeNs stamp = 0;
  std::string car_id;
  std::uint64_t request_id = 0;
  RequestKind kind = RequestKind::kPark;
  VehicleParams vehicle;
};

enum class AssignmentKind { kPlace, kRetrieval, kRefusal };

enum class RefusalReason {
  kNone,
  kFull,
  kNoRoute,
  kVehicleUnsuitable,
  kOperationStopped,
  kUnknownCar,
  kInvalidRequest,
};

struct Waypoint {
  Pose2 pose;  // heading: direction of travel
  double speed_limit = 0.0;
};

struct Assignment {
  TimeNs stamp = 0;
  std::string car_id;
  std::uint64_t request_id = 0;
  std::uint32_t revision = 1;
  AssignmentKind kind = AssignmentKind::kPlace;
  std::string place_id;
  std::vector<Waypoint> itinerary;
  RefusalReason refusal_reason = RefusalReason::kNone;
  std::string refusal_text;
};

enum class MissionState {
  kArrived,
  kRequesting,
  kAssigned,
  kDriving,
  kManoeuvring,
  kParked,
  kAtPickup,
  kStopped,
  kFailed,
};
// The IDL's enumerator name: "DRIVING", "AT_PICKUP"...
std::string_view toString(MissionState state);

struct CarStatus {
  TimeNs stamp = 0;
  std::string car_id;
  TimedState state;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  // of (x, y, heading)
  MissionState mission = MissionState::kArrived;
  std::string place_id;
  std::string reason;
  std::vector<TimedState> trajectory;
};

struct LocalisationFix {
  TimeNs stamp = 0;
  std::string car_id;
  TimeNs measured = 0;
  Pose2 pose;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  std::string source;
};

enum class ObjectClass { kUnknown, kPedestrian, kCar, kAvpCar };

struct PredictedSample {
  TimeNs stamp = 0;
  Vec2 position = Vec2::Zero();
  double spread = 0.0;
};

struct MovingObject {
  std::uint32_t track_id = 0;
  ObjectClass object_class = ObjectClass::kUnknown;
  std::string car_id;
  Pose2 pose;
  Vec2 velocity = Vec2::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  std::vector<PredictedSample> prediction;
  std::vector<std::pair<std::string, double>> goals;  // goal id, probability
};

struct MovingObjects {
  TimeNs stamp = 0;
  std::vector<MovingObject> objects;
};

enum class CommandKind { kRun, kStop, kRetrieve };

struct CarCommand {
  TimeNs stamp = 0;
  std::string car_id;  // or kAllCars
  std::uint64_t command_id = 0;
  CommandKind kind = CommandKind::kRun;
  std::string reason;
};

enum class OperatorAction { kPlaceOutOfService, kPlaceInService, kOperationStop, kOperationResume, kSummon };

struct OperatorRequest {
  TimeNs stamp = 0;
  std::string operator_id;
  std::uint64_t request_id = 0;
  OperatorAction action = OperatorAction::kOperationStop;
  std::string place_id;
  std::string car_id;
  std::string reason;
};

enum class Health { kOk, kDegraded, kFailed };

struct Diagnostics {
  TimeNs stamp = 0;
  std::string process_id;
  Health health = Health::kOk;
  std::string detail;
  std::map<std::string, std::uint64_t> counters;
};

// ---------------------------------------------------------------- simulator

struct LaserScan {
  TimeNs stamp = 0;
  std::string car_id;
  std::uint64_t tick = 0;  // lockstep tick (0 in real mode)
  Pose2 mount;  // on the car, rear-axle frame
  float angle_min = 0.0f;
  float angle_increment = 0.0f;
  float range_max = 0.0f;
  std::vector<float> ranges;  // >= range_max: nothing seen
};

struct Odometry {
  TimeNs stamp = 0;
  std::string car_id;
  std::uint64_t tick = 0;
  double speed = 0.0;
  double steering = 0.0;
  double yaw_rate = 0.0;
  double distance = 0.0;
};

struct Detection {
  ObjectClass object_class = ObjectClass::kUnknown;
  Vec2 position = Vec2::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();
};

struct Detections {
  TimeNs stamp = 0;
  std::string sensor_id;
  std::uint64_t tick = 0;
  TimeNs measured = 0;
  std::vector<Detection> detections;
};

struct VehicleCommand {
  TimeNs stamp = 0;
  std::string car_id;
  std::uint64_t tick = 0;
  VehicleControl control;
};

struct CollisionEvent {
  TimeNs stamp = 0;
  std::string car_id;
  std::string other_id;
  std::string other_kind;
  Vec2 position = Vec2::Zero();
  double relative_speed = 0.0;
  bool passive = false;  // the AVP car was at rest
};

struct ClockTick {
  TimeNs stamp = 0;
  std::uint64_t tick = 0;
  TimeNs sim_time = 0;
  TimeNs step = 0;
};

struct TickAck {
  TimeNs stamp = 0;
  std::string process_id;
  std::uint64_t tick = 0;
};

struct TruthObject {
  std::string id;
  ObjectClass object_class = ObjectClass::kUnknown;
  Pose2 pose;
  Vec2 velocity = Vec2::Zero();
  OrientedBox footprint;
};

struct GroundTruth {
  TimeNs stamp = 0;
  std::uint64_t tick = 0;
  std::vector<TruthObject> objects;
};

}  // namespace avp
