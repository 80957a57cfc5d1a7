#pragma once

#include <map>
#include <optional>
#include <string>

#include "avp/car/blind_spot_memory.hpp"
#include "avp/car/car_perception.hpp"
#include "avp/car/future_model.hpp"
#include "avp/protocol/messages.hpp"

namespace avp::car {

struct FutureSourcesConfig {
  // Other cars: their committed trajectories are what they will drive (they
  // end standing in their escape): little doubt, and little growth of it —
  // a blob growing round a standing car would block everyone near it.
  double other_car_spread_m = 0.15;
  double other_car_spread_rate = 0.05;  // m/s
  // A car manoeuvring into its place may need the aisle around it (it
  // reverses at its cusps): others keep this much farther away, so that a
  // car behind does not wall it in.
  double manoeuvring_car_spread_m = 1.5;
  // Another car slower than this (by its status) stands: what the laser
  // sees of it stays in the model as static points.
  double standing_speed_mps = 0.1;
  double status_max_age_s = 2.0;        // an older status is not a car any more
  // The car park's tracks: a car slower than this stands (its track's
  // velocity is noise) and is left to the WOG — as a moving obstacle its
  // growing spread condemned every standing trajectory next to it. A person
  // standing still may walk off: kept.
  double standing_car_speed = 0.8;
  double track_spread_rate = 0.3;       // m/s
  double own_track_radius_m = 1.0;      // a vehicle track this near our middle is us
  // A track of any class whose centre is inside our body grown by this is
  // us: the car park's tracker makes stray tracks of a car's own
  // detections, and as moving obstacles inside the car they held it in
  // emergency. Not more than 0: a person standing at the car must stay in
  // the model (with 0.6 m, cars drove into people waiting at the pick-up
  // zone, whom the BOF, seeing no motion, and the WOG, not yet, missed).
  double own_body_margin_m = 0.0;
  // What the WOG holds inside the car's own body, this far from its sides
  // or more, is not there (the car would have hit it): cells marked before
  // the car came, by someone who stood there. Kept, they put the car in
  // collision with its own model, where no plan starts, for good.
  double own_body_point_inset_m = 0.1;
  // Perception's points this near the map's walls and pillars are left to
  // the map, which has them to the centimetre: the laser's picture of them,
  // each scan placed at the car's estimated pose (a few cm and mrad off),
  // spreads up to 0.2 m in front of them. In front of the wall behind A01
  // those points put the place's stop itself in collision (-0.03 to -0.22 m
  // in a run of seed 3): no path into the place was ever free, and the car
  // drove in and out of it for 150 s.
  double mapped_point_clearance_m = 0.25;
  // The BOF's movers count near the car only (its own short-range view;
  // farther, the car park's tracks say more), and away from the map's walls.
  double bof_mover_range_m = 10.0;
  double bof_wall_clearance_m = 0.75;
};

// What the model of the future learns each cycle (DESIGN.md section 5.4):
// the other cars' committed trajectories (from their status), the car
// park's tracked objects with their predictions (not this car: named by the
// server, or a vehicle at this car's middle — a person beside the car is
// never taken for it), the BOF's movers, and the WOG's occupied points (but
// those of other cars and tracked movers, which are moving obstacles).
// Tracked pedestrians also weight the BOF's velocities. Where the car stands
// in its static obstacles, the model's static slack lets it move but not
// deeper in. With a `memory`, the persons it remembers (seen next to the
// car, then by nobody) stand where they were; `scan`, the car's latest, sees
// their places free. Returns the number of occupied points.
std::size_t updateFutureModel(FutureModel& future, CarPerception& perception, const std::string& self_id,
                              const VehicleParams& params, const Pose2& self, double t,
                              const std::map<std::string, CarStatus>& other_cars, const MovingObjects& tracked,
                              const FutureSourcesConfig& config = {}, BlindSpotMemory* memory = nullptr,
                              const LaserObservation* scan = nullptr);

// How long the car has stood still: since it last moved 2 cm along its
// length by a signed odometer (forward less backward; free of the
// estimate's jitter, which wanders by 0.1 m at rest). A car rocking on its
// brakes by millimetres stands still; one that creeps at 1-4 cm/s does not.
class Standstill {
 public:
  void observe(double odometer_m, double now);
  double stoodFor(double now) const { return since_ ? now - *since_ : 0.0; }

 private:
  double at_ = 0.0;
  std::optional<double> since_;
};

// The model's slack for the map's walls and pillars where the car stands
// (FutureModel::setFieldSlack): grown to the cover's overlap with them
// while the car is in its place (`in_place`: parked, or standing to leave
// it), where its estimate wanders by 0.1 m at rest and the A row's stop is
// 0.07 m from the wall's margin, or when a driving car has stood still for
// kFieldSlackAfterS with at most kFieldSlackMaxM of overlap (stopped by an
// emergency brake with its tail in a pillar's margin, where no plan starts
// out of collision: it stood there for good). Elsewhere, and as the car
// moves, the slack only shrinks to what the car still overlaps, so that a
// car that drives never gains room into a wall (with slack that grew as it
// moved, a car crept along a pillar and touched it). Returns the slack.
inline constexpr double kFieldSlackAfterS = 5.0;
inline constexpr double kFieldSlackMaxM = 0.1;
double updateFieldSlack(FutureModel& future, const Pose2& self, bool in_place, double stood_still_s = 0.0);

}  // namespace avp::car
