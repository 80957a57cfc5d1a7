#include "avp/sim/demo_referee.hpp"

#include <algorithm>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "avp/geometry/polyline.hpp"

namespace avp::sim {

DemoReferee::DemoReferee(const Premises& premises, RefereeConfig config) : premises_(premises), config_(config) {}

void DemoReferee::assignment(const Assignment& a, const World& world) {
  assignments_[a.car_id] = a;
  Moments& m = moments_[a.car_id];
  if (a.kind == AssignmentKind::kPlace && !m.assigned) m.assigned = toSeconds(world.now());
  if (a.kind == AssignmentKind::kRetrieval && !m.summoned) m.summoned = toSeconds(world.now());
  if (a.kind == AssignmentKind::kRetrieval) {
    const auto it = holds_.find(a.place_id);
    if (it != holds_.end() && it->second.car_id == a.car_id) it->second.leaving = true;
    return;
  }
  if (a.kind != AssignmentKind::kPlace) return;
  // A replacement frees the place the car was given before.
  std::erase_if(holds_, [&](const auto& h) { return h.second.car_id == a.car_id && h.first != a.place_id; });
  const auto& occupied = world.occupiedPlaceIds();
  std::string offence;
  if (std::find(occupied.begin(), occupied.end(), a.place_id) != occupied.end()) {
    offence = fmt::format("place {} to {} while a parked car stands in it", a.place_id, a.car_id);
  } else if (const auto it = holds_.find(a.place_id); it != holds_.end() && it->second.car_id != a.car_id) {
    offence = fmt::format("place {} to {} while {} holds it", a.place_id, a.car_id, it->second.car_id);
  }
  if (!offence.empty()) {
    spdlog::error("DOUBLE ASSIGNMENT: {}", offence);
    double_assignments_.push_back(std::move(offence));
  }
  holds_[a.place_id] = {a.car_id, false};
}

void DemoReferee::carStatus(const CarStatus& s) {
  statuses_[s.car_id] = s;
  Moments& m = moments_[s.car_id];
  const double t = toSeconds(s.stamp);
  if (s.mission == MissionState::kManoeuvring && m.assigned && !m.parked && !m.manoeuvring) m.manoeuvring = t;
  if (s.mission == MissionState::kParked && m.assigned && !m.parked) m.parked = t;
  if (s.mission == MissionState::kAtPickup && m.summoned && !m.at_pickup) m.at_pickup = t;
  if (s.mission == MissionState::kFailed && failed_.insert(s.car_id).second) {
    spdlog::error("{} reports FAILED: {}", s.car_id, s.reason);
  }
}

void DemoReferee::diagnostics(const Diagnostics& d) {
  std::uint64_t sum = 0;
  for (const auto& [name, value] : d.counters) {
    if (name.starts_with("rejected.")) sum += value;
  }
  rejected_by_process_[d.process_id] = sum;
}

std::uint64_t DemoReferee::rejectedMessages() const {
  std::uint64_t sum = 0;
  for (const auto& entry : rejected_by_process_) sum += entry.second;
  return sum;
}

void DemoReferee::observe(const World& world) {
  for (const SimCar& car : world.cars()) {
    if (std::abs(car.state().speed) < config_.moving_speed) continue;
    for (const SceneCircle& p : world.scene().circles) {
      if (distanceToBox(car.footprint(), p.centre) - p.radius < config_.near_pedestrian_m) {
        pedestrians_near_moving_cars_.insert(p.id);
      }
    }
  }
  // A leaving car gives its place back once its middle is out of it, or it has left the world.
  std::erase_if(holds_, [&](const auto& h) {
    if (!h.second.leaving) return false;
    const SimCar* car = world.car(h.second.car_id);
    const Place* place = premises_.findPlace(h.first);
    const bool out =
        car == nullptr || place == nullptr || !place->footprint().contains(car->footprint().pose().translation());
    if (out) {
      Moments& m = moments_[h.second.car_id];
      if (!m.out_of_place) m.out_of_place = toSeconds(world.now());
    }
    return out;
  });
  if (next_trace_ && world.now() < *next_trace_) return;
  next_trace_ = world.now() + fromSeconds(config_.trace_interval_s);
  for (const SimCar& car : world.cars()) car_paths_[car.id()].points.push_back(car.footprint().pose().translation());
  for (const SceneCircle& p : world.scene().circles) pedestrian_paths_[p.id].points.push_back(p.centre);
}

CarPhases DemoReferee::phases(const std::string& car_id) const {
  CarPhases out;
  const auto it = moments_.find(car_id);
  if (it == moments_.end()) return out;
  const Moments& m = it->second;
  const auto span = [](const std::optional<double>& from, const std::optional<double>& to) {
    return from && to ? std::optional<double>(*to - *from) : std::nullopt;
  };
  out.to_place_s = span(m.assigned, m.manoeuvring);
  out.into_place_s = span(m.manoeuvring, m.parked);
  out.out_of_place_s = span(m.summoned, m.out_of_place);
  out.to_pickup_s = span(m.out_of_place, m.at_pickup);
  return out;
}

std::optional<MissionState> DemoReferee::mission(const std::string& car_id) const {
  const auto it = statuses_.find(car_id);
  return it == statuses_.end() ? std::nullopt : std::optional(it->second.mission);
}

std::optional<std::string> DemoReferee::place(const std::string& car_id) const {
  const auto it = assignments_.find(car_id);
  if (it == assignments_.end() || it->second.place_id.empty()) return std::nullopt;
  return it->second.place_id;
}

std::optional<double> DemoReferee::distanceToGo(const std::string& car_id, const World& world) const {
  const auto m = mission(car_id);
  if (m == MissionState::kParked || m == MissionState::kAtPickup) return 0.0;
  const auto it = assignments_.find(car_id);
  const SimCar* car = world.car(car_id);
  if (it == assignments_.end() || it->second.itinerary.empty() || car == nullptr) return std::nullopt;
  std::vector<Vec2> points;
  for (const Waypoint& w : it->second.itinerary) points.push_back(w.pose.translation());
  const Polyline route(std::move(points));
  const Polyline::Projection at = route.project(car->footprint().pose().translation());
  return route.length() - at.arc_length + at.distance;
}

std::string DemoReferee::progress(const World& world) const {
  std::string out;
  for (const CarTimeline& t : world.timelines()) {
    const auto m = mission(t.car_id);
    const auto p = place(t.car_id);
    std::string where;
    if (t.retrieved_s) {
      where = fmt::format("retrieved at t={:.0f}s", *t.retrieved_s);
    } else if (const auto d = distanceToGo(t.car_id, world)) {
      where = fmt::format("{:.1f} m to go", *d);
    }
    out += fmt::format("  {:<8} {:<12} {:<8} {}\n", t.car_id, m ? toString(*m) : "(silent)", p.value_or("-"), where);
  }
  return out;
}

}  // namespace avp::sim
