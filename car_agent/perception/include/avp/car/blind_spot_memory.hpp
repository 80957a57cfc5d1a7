#pragma once

#include <map>
#include <string>
#include <vector>

#include "avp/car/predicted_obstacle.hpp"
#include "avp/car/laser_marking.hpp"
#include "avp/geometry/oriented_box.hpp"

namespace avp::car {

struct BlindSpotMemoryConfig {
  // A person last seen this near the car's body (m) who is then seen by
  // nobody is remembered where they were.
  double near_m = 2.0;
  // For this long at most (s): in the simulator a walker blocked by a car
  // gives up after 10 s; a person who walked off unseen holds the car no longer.
  double hold_s = 20.0;
  // Anyone seen this near a remembered person (m) is that person again
  // (the car park's tracker gives a new id to a track it lost and found).
  double rematch_m = 1.0;
  // A remembered person's own track, seen again, is them if it is no
  // farther from where they were held than rematch_m and a walk at this
  // speed (m/s) since.
  double walking_speed_mps = 2.0;
  // A laser beam that passes this far beyond a remembered person's place
  // (m) sees it free.
  double seen_free_beyond_m = 0.3;
  double radius_m = 0.35;  // of a remembered person's body, as the tracks' pedestrians
  double spread_m = 0.2;   // the doubt about where they stand (it does not grow: they stand)
  // A track seen as a person within this long (s) is still a person when
  // the car park's vote calls it a car, or names it a car (a person beside
  // a car gets the car's detections and votes).
  double person_memory_s = 10.0;
  // A track whose position is this doubtful (m: the root of its
  // covariance's trace) is coasting, not seen: the car park's tracker
  // carries a walker it lost on at their last velocity, so one who stops
  // beside the car, hidden by it, drifts away in the track and is dropped
  // metres off: taken for a sighting, that guess lets the car set off
  // into them.
  // With the default map's cameras (10 Hz, 0.15 m) a tracked walker's
  // spread is 0.15-0.20 m, 0.27 m after two missed frames, 0.36 m after
  // three and 0.55 m after five: the place where they were last seen is
  // then at most 0.3 m behind where a walker who stopped is guessed on.
  // Pinned by BlindSpotMemory.APersonWhoseTrackCoastsAwayStaysWhereLastSeen.
  double seen_spread_m = 0.35;
};

// A person seen next to the car and then by nobody — in the laser's blind
// cone behind its mount, hidden from the car park's sensors by the car
// itself — is still there, and so is one whose track goes on only as a
// coasting guess (seen_spread_m). Forgotten, a person standing at the rear
// bumper goes out of the model of the future, and the car reverses into
// them. They are kept as standing obstacles where they were last seen
// until someone is seen there again (or their own track, where they could
// have walked to), a laser beam passes through the place, or `hold_s` has
// gone by. Pinned by
// BlindSpotMemory.TheModelOfTheFutureKeepsTheRememberedPersonBehindTheCar.
class BlindSpotMemory {
 public:
  explicit BlindSpotMemory(BlindSpotMemoryConfig config = {}) : config_(config) {}

  struct Sighting {
    std::string id;
    Vec2 position;
    // The car park's vote says a person (else it is one only because it
    // was one a moment ago: that does not make it one for longer).
    bool by_vote = true;
    double spread = 0.0;  // the doubt about `position` (m)
  };
  // One cycle at time t: `people`, the persons the car park tracks now (by
  // id, stable across cycles; seen where their spread is within
  // seen_spread_m); `others`, where anything else moving is seen now (the
  // BOF's movers, tracks of other classes); `body`, the car's footprint;
  // `scan`, the car's latest laser scan (none: no place is seen free).
  // Returns the remembered persons, as obstacles standing from now on.
  std::vector<PredictedObstacle> update(double t, const std::vector<Sighting>& people, const std::vector<Vec2>& others,
                                        const OrientedBox& body, const LaserObservation* scan);
  std::size_t remembered() const { return held_.size(); }
  // Whether the track `id` was among the persons of an update, by the car
  // park's vote, in the last person_memory_s before t.
  bool wasPerson(const std::string& id, double t) const;

 private:
  struct Held {
    std::string id;
    Vec2 position;
    double since;
  };
  BlindSpotMemoryConfig config_;
  std::vector<Sighting> near_;  // persons seen near the car at the last cycle
  std::vector<Held> held_;
  std::map<std::string, double> persons_;  // track id -> when last seen as a person
};

// Whether a beam of `scan` passes `beyond_m` or more beyond `q` (the beams
// on either side of its bearing, all of them): the laser sees `q` free.
bool seenFree(const LaserObservation& scan, const Vec2& q, double beyond_m);

}  // namespace avp::car
