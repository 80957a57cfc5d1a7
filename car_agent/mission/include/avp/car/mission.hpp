#pragma once

#include <map>
#include <optional>
#include <string>

#include "avp/protocol/messages.hpp"

namespace avp::car {

struct MissionConfig {
  double retry_s = 1.0;           // a request unanswered this long is sent again (same request id)
  double refused_retry_s = 10.0;  // after a refusal that may pass (full, operation stopped): a new request
};

// What the car should be doing now, for the navigation.
enum class Drive {
  kHold,       // stand (not yet assigned, parked, stopped, failed, arrived)
  kToPlace,    // follow the place assignment's itinerary and park
  kToPickup,   // leave the place and follow the retrieval itinerary
};

// The car's side of the protocol (docs/protocol.md), without DDS:
// requests with ids, retried until answered; assignments (a new revision or
// place while driving replaces the old one), refusals; the commanded state
// (RUN, STOP with a reason, RETRIEVE) — the latest command for this car or
// for all cars wins, whenever it was published; and what the navigation
// reports (manoeuvring, parked, at the pick-up zone). Unsafe conditions
// (lost server, lost laser) stop the car like a command does, and clear.
class MissionController {
 public:
  MissionController(std::string car_id, VehicleParams vehicle, MissionConfig config = {});

  // The car is in the world and has the premises: it starts requesting.
  void ready(TimeNs now);
  // A request to send now, if any (a first request, or a retry).
  std::optional<ParkingRequest> pendingRequest(TimeNs now);

  // An assignment addressed to this car. True when it changed what the car
  // should drive (a new itinerary to follow).
  bool onAssignment(const Assignment& a, TimeNs now);
  void onCommand(const CarCommand& c);
  // An unsafe condition (named) began or ended.
  void setUnsafe(const std::string& condition, bool unsafe);

  // From the navigation.
  void moving();
  void manoeuvring();
  void parked();
  void atPickup();
  void failed(std::string reason);

  MissionState state() const;
  // The reason of STOPPED or FAILED (or of the last refusal).
  std::string reason() const;
  const std::string& placeId() const { return place_id_; }
  Drive drive() const;
  const std::vector<Waypoint>& itinerary() const { return itinerary_; }
  // Counted for diagnostics.
  std::uint64_t requestsSent() const { return requests_sent_; }
  std::uint64_t refusals() const { return refusals_; }
  std::uint64_t replacements() const { return replacements_; }
  std::uint64_t ignoredAssignments() const { return ignored_; }

 private:
  void request(RequestKind kind, TimeNs now);
  bool stopped() const;
  void startRetrieval(const Assignment& a);

  std::string car_id_;
  VehicleParams vehicle_;
  MissionConfig config_;
  MissionState state_ = MissionState::kArrived;  // the mission itself, STOPPED aside
  std::string reason_;
  std::string place_id_;
  std::vector<Waypoint> itinerary_;
  AssignmentKind assignment_kind_ = AssignmentKind::kPlace;
  std::uint32_t revision_ = 0;
  std::uint64_t next_request_id_ = 1;
  std::optional<ParkingRequest> outstanding_;
  TimeNs last_sent_ = 0;
  std::optional<TimeNs> re_request_at_;
  bool retrieve_wanted_ = false;
  std::optional<Assignment> retrieval_;  // received before the car was parked
  std::optional<CarCommand> command_;  // the latest, by command id
  std::map<std::string, bool> unsafe_;
  std::uint64_t requests_sent_ = 0, refusals_ = 0, replacements_ = 0, ignored_ = 0;
};

}  // namespace avp::car
