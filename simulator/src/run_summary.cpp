#include "avp/sim/run_summary.hpp"

#include <cmath>

#include <fmt/format.h>

namespace avp::sim {
namespace {

std::string jsonString(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += fmt::format("\\u{:04x}", static_cast<int>(c));
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string jsonNumber(std::optional<double> v) { return v && std::isfinite(*v) ? fmt::format("{:.3f}", *v) : "null"; }

std::string jsonStringOrNull(const std::optional<std::string>& text) { return text ? jsonString(*text) : "null"; }

std::string jsonList(const std::vector<std::string>& items) {
  std::string out = "[";
  for (const std::string& item : items) out += (out.size() > 1 ? ", " : "") + jsonString(item);
  return out + "]";
}

}  // namespace

RunSummary summariseRun(const World& world, const DemoReferee& referee, std::uint64_t world_rejected, double wall_s) {
  const WorldSummary w = world.summary();
  RunSummary s;
  s.cars = static_cast<int>(world.config().car_ids.size());
  s.arrived = w.cars_arrived;
  s.parked = w.cars_parked;
  s.retrieved = w.cars_retrieved;
  s.collisions = w.collisions;
  s.passive_collisions = w.passive_collisions;
  s.double_assignments = referee.doubleAssignments();
  s.rejected_messages = world_rejected + referee.rejectedMessages();
  if (std::isfinite(w.min_pedestrian_distance_m)) s.min_pedestrian_distance_m = w.min_pedestrian_distance_m;
  s.pedestrians_near_moving_cars = referee.pedestriansNearMovingCars();
  s.wall_s = wall_s;
  s.sim_s = w.sim_time_s;
  const int done = world.missionEndsAtPickup() ? s.retrieved : s.parked;
  s.cars_per_hour = s.sim_s > 0 ? done * 3600.0 / s.sim_s : 0.0;
  s.per_car = world.timelines();
  for (const CarTimeline& t : s.per_car) s.phases.push_back(referee.phases(t.car_id));
  for (const std::string& id : world.config().car_ids) {
    if (!world.missionDone(id)) s.failed_cars.push_back(id);
  }
  for (const Collision& c : world.collisionMonitor().collisions()) {
    s.incidents.push_back(fmt::format("t={:.2f}s collision of {} with {} '{}' at {:.2f} m/s{}", toSeconds(c.onset),
                                      c.car_id, toString(c.other_kind), c.other_id, c.relative_speed,
                                      c.passive ? " (at rest)" : ""));
  }
  for (const std::string& d : referee.doubleAssignmentDetails()) s.incidents.push_back("double assignment: " + d);
  for (const std::string& id : referee.failedCars()) s.incidents.push_back(id + " reported FAILED");
  return s;
}

std::string toJson(const RunSummary& s) {
  std::string cars;
  for (std::size_t i = 0; i < s.per_car.size(); ++i) {
    const CarTimeline& t = s.per_car[i];
    const CarPhases p = i < s.phases.size() ? s.phases[i] : CarPhases{};
    cars += fmt::format(
        "{}{{\"car_id\": {}, \"arrived_s\": {}, \"parked_s\": {}, \"place\": {}, \"summoned_s\": {}, "
        "\"retrieved_s\": {}, \"time_in_system_s\": {}, \"to_place_s\": {}, \"into_place_s\": {}, "
        "\"out_of_place_s\": {}, \"to_pickup_s\": {}}}",
        cars.empty() ? "" : ", ", jsonString(t.car_id), jsonNumber(t.arrived_s), jsonNumber(t.parked_s),
        jsonStringOrNull(t.place), jsonNumber(t.summoned_s), jsonNumber(t.retrieved_s),
        jsonNumber(t.retrieved_s ? std::optional(*t.retrieved_s - t.arrived_s) : std::nullopt),
        jsonNumber(p.to_place_s), jsonNumber(p.into_place_s), jsonNumber(p.out_of_place_s), jsonNumber(p.to_pickup_s));
  }
  return fmt::format(
      "{{\"success\": {}, \"cars\": {}, \"arrived\": {}, \"parked\": {}, \"retrieved\": {}, \"collisions\": {}, "
      "\"passive_collisions\": {}, \"double_assignments\": {}, \"rejected_messages\": {}, "
      "\"min_pedestrian_distance_m\": {}, \"pedestrians_near_moving_cars\": {}, \"wall_s\": {}, \"sim_s\": {}, "
      "\"cars_per_hour\": {}, \"failed_cars\": {}, \"incidents\": {}, \"recording\": {}, \"picture\": {}, "
      "\"per_car\": [{}]}}\n",
      s.success() ? "true" : "false", s.cars, s.arrived, s.parked, s.retrieved, s.collisions, s.passive_collisions,
      s.double_assignments, s.rejected_messages, jsonNumber(s.min_pedestrian_distance_m),
      s.pedestrians_near_moving_cars, jsonNumber(s.wall_s), jsonNumber(s.sim_s), jsonNumber(s.cars_per_hour),
      jsonList(s.failed_cars), jsonList(s.incidents), jsonStringOrNull(s.recording), jsonStringOrNull(s.picture), cars);
}

std::string toText(const RunSummary& s) {
  std::string out = fmt::format(
      "AVP run summary: {}\n"
      "  cars {} (arrived {}, parked {}, retrieved {}); {:.1f} simulated s in {:.1f} wall s; {:.1f} cars per hour\n"
      "  collisions {} ({} passive); places given twice {}; rejected messages {}\n"
      "  closest approach of a car to a pedestrian {}; pedestrians within 5 m of a moving car {}\n",
      s.success() ? "SUCCESS" : "FAILURE", s.cars, s.arrived, s.parked, s.retrieved, s.sim_s, s.wall_s,
      s.cars_per_hour, s.collisions, s.passive_collisions, s.double_assignments, s.rejected_messages,
      s.min_pedestrian_distance_m ? fmt::format("{:.2f} m", *s.min_pedestrian_distance_m) : "n/a",
      s.pedestrians_near_moving_cars);
  const auto seconds = [](const std::optional<double>& v) { return v ? fmt::format("{:.1f} s", *v) : "-"; };
  for (std::size_t i = 0; i < s.per_car.size(); ++i) {
    const CarTimeline& t = s.per_car[i];
    out += fmt::format("  {:<8} arrived {:6.1f} s, parked {} in {}, retrieved {}\n", t.car_id, t.arrived_s,
                       t.parked_s ? fmt::format("{:6.1f} s", *t.parked_s) : "never", t.place.value_or("-"),
                       t.retrieved_s ? fmt::format("{:.1f} s ({:.1f} s in the car park)", *t.retrieved_s,
                                                   *t.retrieved_s - t.arrived_s)
                                     : "no");
    if (i < s.phases.size()) {
      const CarPhases& p = s.phases[i];
      out += fmt::format("  {:<8} to the place {}, into it {}, out of it {}, to the pick-up {}\n", "",
                         seconds(p.to_place_s), seconds(p.into_place_s), seconds(p.out_of_place_s),
                         seconds(p.to_pickup_s));
    }
  }
  for (const std::string& id : s.failed_cars) out += fmt::format("  {} did not complete its mission\n", id);
  for (const std::string& i : s.incidents) out += "  incident: " + i + "\n";
  if (s.recording) out += "  recording: " + *s.recording + "\n";
  if (s.picture) out += "  picture: " + *s.picture + "\n";
  return out;
}

}  // namespace avp::sim
