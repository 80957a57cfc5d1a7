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
  // the model, where neither the BOF (no motion) nor the WOG (not yet) has
  // them.
  double own_body_margin_m = 0.0;
  // What the WOG holds inside the car's own body, this far from its sides
  // or more, is not there (the car would have hit it): cells marked before
  // the car came, by someone who stood there. Kept, they put the car in
  // collision with its own model, where no plan starts, for good.
  double own_body_point_inset_m = 0.1;
  // Perception's points this near the map's walls and pillars are left to
  // the map, which has them to the centimetre: the laser's picture of them,
  // each scan placed at the car's estimated pose (a few cm and mrad off),
  // spreads up to 0.2 m in front of them, enough to put a place's stop in
  // collision so that no path into the place is ever free.
  double mapped_point_clearance_m = 0.25;
  // The BOF's movers count near the car only (its own short-range view;
  // farther, the car park's tracks say more), and away from the map's walls.
  double bof_mover_range_m = 10.0;
  double bof_wall_clearance_m = 0.75;
  // Other cars' covers, from their status: the body and this margin.
  double other_car_cover_margin_m = 0.1;
  // What stands within this of a standing car's footprint (by its status)
  // is that car, whose trajectory says more.
  double other_car_body_margin_m = 0.5;
  // The car park's tracks as obstacles: a car as discs of its body (ends
  // inset this far), a person as a disc.
  double tracked_car_end_inset_m = 0.9;
  double tracked_person_radius_m = 0.35;
  // A track faster than this moves: perception's cells within a reach of it
  // are its own trace (a car's, a person's), not what stands.
  double tracked_mover_speed = 0.3;
  double tracked_car_reach_m = 2.8;
  double tracked_person_reach_m = 0.8;
  // Perception's static slack grows only while the car has not moved this far
  // since it was set (the model changed under it), never as it drives.
  double slack_grows_within_m = 0.05;
};

// What the model of the future learns each cycle (docs/design.md, Sources):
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

// How long the car has stood still: since it last moved `within_m` along
// its length by a signed odometer (forward less backward; free of the
// estimate's jitter, which wanders by 0.1 m at rest). A car rocking on its
// brakes by millimetres stands still; one that creeps at 1-4 cm/s does not.
class Standstill {
 public:
  explicit Standstill(double within_m) : within_m_(within_m) {}
  void observe(double odometer_m, double now);
  double stoodFor(double now) const { return since_ ? now - *since_ : 0.0; }

 private:
  double within_m_;
  double at_ = 0.0;
  std::optional<double> since_;
};

struct FieldSlackConfig {
  // A driving car that has stood still this long with at most `max_overlap_m`
  // of its cover in the map's walls and pillars gets slack there; deeper,
  // its estimate is off or it touches, and it had better stand.
  double after_s = 5.0;
  double max_overlap_m = 0.1;
  // The slack is this much more than the overlap: the way out is checked
  // with the speed's margin, which the first centimetres out would not make up.
  double extra_m = 0.01;
  // Standing still is moving at most this far by the odometer (Standstill).
  double still_within_m = 0.02;
};

// The model's slack for the map's walls and pillars where the car stands
// (FutureModel::setFieldSlack): grown to the cover's overlap with them
// while the car is in its place (`in_place`: parked, or standing to leave
// it), where the stop may leave the cover a few centimetres from a wall's
// margin and the estimate of a car at rest wanders by 0.1 m, or when a
// driving car has stood still for `after_s` with at most `max_overlap_m` of
// overlap (stopped by an emergency brake with its tail in a pillar's
// margin, where no plan starts out of collision). Elsewhere, and as the car
// moves, the slack only shrinks to what the car still overlaps, so that a
// car that drives never gains room into a wall. Returns the slack
// (tests/car: FutureSources.TheMapsSlack*).
double updateFieldSlack(FutureModel& future, const Pose2& self, bool in_place, double stood_still_s = 0.0,
                        const FieldSlackConfig& config = {});

}  // namespace avp::car
