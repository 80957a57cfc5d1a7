#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "avp/protocol/messages.hpp"
#include "avp/sim/world.hpp"

namespace avp::sim {

struct RefereeConfig {
  double near_pedestrian_m = 5.0;  // a pedestrian this close to a moving AVP car "met" it
  double moving_speed = 0.1;       // m/s: slower counts as at rest
  double trace_interval_s = 0.5;   // spacing of the recorded paths
};

// Where a car's time went, in simulated seconds (none where the phase did
// not end): from its place assignment to its first MANOEUVRING report (the
// start of the manoeuvre into the place), from there to its PARKED report,
// from its retrieval assignment until its middle is out of the place, and
// from there to its AT_PICKUP report.
struct CarPhases {
  std::optional<double> to_place_s;
  std::optional<double> into_place_s;
  std::optional<double> out_of_place_s;
  std::optional<double> to_pickup_s;
};

// A path over time, for the picture.
struct Trace {
  std::vector<Vec2> points;
};

// Judges a run of the whole system from outside, the way a person watching
// it would: what the parking server assigned, what the cars said and what
// the world's ground truth shows. It counts what must never happen (a place
// given to a second car while the first still holds it, or one a parked car
// stands in), keeps each car's latest word and the paths of everyone, and
// sums the rejected-message counters the processes publish.
class DemoReferee {
 public:
  DemoReferee(const Premises& premises, RefereeConfig config = {});

  void assignment(const Assignment& a, const World& world);
  void carStatus(const CarStatus& s);
  void diagnostics(const Diagnostics& d);
  // After each world step (or at any rate faster than trace_interval_s).
  void observe(const World& world);

  int doubleAssignments() const { return static_cast<int>(double_assignments_.size()); }
  // "place P-12 to car-2 while car-1 holds it", one per offence.
  const std::vector<std::string>& doubleAssignmentDetails() const { return double_assignments_; }
  // Distinct pedestrians that came within near_pedestrian_m of a moving AVP car.
  std::size_t pedestriansNearMovingCars() const { return pedestrians_near_moving_cars_.size(); }
  // The latest counters of every process, "rejected.*" summed.
  std::uint64_t rejectedMessages() const;
  // Cars that ever reported FAILED.
  const std::set<std::string>& failedCars() const { return failed_; }

  std::optional<MissionState> mission(const std::string& car_id) const;
  // The car's phase times so far. Pinned by DemoReferee.TimesEachPhaseOfAVisit.
  CarPhases phases(const std::string& car_id) const;
  // The place of the car's latest assignment (to park in, or to leave).
  std::optional<std::string> place(const std::string& car_id) const;
  // Along the latest itinerary, from the point nearest to the car to its end
  // (0 when parked or at the pick-up zone); none without an itinerary.
  std::optional<double> distanceToGo(const std::string& car_id, const World& world) const;
  // One line per car in the world or done with it: state, place, distance to go.
  std::string progress(const World& world) const;

  const std::map<std::string, Trace>& carPaths() const { return car_paths_; }
  const std::map<std::string, Trace>& pedestrianPaths() const { return pedestrian_paths_; }

 private:
  struct Hold {
    std::string car_id;
    bool leaving = false;  // retrieval assigned: held until the car's middle is out of the place
  };

  // The moments that end the phases of a visit (simulated seconds).
  struct Moments {
    std::optional<double> assigned, manoeuvring, parked, summoned, out_of_place, at_pickup;
  };

  const Premises& premises_;
  RefereeConfig config_;
  std::map<std::string, Moments> moments_;  // by car
  std::map<std::string, Hold> holds_;  // by place
  std::map<std::string, Assignment> assignments_;  // latest per car
  std::map<std::string, CarStatus> statuses_;      // latest per car
  std::map<std::string, std::uint64_t> rejected_by_process_;
  std::vector<std::string> double_assignments_;
  std::set<std::string> failed_;
  std::set<std::string> pedestrians_near_moving_cars_;
  std::map<std::string, Trace> car_paths_;
  std::map<std::string, Trace> pedestrian_paths_;
  std::optional<TimeNs> next_trace_;
};

}  // namespace avp::sim
