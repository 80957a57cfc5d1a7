#include "avp/parking/place_allocator.hpp"

#include <limits>

#include <fmt/format.h>

namespace avp::parking {

std::expected<AllocationPolicy, std::string> parseAllocationPolicy(std::string_view text) {
  if (text == "route-cost") return AllocationPolicy::kLowestRouteCost;
  if (text == "nearest-exit") return AllocationPolicy::kNearestExit;
  return std::unexpected(fmt::format("unknown allocation policy '{}': expected route-cost or nearest-exit", text));
}

bool fits(const Place& place, const VehicleParams& vehicle) {
  return place.width >= vehicle.width + kPlaceWidthMargin && place.length >= vehicle.length + kPlaceLengthMargin;
}

PlaceAllocator::PlaceAllocator(const Premises& premises, const RoutePlanner& planner, AllocationPolicy policy)
    : premises_(premises), planner_(planner), policy_(policy) {}

std::optional<Allocation> PlaceAllocator::allocate(const ParkingState& state, const VehicleParams& vehicle,
                                                   std::size_t from_node, const TrafficLoad* traffic) const {
  std::optional<Allocation> best;
  double best_score = std::numeric_limits<double>::infinity();
  for (const Place& place : premises_.places) {
    const PlaceHold* hold = state.place(place.id);
    if (hold == nullptr || hold->state != PlaceState::kFree || !fits(place, vehicle)) continue;
    const auto node = premises_.lane_graph.nodeIndex(place.approach_node);
    if (!node) continue;
    double score = 0.0;
    if (policy_ == AllocationPolicy::kNearestExit) {
      score = std::numeric_limits<double>::infinity();
      for (const auto& exit : premises_.exits) score = std::min(score, (exit.position - place.pose.translation()).norm());
      if (score > best_score + 1e-9) continue;  // cheap test before routing
    }
    auto route = planner_.plan(from_node, *node, traffic);
    if (!route) continue;
    if (policy_ == AllocationPolicy::kLowestRouteCost) score = route->cost_s;
    // Ties (within a millimetre or a millisecond) go to the smaller id: places are in map order, not id order.
    const bool better = score < best_score - 1e-6 || (score <= best_score + 1e-6 && best && place.id < best->place->id);
    if (!best || better) {
      best_score = std::min(best_score, score);
      best = Allocation{&place, std::move(*route)};
    }
  }
  return best;
}

}  // namespace avp::parking
