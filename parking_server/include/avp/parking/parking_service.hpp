#pragma once

#include <map>
#include <set>
#include <optional>
#include <string>
#include <vector>

#include "avp/parking/journal.hpp"
#include "avp/parking/parking_state.hpp"
#include "avp/parking/place_allocator.hpp"
#include "avp/parking/route_planner.hpp"

namespace avp::parking {

struct ServerConfig {
  AllocationPolicy policy = AllocationPolicy::kLowestRouteCost;
  double traffic_penalty_s = 4.0;      // per car already routed over a lane edge
  AllocationSpacing spacing;           // successive arrivals park apart (place_allocator.hpp)
  // A summoned car is not sent out while another car manoeuvres within this
  // of its place's approach node (the two would wall each other in), for at
  // most summon_hold_max_s from when that was first seen (also after the
  // traffic control's wait below is over). 0: sent at once.
  double summon_hold_radius_m = 12.0;
  double summon_hold_max_s = 90.0;
  // Traffic control: a drive (a park request's answer, a summon) starts only
  // while fewer than this many other cars drive; the others wait where they
  // stand (at the drop-off, in their places), first come first served, for
  // at most drive_hold_max_s. 0: no limit. Cars share only their committed
  // trajectories, and two that meet where one manoeuvres can wall each other
  // in: the planner avoids collisions, not deadlocks.
  int max_moving_cars = 1;
  double drive_hold_max_s = 180.0;
  double standing_vehicle_s = 5.0;     // infrastructure: a vehicle this long in a place occupies it
  double detection_gap_s = 1.0;        // ...seen again within this counts as still there
  double own_car_radius_m = 1.5;       // a vehicle detected this near an AVP car's reported middle is that car
};

// What the server must publish after a batch of changes has been made durable.
struct Effects {
  std::vector<Assignment> assignments;
  std::vector<PlaceStatus> places;
  std::vector<CarCommand> commands;
  void merge(Effects&& other);
  bool empty() const { return assignments.empty() && places.empty() && commands.empty(); }
};

// The parking server's logic, without DDS: requests, operator actions, the
// cars' reports and the infrastructure's observations in; journal entries and
// effects out. Every change is appended to the journal before it is applied,
// and the caller publishes the effects only after Journal::sync() returned.
class ParkingService {
 public:
  ParkingService(const Premises& premises, ServerConfig config, Journal& journal,
                 const RestoredState& restored = {});

  Effects onRequest(const ParkingRequest& request, TimeNs now);
  Effects onOperator(const OperatorRequest& request, TimeNs now);
  Effects onCarStatus(const CarStatus& status, TimeNs now);
  // Car-class detections of the infrastructure (premises frame).
  Effects onVehicleDetections(const std::vector<Vec2>& positions, TimeNs now);
  // A car whose status stopped, or came back: its place (if any) is
  // republished with the flag; nothing else changes (the car is still there).
  // A car that falls silent at the pick-up zone holding no place has left
  // with its driver: counted (cars_departed), not unresponsive.
  Effects onCarSilent(const std::string& car_id, TimeNs now);
  Effects onCarBack(const std::string& car_id, TimeNs now);
  // A request that failed validation but names a car: a refusal, unless the
  // car already has an answer (an unauthenticated sample must not replace it).
  Effects onInvalidRequest(const std::string& car_id, std::uint64_t request_id, const std::string& reason, TimeNs now);

  // Everything the readers should see, e.g. after a restart.
  Effects currentState(TimeNs now) const;

  const ParkingState& state() const { return state_; }
  bool unresponsive(const std::string& car_id) const { return unresponsive_.contains(car_id); }
  const std::map<std::string, std::uint64_t>& counters() const { return counters_; }

 private:
  struct CarInfo {
    VehicleParams vehicle;
    std::optional<Vec2> position;   // of the middle of its body, from its last status
    MissionState mission = MissionState::kArrived;
    std::optional<Route> route;     // for the traffic load
  };

  void write(proto::JournalEntry entry);
  bool placeEvent(const std::string& place_id, PlaceEvent event, const std::string& car_id, TimeNs now, Effects& fx);
  Assignment answer(const std::string& car_id, std::uint64_t request_id, TimeNs now) const;
  void publishAssignment(Assignment a, Effects& fx);
  void refuse(const ParkingRequest& r, RefusalReason reason, std::string text, TimeNs now, Effects& fx);
  void allocate(const std::string& car_id, std::uint64_t request_id, std::size_t from_node, TimeNs now, Effects& fx);
  // The retrieval itinerary, answering `request_id` (a summon answers the last request).
  void retrieve(const std::string& car_id, std::optional<std::uint64_t> request_id, TimeNs now, Effects& fx);
  // `occupant` (a car id or "unknown") stands in `place_id`: it becomes
  // OCCUPIED by it, and a car the place was reserved for gets another.
  void occupiedBy(const std::string& place_id, const std::string& occupant, TimeNs now, Effects& fx);
  void command(const std::string& car_id, CommandKind kind, std::string reason, TimeNs now, Effects& fx);
  std::size_t nearestNode(const Vec2& p) const;
  // The car manoeuvring near `car_id`'s place, if any (a summon waits for it).
  std::optional<std::string> manoeuvringNear(const std::string& car_id) const;
  // Its last status says it is still on its way into the place it was
  // given: a summon waits until it reports PARKED, however long.
  bool stillParking(const std::string& car_id) const;
  // Why `car_id` may not start a drive now (empty: it may).
  std::optional<std::string> driveHeldBy(const std::string& car_id, bool retrieval) const;
  // The traffic control's part of that: too many other cars driving.
  std::optional<std::string> trafficHeldBy(const std::string& car_id) const;
  // A drive that waits for traffic: held, or started at once.
  void startOrHold(const std::string& car_id, std::optional<std::uint64_t> park_request, TimeNs now, Effects& fx);
  void startDrive(const std::string& car_id, std::optional<std::uint64_t> park_request, TimeNs now, Effects& fx);
  void releaseHeldDrives(TimeNs now, Effects& fx);
  PlaceStatus statusOf(const std::string& place_id, TimeNs now) const;
  void count(const std::string& name) { ++counters_[name]; }

  const Premises& premises_;
  ServerConfig config_;
  Journal& journal_;
  ParkingState state_;
  RoutePlanner planner_;
  PlaceAllocator allocator_;
  TrafficLoad traffic_;
  std::map<std::string, CarInfo> cars_;
  std::map<std::string, std::pair<TimeNs, TimeNs>> seen_in_place_;  // first and last sighting
  std::set<std::string> unresponsive_;
  std::set<std::string> departed_;  // retrieved, and gone with their drivers
  std::map<std::string, std::uint64_t> counters_;
  bool operation_stopped_ = false;
  // Drives waiting for traffic (held, not answered): a park request (its
  // id) or a summon. Not journaled: after a restart a car's request is
  // retried, and the operator summons again.
  struct HeldDrive {
    TimeNs since = 0;
    std::optional<std::uint64_t> park_request;
    // A summon: since when another car has been seen manoeuvring near its
    // place (that wait has its own limit, summon_hold_max_s, from then on).
    std::optional<TimeNs> manoeuvre_near_since;
  };
  std::map<std::string, HeldDrive> held_;
  // The cars driving (or sent to drive), for the traffic control; from
  // their statuses after a restart.
  std::set<std::string> moving_;
  std::uint64_t next_command_id_ = 1;
};

}  // namespace avp::parking
