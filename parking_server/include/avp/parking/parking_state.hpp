#pragma once

#include <expected>
#include <map>
#include <optional>
#include <string>

#include "avp/premises/premises.hpp"
#include "avp/protocol/messages.hpp"
#include "proto/journal.pb.h"

namespace avp::parking {

// The state events of a place (docs/design.md, Protocol). Only these change
// a place's state, and only along the documented transitions:
//   FREE --reserve(car)--> RESERVED(car) --occupy(car)--> OCCUPIED(car) --release--> FREE
//   RESERVED(car) --release--> FREE (re-allocation, refusal)
//   FREE / RESERVED / OCCUPIED --occupy("unknown")--> OCCUPIED(unknown)   (a vehicle seen there)
//   FREE --out_of_service--> OUT_OF_SERVICE --back_in_service--> FREE
enum class PlaceEvent { kReserve, kOccupy, kRelease, kOutOfService, kBackInService };

struct PlaceHold {
  PlaceState state = PlaceState::kFree;
  std::string car_id;
};

// The authoritative state of the server: places, the latest answer to each
// car, the commanded state of each car. Changes come as journal entries,
// live and on replay alike, so the two cannot drift apart.
class ParkingState {
 public:
  explicit ParkingState(const Premises& premises);

  // The entry a transition would write, or why it is illegal.
  std::expected<proto::PlaceRecord, std::string> transition(const std::string& place_id, PlaceEvent event,
                                                            const std::string& car_id) const;
  void apply(const proto::JournalEntry& entry);

  const std::map<std::string, PlaceHold>& places() const { return places_; }
  const PlaceHold* place(const std::string& id) const;
  // The place a car holds (reserved or occupied), if any.
  std::optional<std::string> placeOf(const std::string& car_id) const;
  const Assignment* assignment(const std::string& car_id) const;
  const std::map<std::string, Assignment>& assignments() const { return assignments_; }
  const std::map<std::string, CarCommand>& commands() const { return commands_; }
  std::uint64_t lastSequence() const { return last_sequence_; }

  proto::Snapshot snapshot() const;
  void restore(const proto::Snapshot& snapshot);

 private:
  std::map<std::string, PlaceHold> places_;
  std::map<std::string, Assignment> assignments_;
  std::map<std::string, CarCommand> commands_;
  std::uint64_t last_sequence_ = 0;
};

proto::AssignmentRecord toRecord(const Assignment& a);
Assignment fromRecord(const proto::AssignmentRecord& r);
proto::CommandRecord toRecord(const CarCommand& c);
CarCommand fromRecord(const proto::CommandRecord& r);
PlaceStatus toStatus(const std::string& place_id, const PlaceHold& hold, TimeNs stamp);

}  // namespace avp::parking
