#pragma once

// Every topic of the system with its QoS profile (docs/design.md, Protocol).
// Each reader and writer is made from one of these, so the two ends of a
// topic cannot disagree.

#include <chrono>
#include <cstdint>
#include <span>
#include <string_view>

namespace avp::dds {

enum class Reliability { kReliable, kBestEffort };
enum class Durability { kVolatile, kTransientLocal };

struct TopicQos {
  Reliability reliability = Reliability::kReliable;
  Durability durability = Durability::kVolatile;
  std::int32_t depth = 1;  // KEEP_LAST, per instance (key)
  std::chrono::nanoseconds deadline{0};          // 0: none
  std::chrono::nanoseconds liveliness_lease{0};  // 0: infinite (AUTOMATIC liveliness)
  std::string_view partition;                    // empty: the default partition
};

struct TopicSpec {
  std::string_view name;
  std::string_view type_name;  // the IDL type, checked against the writer's / reader's
  TopicQos qos;
};

// Cars publish their status at 10 Hz; a status missing for 5 periods is a
// deadline miss, and a car silent for 2 s has lost its liveliness.
inline constexpr std::chrono::milliseconds kCarStatusDeadline{500};
inline constexpr std::chrono::milliseconds kCarStatusLease{2000};
inline constexpr std::string_view kGroundTruthPartition = "avp_ground_truth";

namespace topics {

using namespace std::chrono_literals;
constexpr Reliability R = Reliability::kReliable;
constexpr Durability V = Durability::kVolatile;
constexpr Durability TL = Durability::kTransientLocal;

constexpr TopicQos qos(Reliability reliability, Durability durability, std::int32_t depth,
                       std::chrono::nanoseconds deadline = 0ns, std::chrono::nanoseconds lease = 0ns,
                       std::string_view partition = {}) {
  return {.reliability = reliability,
          .durability = durability,
          .depth = depth,
          .deadline = deadline,
          .liveliness_lease = lease,
          .partition = partition};
}

inline constexpr TopicSpec kPremises{"avp/premises", "avp_msg::Premises", qos(R, TL, 1)};
inline constexpr TopicSpec kPlaces{"avp/places", "avp_msg::PlaceStatus", qos(R, TL, 1)};
inline constexpr TopicSpec kRequest{"avp/request", "avp_msg::ParkingRequest", qos(R, V, 32)};
inline constexpr TopicSpec kAssignment{"avp/assignment", "avp_msg::Assignment", qos(R, TL, 1)};
inline constexpr TopicSpec kCarStatus{"avp/car_status", "avp_msg::CarStatus",
                                      qos(R, V, 1, kCarStatusDeadline, kCarStatusLease)};
inline constexpr TopicSpec kLocalisationFix{"avp/localisation_fix", "avp_msg::LocalisationFix", qos(R, V, 1)};
inline constexpr TopicSpec kMovingObjects{"avp/moving_objects", "avp_msg::MovingObjects", qos(R, V, 1)};
inline constexpr TopicSpec kCommand{"avp/command", "avp_msg::CarCommand", qos(R, TL, 1)};
inline constexpr TopicSpec kOperator{"avp/operator", "avp_msg::OperatorRequest", qos(R, V, 32)};
inline constexpr TopicSpec kDiagnostics{"avp/diagnostics", "avp_msg::Diagnostics", qos(R, V, 1)};

// The simulator's topics are reliable too: in lockstep mode a lost sample
// would make a run irreproducible.
inline constexpr TopicSpec kSimLaserScan{"sim/laser_scan", "avp_msg::LaserScan", qos(R, V, 1)};
inline constexpr TopicSpec kSimOdometry{"sim/odometry", "avp_msg::Odometry", qos(R, V, 1)};
inline constexpr TopicSpec kSimDetections{"sim/detections", "avp_msg::Detections", qos(R, V, 4)};
inline constexpr TopicSpec kSimVehicleCommand{"sim/vehicle_command", "avp_msg::VehicleCommand", qos(R, V, 1)};
inline constexpr TopicSpec kSimCollision{"sim/collision", "avp_msg::CollisionEvent", qos(R, TL, 64)};
inline constexpr TopicSpec kSimClock{"sim/clock", "avp_msg::ClockTick", qos(R, TL, 1)};
inline constexpr TopicSpec kSimTickAck{"sim/tick_ack", "avp_msg::TickAck", qos(R, V, 1)};
inline constexpr TopicSpec kSimGroundTruth{"sim/ground_truth", "avp_msg::GroundTruth",
                                           qos(R, V, 1, 0ns, 0ns, kGroundTruthPartition)};

inline constexpr TopicSpec kAll[] = {kPremises,     kPlaces,       kRequest,       kAssignment,         kCarStatus,
                                     kLocalisationFix, kMovingObjects, kCommand,    kOperator,           kDiagnostics,
                                     kSimLaserScan, kSimOdometry,  kSimDetections, kSimVehicleCommand, kSimCollision,
                                     kSimClock,     kSimTickAck,   kSimGroundTruth};

}  // namespace topics

}  // namespace avp::dds
