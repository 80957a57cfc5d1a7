#include "avp/parking/parking_service.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

namespace avp::parking {

void Effects::merge(Effects&& other) {
  for (auto& a : other.assignments) assignments.push_back(std::move(a));
  for (auto& p : other.places) places.push_back(std::move(p));
  for (auto& c : other.commands) commands.push_back(std::move(c));
}

ParkingService::ParkingService(const Premises& premises, ServerConfig config, Journal& journal,
                               const RestoredState& restored)
    : premises_(premises),
      config_(config),
      journal_(journal),
      state_(premises),
      planner_(premises.lane_graph, config.traffic_penalty_s),
      allocator_(premises, planner_, config.policy, config.spacing) {
  if (restored.snapshot) state_.restore(*restored.snapshot);
  for (const auto& entry : restored.entries) state_.apply(entry);
  for (const auto& [car, c] : state_.commands()) next_command_id_ = std::max(next_command_id_, c.command_id + 1);
  const auto all = state_.commands().find(std::string(kAllCars));
  operation_stopped_ = all != state_.commands().end() && all->second.kind == CommandKind::kStop;
}

void ParkingService::write(proto::JournalEntry entry) {
  entry.set_sequence(state_.lastSequence() + 1);
  journal_.append(entry);
  state_.apply(entry);
}

bool ParkingService::placeEvent(const std::string& place_id, PlaceEvent event, const std::string& car_id, TimeNs now,
                                Effects& fx) {
  auto record = state_.transition(place_id, event, car_id);
  if (!record) {
    spdlog::warn("illegal place transition rejected: {}", record.error());
    count("illegal_transition");
    return false;
  }
  const PlaceHold* before = state_.place(place_id);
  if (before->state == static_cast<PlaceState>(record->state()) && before->car_id == record->car_id()) return true;
  proto::JournalEntry entry;
  *entry.mutable_place() = *record;
  write(std::move(entry));
  const PlaceHold* after = state_.place(place_id);
  spdlog::info("place {} -> {}{}", place_id, static_cast<int>(after->state), after->car_id.empty() ? "" : " " + after->car_id);
  fx.places.push_back(statusOf(place_id, now));
  return true;
}

PlaceStatus ParkingService::statusOf(const std::string& place_id, TimeNs now) const {
  PlaceStatus s = toStatus(place_id, *state_.place(place_id), now);
  s.car_unresponsive = !s.car_id.empty() && unresponsive_.contains(s.car_id);
  return s;
}

void ParkingService::publishAssignment(Assignment a, Effects& fx) {
  if (const Assignment* old = state_.assignment(a.car_id)) a.revision = old->revision + 1;
  proto::JournalEntry entry;
  *entry.mutable_assignment() = toRecord(a);
  write(std::move(entry));
  spdlog::info("assignment to {} (request {}, revision {}): {}{}", a.car_id, a.request_id, a.revision,
               a.kind == AssignmentKind::kRefusal ? "refused: " + a.refusal_text : "place " + a.place_id,
               a.itinerary.empty() ? "" : fmt::format(", {} waypoints", a.itinerary.size()));
  fx.assignments.push_back(std::move(a));
}

void ParkingService::refuse(const ParkingRequest& r, RefusalReason reason, std::string text, TimeNs now, Effects& fx) {
  Assignment a;
  a.stamp = now;
  a.car_id = r.car_id;
  a.request_id = r.request_id;
  a.kind = AssignmentKind::kRefusal;
  a.refusal_reason = reason;
  a.refusal_text = std::move(text);
  count("refusals");
  publishAssignment(std::move(a), fx);
}

std::size_t ParkingService::nearestNode(const Vec2& p) const {
  const auto& nodes = premises_.lane_graph.nodes();
  std::size_t best = 0;
  for (std::size_t i = 1; i < nodes.size(); ++i) {
    if ((nodes[i].position - p).squaredNorm() < (nodes[best].position - p).squaredNorm()) best = i;
  }
  return best;
}

void ParkingService::allocate(const std::string& car_id, std::uint64_t request_id, std::size_t from_node, TimeNs now,
                              Effects& fx) {
  std::vector<Vec2> leaving;
  for (const auto& [id, info] : cars_) {
    const Assignment* a = state_.assignment(id);
    if (id != car_id && info.position && a != nullptr && a->kind == AssignmentKind::kRetrieval &&
        (info.mission == MissionState::kDriving || info.mission == MissionState::kManoeuvring)) {
      leaving.push_back(*info.position);
    }
  }
  CarInfo& car = cars_[car_id];
  auto allocation = allocator_.allocate(state_, car.vehicle, from_node, &traffic_, leaving);
  ParkingRequest request{now, car_id, request_id, RequestKind::kPark, car.vehicle};
  if (!allocation) {
    const bool any_free = std::any_of(state_.places().begin(), state_.places().end(),
                                      [](const auto& p) { return p.second.state == PlaceState::kFree; });
    if (any_free) {
      refuse(request, RefusalReason::kVehicleUnsuitable, "no free place fits this vehicle or can be reached", now, fx);
    } else {
      refuse(request, RefusalReason::kFull, "the car park is full", now, fx);
    }
    return;
  }
  placeEvent(allocation->place->id, PlaceEvent::kReserve, car_id, now, fx);
  if (car.route) traffic_.remove(*car.route);
  traffic_.add(allocation->route);
  car.route = allocation->route;
  Assignment a;
  a.stamp = now;
  a.car_id = car_id;
  a.request_id = request_id;
  a.kind = AssignmentKind::kPlace;
  a.place_id = allocation->place->id;
  a.itinerary = planner_.itinerary(allocation->route, car.vehicle.minTurningRadius());
  publishAssignment(std::move(a), fx);
  moving_.insert(car_id);
}

Effects ParkingService::onRequest(const ParkingRequest& r, TimeNs now) {
  Effects fx;
  count("requests");
  const Assignment* last = state_.assignment(r.car_id);
  if (last != nullptr && r.request_id == last->request_id) {
    // A retry: the same answer again, not a new one.
    count("retries");
    fx.assignments.push_back(*last);
    return fx;
  }
  if (last != nullptr && r.request_id < last->request_id) {
    count("stale_requests");
    spdlog::info("stale request {} from {} (already answered {}): ignored", r.request_id, r.car_id, last->request_id);
    return fx;
  }
  cars_[r.car_id].vehicle = r.vehicle;
  if (operation_stopped_) {
    refuse(r, RefusalReason::kOperationStopped, "the operation is stopped", now, fx);
    return fx;
  }
  if (r.kind == RequestKind::kRetrieve) {
    if (!state_.placeOf(r.car_id)) {
      refuse(r, RefusalReason::kUnknownCar, "this car holds no place here", now, fx);
      return fx;
    }
    if (last != nullptr && last->kind == AssignmentKind::kRetrieval) {
      // Already summoned: the same retrieval, as the answer to this request.
      Assignment a = *last;
      a.stamp = now;
      a.request_id = r.request_id;
      publishAssignment(std::move(a), fx);
      return fx;
    }
    retrieve(r.car_id, r.request_id, now, fx);
    return fx;
  }
  // A car that already holds a place gets that place.
  if (const auto held = state_.placeOf(r.car_id)) {
    Assignment a = last != nullptr ? *last : Assignment{};
    a.stamp = now;
    a.car_id = r.car_id;
    a.request_id = r.request_id;
    a.kind = AssignmentKind::kPlace;
    a.place_id = *held;
    publishAssignment(std::move(a), fx);
    return fx;
  }
  startOrHold(r.car_id, r.request_id, now, fx);
  return fx;
}

bool ParkingService::stillParking(const std::string& car_id) const {
  const auto car = cars_.find(car_id);
  if (car == cars_.end()) return false;
  const Assignment* last = state_.assignment(car_id);
  if (last == nullptr || last->kind != AssignmentKind::kPlace) return false;
  switch (car->second.mission) {
    case MissionState::kAssigned:
    case MissionState::kDriving:
    case MissionState::kManoeuvring:
    case MissionState::kStopped:
      return true;
    default:
      return false;
  }
}

std::optional<std::string> ParkingService::driveHeldBy(const std::string& car_id, bool retrieval) const {
  if (retrieval) {
    // Sent out now, it would be given the way from a place it is not in yet,
    // and the place freed as soon as its middle is seen outside it: free for
    // another car while it still drives in.
    if (stillParking(car_id)) return std::string("it has not parked yet");
    if (const auto other = manoeuvringNear(car_id)) return *other + " manoeuvres near its place";
  }
  return trafficHeldBy(car_id);
}

std::optional<std::string> ParkingService::trafficHeldBy(const std::string& car_id) const {
  if (config_.max_moving_cars <= 0) return std::nullopt;
  int moving = 0;
  for (const std::string& other : moving_) {
    if (other != car_id && !unresponsive_.contains(other) && !departed_.contains(other)) ++moving;
  }
  if (moving < config_.max_moving_cars) return std::nullopt;
  return fmt::format("{} other car(s) driving (at most {} at once)", moving, config_.max_moving_cars);
}

void ParkingService::startOrHold(const std::string& car_id, std::optional<std::uint64_t> park_request, TimeNs now,
                                 Effects& fx) {
  const auto held = held_.find(car_id);
  if (held != held_.end()) {
    if (park_request) held->second.park_request = park_request;  // the newest request is the one answered
    return;  // waits its turn
  }
  if (const auto why = driveHeldBy(car_id, !park_request)) {
    spdlog::info("{} of {} waits: {}", park_request ? "the drive to a place" : "the summon", car_id, *why);
    count(park_request ? "park_requests_held" : "summons_held");
    HeldDrive hold{now, park_request, std::nullopt};
    if (!park_request && manoeuvringNear(car_id)) hold.manoeuvre_near_since = now;
    held_.emplace(car_id, hold);
    return;
  }
  startDrive(car_id, park_request, now, fx);
}

void ParkingService::startDrive(const std::string& car_id, std::optional<std::uint64_t> park_request, TimeNs now,
                                Effects& fx) {
  if (park_request) {
    const auto drop_off = premises_.lane_graph.nodeIndex(premises_.drop_off.lane_node);
    allocate(car_id, *park_request, *drop_off, now, fx);
  } else {
    retrieve(car_id, std::nullopt, now, fx);
  }
}

void ParkingService::command(const std::string& car_id, CommandKind kind, std::string reason, TimeNs now, Effects& fx) {
  CarCommand c{now, car_id, next_command_id_++, kind, std::move(reason)};
  proto::JournalEntry entry;
  *entry.mutable_command() = toRecord(c);
  write(std::move(entry));
  spdlog::info("command to {}: {}{}", car_id, static_cast<int>(kind), c.reason.empty() ? "" : " (" + c.reason + ")");
  fx.commands.push_back(std::move(c));
}

void ParkingService::retrieve(const std::string& car_id, std::optional<std::uint64_t> request_id, TimeNs now,
                              Effects& fx) {
  const auto place_id = state_.placeOf(car_id);
  const Place* place = place_id ? premises_.findPlace(*place_id) : nullptr;
  const Assignment* last = state_.assignment(car_id);
  if (place == nullptr) return;
  const auto from = premises_.lane_graph.nodeIndex(place->approach_node);
  const auto to = premises_.lane_graph.nodeIndex(premises_.pick_up.lane_node);
  auto route = planner_.plan(*from, *to, &traffic_);
  if (!route) {
    spdlog::error("no route from {} to the pick-up zone: {}", place->id, route.error());
    count("no_route");
    return;
  }
  CarInfo& car = cars_[car_id];
  if (car.route) traffic_.remove(*car.route);
  traffic_.add(*route);
  car.route = *route;
  Assignment a;
  a.stamp = now;
  a.car_id = car_id;
  a.request_id = request_id ? *request_id : last != nullptr ? last->request_id : 0;
  a.kind = AssignmentKind::kRetrieval;
  a.place_id = place->id;
  a.itinerary = planner_.itinerary(*route, car.vehicle.minTurningRadius());
  publishAssignment(std::move(a), fx);
  command(car_id, CommandKind::kRetrieve, "summoned", now, fx);
  moving_.insert(car_id);
}

Effects ParkingService::onOperator(const OperatorRequest& r, TimeNs now) {
  Effects fx;
  count("operator_requests");
  switch (r.action) {
    case OperatorAction::kPlaceOutOfService:
      placeEvent(r.place_id, PlaceEvent::kOutOfService, "", now, fx);
      break;
    case OperatorAction::kPlaceInService:
      placeEvent(r.place_id, PlaceEvent::kBackInService, "", now, fx);
      break;
    case OperatorAction::kOperationStop:
      operation_stopped_ = true;
      command(std::string(kAllCars), CommandKind::kStop, r.reason.empty() ? "operation stop" : r.reason, now, fx);
      break;
    case OperatorAction::kOperationResume:
      operation_stopped_ = false;
      command(std::string(kAllCars), CommandKind::kRun, "operation resumed", now, fx);
      break;
    case OperatorAction::kSummon:
      if (!state_.placeOf(r.car_id)) {
        spdlog::warn("summon of {}: it holds no place", r.car_id);
        count("summon_unknown_car");
        break;
      }
      if (const Assignment* last = state_.assignment(r.car_id); last != nullptr && last->kind == AssignmentKind::kRetrieval) {
        count("summons_repeated");  // on its way already
        break;
      }
      startOrHold(r.car_id, std::nullopt, now, fx);
      break;
  }
  return fx;
}

std::optional<std::string> ParkingService::manoeuvringNear(const std::string& car_id) const {
  if (config_.summon_hold_radius_m <= 0.0) return std::nullopt;
  const auto place_id = state_.placeOf(car_id);
  const Place* place = place_id ? premises_.findPlace(*place_id) : nullptr;
  const auto node = place ? premises_.lane_graph.nodeIndex(place->approach_node) : std::nullopt;
  if (!node) return std::nullopt;
  const Vec2 at = premises_.lane_graph.nodes()[*node].position;
  for (const auto& [other, info] : cars_) {
    if (other == car_id || info.mission != MissionState::kManoeuvring || !info.position) continue;
    // One that has fallen silent manoeuvres no more (it stands on its
    // command timeout): waiting for it would hold a summon for summon_hold_max_s.
    // Pinned by ParkingService.ASummonDoesNotWaitForASilentCarNearItsPlace.
    if (unresponsive_.contains(other)) continue;
    if ((*info.position - at).norm() <= config_.summon_hold_radius_m) return other;
  }
  return std::nullopt;
}

void ParkingService::releaseHeldDrives(TimeNs now, Effects& fx) {
  // First come first served; one that must still wait does not hold up
  // another that may go (a summon waits for a manoeuvre near its place).
  std::vector<std::pair<TimeNs, std::string>> queue;
  for (const auto& [car, h] : held_) queue.emplace_back(h.since, car);
  std::sort(queue.begin(), queue.end());
  for (const auto& [since, car] : queue) {
    const HeldDrive h = held_.at(car);
    if (!h.park_request && !state_.placeOf(car)) {
      held_.erase(car);  // its place went meanwhile (operation stop, a move)
      continue;
    }
    if (unresponsive_.contains(car) || operation_stopped_) continue;
    if (!h.park_request && stillParking(car)) continue;  // not overdue however long it takes
    // A summon does not go while another car manoeuvres near its place, for
    // up to summon_hold_max_s from when that was first seen, even once the
    // traffic control's wait is over: a car leaving into the aisle where
    // another swings into the place across from it walls both in. Pinned by
    // ParkingService.ASummonHeldTooLongStillWaitsForAManoeuvreNearItsPlace.
    bool overdue = false;
    if (!h.park_request && manoeuvringNear(car)) {
      HeldDrive& held = held_.at(car);
      if (!held.manoeuvre_near_since) held.manoeuvre_near_since = now;
      if (toSeconds(now - *held.manoeuvre_near_since) < config_.summon_hold_max_s) continue;
      overdue = true;
    }
    if (trafficHeldBy(car)) {
      if (config_.drive_hold_max_s <= 0.0 || toSeconds(now - since) < config_.drive_hold_max_s) continue;
      overdue = true;
    }
    if (overdue) count("drives_held_too_long");
    held_.erase(car);
    startDrive(car, h.park_request, now, fx);
  }
}

Effects ParkingService::onCarStatus(const CarStatus& s, TimeNs now) {
  Effects fx;
  CarInfo& car = cars_[s.car_id];
  // The middle of its body (the status gives the rear axle): what the
  // infrastructure sees, and what is in a place when the car is.
  car.position = car.vehicle.centreOf(s.state.state.pose()).translation();
  car.mission = s.mission;
  const Assignment* a = state_.assignment(s.car_id);
  const auto held = state_.placeOf(s.car_id);
  if (s.mission == MissionState::kParked && !s.place_id.empty()) {
    if (held && *held != s.place_id) {
      spdlog::warn("{} reports parking in {} but was given {}", s.car_id, s.place_id, *held);
      count("wrong_place");
      placeEvent(*held, PlaceEvent::kRelease, s.car_id, now, fx);
      occupiedBy(s.place_id, s.car_id, now, fx);
    } else {
      placeEvent(s.place_id, PlaceEvent::kOccupy, s.car_id, now, fx);
    }
    if (car.route) {
      traffic_.remove(*car.route);
      car.route.reset();
    }
  }
  // A retrieved car frees its place once it has left it.
  if (a != nullptr && a->kind == AssignmentKind::kRetrieval && held && s.mission != MissionState::kParked) {
    const Place* place = premises_.findPlace(*held);
    if (place != nullptr && !place->footprint().contains(*car.position)) {
      placeEvent(*held, PlaceEvent::kRelease, s.car_id, now, fx);
    }
  }
  if (s.mission == MissionState::kAtPickup && car.route) {
    traffic_.remove(*car.route);
    car.route.reset();
  }
  // Driving, or done driving, for the traffic control. (A status from
  // before the car read its new assignment says what it did: PARKED before
  // a retrieval, REQUESTING before a place.)
  switch (s.mission) {
    case MissionState::kAssigned:
    case MissionState::kDriving:
    case MissionState::kManoeuvring:
    case MissionState::kStopped:
      moving_.insert(s.car_id);
      break;
    case MissionState::kParked:
      if (a == nullptr || a->kind != AssignmentKind::kRetrieval) moving_.erase(s.car_id);
      break;
    case MissionState::kAtPickup:
    case MissionState::kFailed:
      moving_.erase(s.car_id);
      break;
    default:
      break;
  }
  if (!held_.empty()) releaseHeldDrives(now, fx);
  return fx;
}

Effects ParkingService::onVehicleDetections(const std::vector<Vec2>& positions, TimeNs now) {
  Effects fx;
  const TimeNs gap = fromSeconds(config_.detection_gap_s);
  for (const Vec2& p : positions) {
    // An AVP car is not an unknown vehicle, wherever it stands.
    const bool avp_car = std::any_of(cars_.begin(), cars_.end(), [&](const auto& c) {
      return c.second.position && (*c.second.position - p).norm() < config_.own_car_radius_m;
    });
    if (avp_car) continue;
    for (const Place& place : premises_.places) {
      if (!place.footprint().contains(p)) continue;
      auto [it, fresh] = seen_in_place_.try_emplace(place.id, now, now);
      if (!fresh && now - it->second.second > gap) it->second.first = now;  // a new stay
      it->second.second = now;
    }
  }
  for (const auto& [place_id, seen] : seen_in_place_) {
    if (now - seen.second > gap || now - seen.first < fromSeconds(config_.standing_vehicle_s)) continue;
    const PlaceHold* hold = state_.place(place_id);
    if (hold == nullptr || hold->state == PlaceState::kOutOfService) continue;
    if (hold->state == PlaceState::kOccupied) continue;  // known to be taken
    // Is it the car the place is reserved for, standing in it?
    if (hold->state == PlaceState::kReserved) {
      const auto car = cars_.find(hold->car_id);
      const Place* place = premises_.findPlace(place_id);
      if (car != cars_.end() && car->second.position && place->footprint().shrunk(-1.0).contains(*car->second.position)) {
        continue;
      }
    }
    spdlog::warn("an unknown vehicle stands in place {}", place_id);
    count("unknown_vehicle");
    occupiedBy(place_id, std::string(kUnknownVehicle), now, fx);
  }
  return fx;
}

void ParkingService::occupiedBy(const std::string& place_id, const std::string& occupant, TimeNs now, Effects& fx) {
  const PlaceHold* hold = state_.place(place_id);
  if (hold == nullptr) return;
  const std::string displaced =
      hold->state == PlaceState::kReserved && hold->car_id != occupant ? hold->car_id : std::string();
  if (!displaced.empty()) placeEvent(place_id, PlaceEvent::kRelease, displaced, now, fx);
  placeEvent(place_id, PlaceEvent::kOccupy, occupant, now, fx);
  if (displaced.empty()) return;
  // The car that was driving there gets another place, from where it is now.
  spdlog::warn("place {} was reserved for {}: it gets another", place_id, displaced);
  const Assignment* last = state_.assignment(displaced);
  const auto& info = cars_[displaced];
  const std::size_t from =
      info.position ? nearestNode(*info.position) : *premises_.lane_graph.nodeIndex(premises_.drop_off.lane_node);
  count("reallocations");
  allocate(displaced, last != nullptr ? last->request_id : 0, from, now, fx);
}

Effects ParkingService::onCarSilent(const std::string& car_id, TimeNs now) {
  Effects fx;
  const auto info = cars_.find(car_id);
  if (info != cars_.end() && info->second.mission == MissionState::kAtPickup && !state_.placeOf(car_id)) {
    // Retrieved: its driver has taken it away (its agent ends there).
    if (departed_.insert(car_id).second) {
      count("cars_departed");
      spdlog::info("{} has left with its driver (silent at the pick-up zone, holding no place)", car_id);
    }
    moving_.erase(car_id);
    if (!held_.empty()) releaseHeldDrives(now, fx);
    return fx;
  }
  if (unresponsive_.insert(car_id).second) {
    count("cars_unresponsive");
    const auto held = state_.placeOf(car_id);
    spdlog::warn("{} is unresponsive (no status within its deadline / lease){}", car_id,
                 held ? "; its place " + *held + " stays held" : "");
    if (held) fx.places.push_back(statusOf(*held, now));
  }
  // It no longer counts as driving: the others go on (it stands where the
  // world's command timeout stopped it).
  if (!held_.empty()) releaseHeldDrives(now, fx);
  return fx;
}

Effects ParkingService::onCarBack(const std::string& car_id, TimeNs now) {
  Effects fx;
  departed_.erase(car_id);
  if (unresponsive_.erase(car_id) > 0) {
    spdlog::info("{} is responsive again", car_id);
    if (const auto held = state_.placeOf(car_id)) fx.places.push_back(statusOf(*held, now));
  }
  return fx;
}

Effects ParkingService::onInvalidRequest(const std::string& car_id, std::uint64_t request_id, const std::string& reason,
                                         TimeNs now) {
  Effects fx;
  if (state_.assignment(car_id) != nullptr) return fx;
  ParkingRequest r{now, car_id, request_id, RequestKind::kPark, {}};
  refuse(r, RefusalReason::kInvalidRequest, reason, now, fx);
  return fx;
}

Effects ParkingService::currentState(TimeNs now) const {
  Effects fx;
  for (const auto& [id, hold] : state_.places()) fx.places.push_back(statusOf(id, now));
  for (const auto& [car, a] : state_.assignments()) fx.assignments.push_back(a);
  for (const auto& [car, c] : state_.commands()) fx.commands.push_back(c);
  return fx;
}

}  // namespace avp::parking
