#include "avp/parking/place_allocator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace avp::parking {

std::expected<AllocationPolicy, std::string> parseAllocationPolicy(std::string_view text) {
  if (text == "route-cost") return AllocationPolicy::kLowestRouteCost;
  if (text == "nearest-exit") return AllocationPolicy::kNearestExit;
  return std::unexpected(fmt::format("unknown allocation policy '{}': expected route-cost or nearest-exit", text));
}

std::string_view toString(AllocationPolicy policy) {
  return policy == AllocationPolicy::kNearestExit ? "nearest-exit" : "route-cost";
}

bool fits(const Place& place, const VehicleParams& vehicle) {
  return place.width >= vehicle.width + kPlaceWidthMargin && place.length >= vehicle.length + kPlaceLengthMargin;
}

PlaceAllocator::PlaceAllocator(const Premises& premises, const RoutePlanner& planner, AllocationPolicy policy,
                               AllocationSpacing spacing)
    : premises_(premises), planner_(planner), policy_(policy), spacing_(spacing) {
  for (const Place& place : premises_.places) {
    double exit_distance = std::numeric_limits<double>::infinity();
    for (const auto& exit : premises_.exits) {
      exit_distance = std::min(exit_distance, (exit.position - place.pose.translation()).norm());
    }
    by_id_.push_back({&place, premises_.lane_graph.nodeIndex(place.approach_node).value_or(0), exit_distance, {}});
  }
  std::sort(by_id_.begin(), by_id_.end(), [](const Candidate& a, const Candidate& b) { return a.place->id < b.place->id; });
  for (Candidate& c : by_id_) {
    for (const Place& other : premises_.places) {
      if (sideBySide(*c.place, other)) c.neighbours.push_back(other.id);
    }
  }
}

bool sideBySide(const Place& a, const Place& b) {
  if (std::abs(normalizeAngle(a.pose.heading() - b.pose.heading())) > 0.2) return false;
  // b's centre in a's frame: one half-width plus the other across (their
  // sides on one line), not ahead or behind.
  const Vec2 d = a.pose.inverseTransformPoint(b.pose.translation());
  return std::abs(d.x()) < 0.25 * a.length && std::abs(std::abs(d.y()) - 0.5 * (a.width + b.width)) < 0.3;
}

std::optional<Allocation> PlaceAllocator::allocate(const ParkingState& state, const VehicleParams& vehicle,
                                                   std::size_t from_node, const TrafficLoad* traffic,
                                                   const std::vector<Vec2>& leaving) const {
  // One pass gives the route cost to every approach node; the chosen place
  // alone is then routed. Places are visited in id order, alongside the
  // state's (also id-ordered) map, and only a strictly better score replaces
  // the best so far: ties go to the smaller id.
  const std::vector<double> cost = planner_.costsFrom(from_node, traffic);
  const auto stateOf = [&](const Candidate& c, auto& hold) -> const PlaceHold* {
    while (hold != state.places().end() && hold->first < c.place->id) ++hold;
    return hold == state.places().end() || hold->first != c.place->id ? nullptr : &hold->second;
  };
  // Where a car manoeuvres into a place: in front of it, at its approach
  // node (the places facing each other across the aisle share it).
  const auto approachOf = [&](const Candidate& c) { return premises_.lane_graph.nodes()[c.node].position; };
  std::vector<Vec2> reserved;
  if (policy_ == AllocationPolicy::kLowestRouteCost && spacing_.penalty_s > 0.0) {
    auto hold = state.places().begin();
    for (const Candidate& c : by_id_) {
      const auto* s = stateOf(c, hold);
      if (s != nullptr && s->state == PlaceState::kReserved) reserved.push_back(approachOf(c));
    }
    reserved.insert(reserved.end(), leaving.begin(), leaving.end());
  }
  const Candidate* best = nullptr;
  double best_score = std::numeric_limits<double>::infinity();
  auto hold = state.places().begin();
  for (const Candidate& c : by_id_) {
    const auto* s = stateOf(c, hold);
    if (s == nullptr) continue;
    if (s->state != PlaceState::kFree || !fits(*c.place, vehicle) || !std::isfinite(cost[c.node])) continue;
    double score = policy_ == AllocationPolicy::kNearestExit ? c.exit_distance : cost[c.node];
    for (const Vec2& r : reserved) {
      if ((r - approachOf(c)).norm() <= spacing_.radius_m) score += spacing_.penalty_s;
    }
    if (policy_ == AllocationPolicy::kLowestRouteCost) {
      for (const std::string& n : c.neighbours) {
        const PlaceHold* beside = state.place(n);
        if (beside != nullptr && beside->state != PlaceState::kFree) score += spacing_.neighbour_penalty_s;
      }
    }
    if (score < best_score - 1e-6) {
      best = &c;
      best_score = score;
    }
  }
  if (best == nullptr) return std::nullopt;
  auto route = planner_.plan(from_node, best->node, traffic);
  if (!route) return std::nullopt;
  return Allocation{best->place, std::move(*route)};
}

}  // namespace avp::parking
