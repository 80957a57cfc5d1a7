#pragma once

#include <optional>
#include <string>
#include <vector>

#include "avp/parking/parking_state.hpp"
#include "avp/parking/route_planner.hpp"

namespace avp::parking {

enum class AllocationPolicy {
  kLowestRouteCost,  // the free place reached soonest from the drop-off
  kNearestExit,      // the free place nearest to a pedestrian exit (the driver walks less)
};

std::expected<AllocationPolicy, std::string> parseAllocationPolicy(std::string_view text);
std::string_view toString(AllocationPolicy policy);  // as parseAllocationPolicy reads it

// Room a place must leave around a car, beyond the car's own size.
inline constexpr double kPlaceWidthMargin = 0.4;   // m
inline constexpr double kPlaceLengthMargin = 0.2;  // m

bool fits(const Place& place, const VehicleParams& vehicle);
// Two places of one row, side by side (facing the same way, about one width apart).
bool sideBySide(const Place& a, const Place& b);

struct Allocation {
  const Place* place;
  Route route;  // drop-off node to the place's approach node
};

// Cars that park near each other at the same time manoeuvre in the same
// stretch of aisle and wall each other in (places facing each other across
// an aisle share it): with the route-cost policy, a free place whose
// approach node is within `radius_m` of that of a place reserved for a car
// still on its way costs `penalty_s` more per such place, so that
// successive arrivals spread along the aisles. The same for each car
// leaving its place for the pick-up within `radius_m` of the approach node:
// a place its car has just left is in front of it (a car given it would
// swing in while the other backs out). Pinned by
// ParkingService.SuccessiveArrivalsParkApartUntilTheFirstHasParked and
// ParkingService.APlaceJustLeftIsNotGivenWhileItsCarIsStillInFrontOfIt.
//
// A place beside a taken one (same row, side by side: OCCUPIED, RESERVED
// or out of service) costs `neighbour_penalty_s` more per such neighbour:
// the forward swing into it sweeps the neighbour's car, so the car backs in
// from a start in front of that car, where its driver walks to and from
// the door, and walkers there can hold the car up for minutes. Pinned by
// ParkingService.APlaceBesideATakenOneCostsMore.
struct AllocationSpacing {
  double radius_m = 8.0;
  double penalty_s = 30.0;
  double neighbour_penalty_s = 20.0;
};

// Chooses a free place that fits the vehicle, by policy; ties go to the
// smaller place id, so the choice is deterministic.
class PlaceAllocator {
 public:
  PlaceAllocator(const Premises& premises, const RoutePlanner& planner, AllocationPolicy policy,
                 AllocationSpacing spacing = {});

  // `leaving`: where the cars on their way out of their places are (their middles).
  std::optional<Allocation> allocate(const ParkingState& state, const VehicleParams& vehicle, std::size_t from_node,
                                     const TrafficLoad* traffic, const std::vector<Vec2>& leaving = {}) const;

 private:
  struct Candidate {
    const Place* place;
    std::size_t node;   // its approach node
    double exit_distance;
    std::vector<std::string> neighbours;  // the places side by side with it
  };

  const Premises& premises_;
  const RoutePlanner& planner_;
  AllocationPolicy policy_;
  AllocationSpacing spacing_;
  std::vector<Candidate> by_id_;  // every place, in id order (the state's order)
};

}  // namespace avp::parking
