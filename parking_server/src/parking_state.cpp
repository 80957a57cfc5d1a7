#include "avp/parking/parking_state.hpp"

#include <fmt/format.h>

namespace avp::parking {

namespace {

std::string_view name(PlaceState s) {
  switch (s) {
    case PlaceState::kFree: return "FREE";
    case PlaceState::kReserved: return "RESERVED";
    case PlaceState::kOccupied: return "OCCUPIED";
    case PlaceState::kOutOfService: return "OUT_OF_SERVICE";
  }
  return "?";
}

}  // namespace

ParkingState::ParkingState(const Premises& premises) {
  for (const Place& p : premises.places) {
    places_[p.id] = {p.out_of_service ? PlaceState::kOutOfService : PlaceState::kFree, ""};
  }
}

const PlaceHold* ParkingState::place(const std::string& id) const {
  const auto it = places_.find(id);
  return it == places_.end() ? nullptr : &it->second;
}

std::optional<std::string> ParkingState::placeOf(const std::string& car_id) const {
  for (const auto& [id, hold] : places_) {
    if ((hold.state == PlaceState::kReserved || hold.state == PlaceState::kOccupied) && hold.car_id == car_id) return id;
  }
  return std::nullopt;
}

const Assignment* ParkingState::assignment(const std::string& car_id) const {
  const auto it = assignments_.find(car_id);
  return it == assignments_.end() ? nullptr : &it->second;
}

std::expected<proto::PlaceRecord, std::string> ParkingState::transition(const std::string& place_id, PlaceEvent event,
                                                                        const std::string& car_id) const {
  const PlaceHold* hold = place(place_id);
  if (hold == nullptr) return std::unexpected(fmt::format("no place '{}'", place_id));
  const auto to = [&](PlaceState s, const std::string& car) {
    proto::PlaceRecord r;
    r.set_place_id(place_id);
    r.set_state(static_cast<std::uint32_t>(s));
    r.set_car_id(car);
    return r;
  };
  const auto illegal = [&](std::string_view what) {
    return std::unexpected(fmt::format("place {} is {}{}: cannot {}", place_id, name(hold->state),
                                       hold->car_id.empty() ? "" : "(" + hold->car_id + ")", what));
  };
  switch (event) {
    case PlaceEvent::kReserve:
      if (hold->state != PlaceState::kFree) return illegal(fmt::format("reserve it for {}", car_id));
      return to(PlaceState::kReserved, car_id);
    case PlaceEvent::kOccupy:
      if (car_id == kUnknownVehicle && hold->state != PlaceState::kOutOfService) {
        return to(PlaceState::kOccupied, car_id);
      }
      if (hold->state == PlaceState::kFree || (hold->state == PlaceState::kReserved && hold->car_id == car_id)) {
        return to(PlaceState::kOccupied, car_id);
      }
      if (hold->state == PlaceState::kOccupied && hold->car_id == car_id) return to(PlaceState::kOccupied, car_id);
      return illegal(fmt::format("let {} occupy it", car_id));
    case PlaceEvent::kRelease:
      if (hold->state != PlaceState::kReserved && hold->state != PlaceState::kOccupied) return illegal("release it");
      if (!car_id.empty() && hold->car_id != car_id) return illegal(fmt::format("release it for {}", car_id));
      return to(PlaceState::kFree, "");
    case PlaceEvent::kOutOfService:
      if (hold->state != PlaceState::kFree) return illegal("take it out of service");
      return to(PlaceState::kOutOfService, "");
    case PlaceEvent::kBackInService:
      if (hold->state != PlaceState::kOutOfService) return illegal("put it back in service");
      return to(PlaceState::kFree, "");
  }
  return illegal("do that");
}

void ParkingState::apply(const proto::JournalEntry& entry) {
  last_sequence_ = std::max(last_sequence_, entry.sequence());
  if (entry.has_place()) {
    places_[entry.place().place_id()] = {static_cast<PlaceState>(entry.place().state()), entry.place().car_id()};
  } else if (entry.has_assignment()) {
    assignments_[entry.assignment().car_id()] = fromRecord(entry.assignment());
  } else if (entry.has_command()) {
    commands_[entry.command().car_id()] = fromRecord(entry.command());
  }
}

proto::Snapshot ParkingState::snapshot() const {
  proto::Snapshot s;
  s.set_last_sequence(last_sequence_);
  for (const auto& [id, hold] : places_) {
    auto* r = s.add_place();
    r->set_place_id(id);
    r->set_state(static_cast<std::uint32_t>(hold.state));
    r->set_car_id(hold.car_id);
  }
  for (const auto& [car, a] : assignments_) *s.add_assignment() = toRecord(a);
  for (const auto& [car, c] : commands_) *s.add_command() = toRecord(c);
  return s;
}

void ParkingState::restore(const proto::Snapshot& s) {
  last_sequence_ = s.last_sequence();
  for (const auto& r : s.place()) places_[r.place_id()] = {static_cast<PlaceState>(r.state()), r.car_id()};
  assignments_.clear();
  for (const auto& r : s.assignment()) assignments_[r.car_id()] = fromRecord(r);
  commands_.clear();
  for (const auto& r : s.command()) commands_[r.car_id()] = fromRecord(r);
}

proto::AssignmentRecord toRecord(const Assignment& a) {
  proto::AssignmentRecord r;
  r.set_car_id(a.car_id);
  r.set_request_id(a.request_id);
  r.set_revision(a.revision);
  r.set_kind(static_cast<std::uint32_t>(a.kind));
  r.set_place_id(a.place_id);
  for (const Waypoint& w : a.itinerary) {
    auto* wr = r.add_itinerary();
    wr->set_x(w.pose.x());
    wr->set_y(w.pose.y());
    wr->set_heading(w.pose.heading());
    wr->set_speed_limit(w.speed_limit);
  }
  r.set_refusal_reason(static_cast<std::uint32_t>(a.refusal_reason));
  r.set_refusal_text(a.refusal_text);
  r.set_stamp(a.stamp);
  return r;
}

Assignment fromRecord(const proto::AssignmentRecord& r) {
  Assignment a;
  a.stamp = r.stamp();
  a.car_id = r.car_id();
  a.request_id = r.request_id();
  a.revision = r.revision();
  a.kind = static_cast<AssignmentKind>(r.kind());
  a.place_id = r.place_id();
  for (const auto& w : r.itinerary()) a.itinerary.push_back({Pose2(w.x(), w.y(), w.heading()), w.speed_limit()});
  a.refusal_reason = static_cast<RefusalReason>(r.refusal_reason());
  a.refusal_text = r.refusal_text();
  return a;
}

proto::CommandRecord toRecord(const CarCommand& c) {
  proto::CommandRecord r;
  r.set_car_id(c.car_id);
  r.set_command_id(c.command_id);
  r.set_kind(static_cast<std::uint32_t>(c.kind));
  r.set_reason(c.reason);
  r.set_stamp(c.stamp);
  return r;
}

CarCommand fromRecord(const proto::CommandRecord& r) {
  return {.stamp = r.stamp(),
          .car_id = r.car_id(),
          .command_id = r.command_id(),
          .kind = static_cast<CommandKind>(r.kind()),
          .reason = r.reason()};
}

PlaceStatus toStatus(const std::string& place_id, const PlaceHold& hold, TimeNs stamp) {
  return {.stamp = stamp, .place_id = place_id, .state = hold.state, .car_id = hold.car_id};
}

}  // namespace avp::parking
