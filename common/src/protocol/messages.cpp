#include "avp/protocol/messages.hpp"

namespace avp {

std::string_view toString(MissionState state) {
  switch (state) {
    case MissionState::kArrived: return "ARRIVED";
    case MissionState::kRequesting: return "REQUESTING";
    case MissionState::kAssigned: return "ASSIGNED";
    case MissionState::kDriving: return "DRIVING";
    case MissionState::kManoeuvring: return "MANOEUVRING";
    case MissionState::kParked: return "PARKED";
    case MissionState::kAtPickup: return "AT_PICKUP";
    case MissionState::kStopped: return "STOPPED";
    case MissionState::kFailed: return "FAILED";
  }
  return "UNKNOWN";
}

}  // namespace avp
