#include "avp/car/mission.hpp"

#include <spdlog/spdlog.h>

namespace avp::car {

MissionController::MissionController(std::string car_id, VehicleParams vehicle, MissionConfig config)
    : car_id_(std::move(car_id)), vehicle_(vehicle), config_(config) {}

void MissionController::request(RequestKind kind, TimeNs now) {
  ParkingRequest r;
  r.car_id = car_id_;
  r.request_id = next_request_id_++;
  r.kind = kind;
  r.vehicle = vehicle_;
  outstanding_ = r;
  last_sent_ = now - fromSeconds(config_.retry_s);  // due at once
  re_request_at_.reset();
}

void MissionController::ready(TimeNs now) {
  if (state_ != MissionState::kArrived) return;
  state_ = MissionState::kRequesting;
  request(RequestKind::kPark, now);
}

std::optional<ParkingRequest> MissionController::pendingRequest(TimeNs now) {
  if (re_request_at_ && now >= *re_request_at_) {
    request(state_ == MissionState::kParked ? RequestKind::kRetrieve : RequestKind::kPark, now);
  }
  if (!outstanding_ || now - last_sent_ < fromSeconds(config_.retry_s)) return std::nullopt;
  last_sent_ = now;
  ++requests_sent_;
  ParkingRequest r = *outstanding_;
  r.stamp = now;
  return r;
}

bool MissionController::onAssignment(const Assignment& a, TimeNs now) {
  if (a.car_id != car_id_) return false;
  const bool answers = outstanding_ && a.request_id == outstanding_->request_id;
  if (a.kind == AssignmentKind::kRefusal) {
    if (!answers) {
      ++ignored_;
      return false;
    }
    outstanding_.reset();
    ++refusals_;
    reason_ = a.refusal_text.empty() ? "refused" : a.refusal_text;
    const bool may_pass = a.refusal_reason == RefusalReason::kFull || a.refusal_reason == RefusalReason::kOperationStopped;
    spdlog::warn("{}: request {} refused: {}{}", car_id_, a.request_id, reason_, may_pass ? " (asking again later)" : "");
    if (may_pass) {
      re_request_at_ = now + fromSeconds(config_.refused_retry_s);
    } else if (state_ != MissionState::kParked) {
      state_ = MissionState::kFailed;
    }
    return false;
  }
  if (a.kind == AssignmentKind::kRetrieval) {
    if (answers || (outstanding_ && outstanding_->kind == RequestKind::kRetrieve)) outstanding_.reset();
    const bool same = !a.itinerary.empty() && a.itinerary.size() == itinerary_.size() &&
                      (a.itinerary.back().pose.translation() - itinerary_.back().pose.translation()).norm() < 1e-6 &&
                      (a.itinerary.front().pose.translation() - itinerary_.front().pose.translation()).norm() < 1e-6;
    if (assignment_kind_ == AssignmentKind::kRetrieval && same) {
      return false;  // the same again (a retry's answer, a republication)
    }
    if (state_ == MissionState::kParked) {
      startRetrieval(a);
      return true;
    }
    if (state_ == MissionState::kDriving || state_ == MissionState::kManoeuvring ||
        state_ == MissionState::kAssigned) {
      retrieval_ = a;  // once parked
      return false;
    }
    ++ignored_;
    return false;
  }
  // A place: while requesting, or a replacement while on the way to one.
  const bool on_the_way = state_ == MissionState::kAssigned || state_ == MissionState::kDriving ||
                          state_ == MissionState::kManoeuvring;
  if (state_ == MissionState::kRequesting && (answers || !outstanding_ || a.request_id >= outstanding_->request_id)) {
    outstanding_.reset();
    re_request_at_.reset();
    state_ = MissionState::kAssigned;
  } else if (on_the_way && assignment_kind_ == AssignmentKind::kPlace) {
    if (answers) outstanding_.reset();
    if (a.place_id == place_id_ && a.revision == revision_) return false;
    ++replacements_;
    spdlog::info("{}: assignment replaced: place {} (was {})", car_id_, a.place_id, place_id_);
    state_ = MissionState::kAssigned;
  } else {
    ++ignored_;
    return false;
  }
  assignment_kind_ = AssignmentKind::kPlace;
  place_id_ = a.place_id;
  revision_ = a.revision;
  itinerary_ = a.itinerary;
  reason_.clear();
  return true;
}

void MissionController::startRetrieval(const Assignment& a) {
  assignment_kind_ = AssignmentKind::kRetrieval;
  revision_ = a.revision;
  itinerary_ = a.itinerary;
  retrieval_.reset();
  re_request_at_.reset();
  state_ = MissionState::kDriving;
}

void MissionController::onCommand(const CarCommand& c) {
  if (c.car_id != car_id_ && c.car_id != kAllCars) return;
  if (command_ && (c.stamp < command_->stamp || (c.stamp == command_->stamp && c.command_id <= command_->command_id))) {
    return;  // older than the one in force
  }
  command_ = c;
  if (c.kind == CommandKind::kRetrieve) retrieve_wanted_ = true;
  if (c.kind == CommandKind::kRetrieve && state_ == MissionState::kParked && !retrieval_ &&
      (!outstanding_ || outstanding_->kind != RequestKind::kRetrieve)) {
    // Summoned, the itinerary not seen yet (the server sends both; either
    // may arrive first): ask for it if it does not follow.
    re_request_at_ = c.stamp + fromSeconds(2.0 * config_.retry_s);
  }
}

void MissionController::setUnsafe(const std::string& condition, bool unsafe) {
  if (unsafe) {
    if (!unsafe_[condition]) spdlog::warn("{}: unsafe: {}: stopping", car_id_, condition);
    unsafe_[condition] = true;
  } else if (unsafe_.erase(condition) > 0) {
    spdlog::info("{}: {} cleared", car_id_, condition);
  }
}

bool MissionController::stopped() const {
  return !unsafe_.empty() || (command_ && command_->kind == CommandKind::kStop);
}

void MissionController::moving() {
  if (state_ == MissionState::kAssigned) state_ = MissionState::kDriving;
}

void MissionController::manoeuvring() {
  if (state_ == MissionState::kAssigned || state_ == MissionState::kDriving) state_ = MissionState::kManoeuvring;
}

void MissionController::parked() {
  if (assignment_kind_ != AssignmentKind::kPlace || state_ == MissionState::kParked) return;
  state_ = MissionState::kParked;
  if (retrieval_) {
    startRetrieval(*retrieval_);
  } else if (retrieve_wanted_) {
    request(RequestKind::kRetrieve, 0);
  }
}

void MissionController::atPickup() {
  if (assignment_kind_ == AssignmentKind::kRetrieval) state_ = MissionState::kAtPickup;
}

void MissionController::failed(std::string reason) {
  state_ = MissionState::kFailed;
  reason_ = std::move(reason);
}

MissionState MissionController::state() const {
  const bool on_the_way = state_ == MissionState::kAssigned || state_ == MissionState::kDriving ||
                          state_ == MissionState::kManoeuvring;
  return on_the_way && stopped() ? MissionState::kStopped : state_;
}

std::string MissionController::reason() const {
  if (state() == MissionState::kStopped) {
    if (!unsafe_.empty()) return unsafe_.begin()->first;
    return command_->reason.empty() ? "commanded stop" : command_->reason;
  }
  return reason_;
}

Drive MissionController::drive() const {
  if (stopped()) return Drive::kHold;
  switch (state_) {
    case MissionState::kAssigned:
    case MissionState::kDriving:
    case MissionState::kManoeuvring:
      return assignment_kind_ == AssignmentKind::kRetrieval ? Drive::kToPickup : Drive::kToPlace;
    default:
      return Drive::kHold;
  }
}

}  // namespace avp::car
