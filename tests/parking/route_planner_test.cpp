#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "avp/parking/route_planner.hpp"
#include "avp/premises/premises_loader.hpp"

namespace avp::parking {
namespace {

// Every path from `from` to `to` that a car may drive (no U-turns, turn
// restrictions honoured, no edge twice), by depth-first enumeration.
double bruteForceCost(const LaneGraph& g, std::size_t from, std::size_t to) {
  double best = std::numeric_limits<double>::infinity();
  std::vector<bool> used(g.edges().size(), false);
  std::function<void(std::size_t, std::ptrdiff_t, double)> walk = [&](std::size_t node, std::ptrdiff_t in, double cost) {
    if (node == to) {
      best = std::min(best, cost);
      return;
    }
    for (std::size_t e : g.outgoing(node)) {
      if (used[e] || (in >= 0 && !g.turnAllowed(static_cast<std::size_t>(in), e))) continue;
      used[e] = true;
      walk(g.edges()[e].to, static_cast<std::ptrdiff_t>(e), cost + g.edges()[e].length / g.edges()[e].speed_limit_mps);
      used[e] = false;
    }
  };
  walk(from, -1, 0.0);
  return best;
}

LaneGraph randomGraph(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> coord(0.0, 50.0), speed(1.0, 3.0), u(0.0, 1.0);
  std::vector<LaneGraph::Node> nodes;
  for (int i = 0; i < n; ++i) nodes.push_back({fmt::format("n{}", i), {coord(rng), coord(rng)}});
  std::vector<LaneGraph::Edge> edges;
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      if (a == b || u(rng) > 0.3) continue;
      edges.push_back({static_cast<std::size_t>(a), static_cast<std::size_t>(b), speed(rng), 3.0,
                       (nodes[a].position - nodes[b].position).norm()});
    }
  }
  std::vector<LaneGraph::TurnRestriction> restrictions;
  for (int k = 0; k < n; ++k) {
    const auto& e1 = edges[rng() % edges.size()];
    for (const auto& e2 : edges) {
      if (e2.from == e1.to && e2.to != e1.from) {
        restrictions.push_back({e1.from, e1.to, e2.to});
        break;
      }
    }
  }
  return LaneGraph(std::move(nodes), std::move(edges), std::move(restrictions));
}

TEST(RoutePlanner, OptimalAgainstBruteForceOnRandomGraphs) {
  std::mt19937_64 rng(42);
  int compared = 0, unreachable = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const LaneGraph g = randomGraph(rng, 7);
    const RoutePlanner planner(g, 0.0);
    for (std::size_t from = 0; from < 7; ++from) {
      for (std::size_t to = 0; to < 7; ++to) {
        if (from == to) continue;
        const double expected = bruteForceCost(g, from, to);
        const auto route = planner.plan(from, to);
        if (!std::isfinite(expected)) {
          EXPECT_FALSE(route.has_value());
          EXPECT_FALSE(std::isfinite(planner.costsFrom(from)[to]));
          ++unreachable;
          continue;
        }
        ASSERT_TRUE(route.has_value()) << route.error();
        EXPECT_NEAR(route->cost_s, expected, 1e-9);
        EXPECT_NEAR(planner.costsFrom(from)[to], expected, 1e-9) << "one-to-all agrees";
        // The route itself is drivable: consecutive edges, allowed turns.
        for (std::size_t i = 0; i + 1 < route->edges.size(); ++i) {
          EXPECT_TRUE(g.turnAllowed(route->edges[i], route->edges[i + 1]));
        }
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 500);
  EXPECT_GT(unreachable, 0) << "the random graphs should include unreachable pairs";
}

TEST(RoutePlanner, OneWayAislesAndTurnRestrictionsOnTheDefaultMap) {
  const auto premises = loadPremisesFile(std::string(AVP_MAPS_DIR) + "/default.textproto");
  ASSERT_TRUE(premises.has_value());
  const LaneGraph& g = premises->lane_graph;
  const RoutePlanner planner(g);
  // Aisle 2 is one-way westbound: from a2_01 to a2_15 means going round.
  const auto route = planner.plan(*g.nodeIndex("a2_01"), *g.nodeIndex("a2_15"));
  ASSERT_TRUE(route.has_value());
  const double straight = (g.nodes()[*g.nodeIndex("a2_15")].position - g.nodes()[*g.nodeIndex("a2_01")].position).norm();
  EXPECT_GT(route->length_m, 2.0 * straight);
  // From the drop-off, no turn north at a1_w (the restriction).
  const auto to_a2 = planner.plan(*g.nodeIndex("dropoff"), *g.nodeIndex("a2_01"));
  ASSERT_TRUE(to_a2.has_value());
  ASSERT_GE(to_a2->nodes.size(), 3u);
  EXPECT_NE(g.nodes()[to_a2->nodes[2]].id, "w_mid");
}

TEST(RoutePlanner, UnreachableIsAnErrorNotAHang) {
  std::vector<LaneGraph::Node> nodes{{"a", {0, 0}}, {"b", {10, 0}}, {"c", {20, 0}}};
  std::vector<LaneGraph::Edge> edges{{0, 1, 2.0, 3.0, 10.0}};
  const LaneGraph g(std::move(nodes), std::move(edges), {});
  const RoutePlanner planner(g);
  const auto route = planner.plan(0, 2);
  ASSERT_FALSE(route.has_value());
  EXPECT_NE(route.error().find("no route"), std::string::npos);
}

TEST(RoutePlanner, TrafficSpreadsCars) {
  // Two equal ways from a to d: via b or via c. A car routed via one makes the other cheaper.
  std::vector<LaneGraph::Node> nodes{{"a", {0, 0}}, {"b", {10, 5}}, {"c", {10, -5}}, {"d", {20, 0}}};
  const double l = std::hypot(10.0, 5.0);
  std::vector<LaneGraph::Edge> edges{{0, 1, 2.0, 3.0, l}, {1, 3, 2.0, 3.0, l}, {0, 2, 2.0, 3.0, l}, {2, 3, 2.0, 3.0, l}};
  const LaneGraph g(std::move(nodes), std::move(edges), {});
  const RoutePlanner planner(g, 4.0);
  TrafficLoad traffic;
  const auto first = planner.plan(0, 3, &traffic);
  traffic.add(*first);
  const auto second = planner.plan(0, 3, &traffic);
  EXPECT_NE(first->nodes[1], second->nodes[1]);
  traffic.remove(*first);
  EXPECT_EQ(traffic.carsOn(first->edges[0]), 0);
}

TEST(RoutePlanner, ItineraryCornersAreRoundedToTheTurningRadius) {
  // An L: 30 m east then 30 m north; radius 5 m fits.
  std::vector<LaneGraph::Node> nodes{{"a", {0, 0}}, {"b", {30, 0}}, {"c", {30, 30}}};
  std::vector<LaneGraph::Edge> edges{{0, 1, 2.0, 3.0, 30.0}, {1, 2, 2.0, 3.0, 30.0}};
  const LaneGraph g(std::move(nodes), std::move(edges), {});
  const RoutePlanner planner(g);
  const auto route = planner.plan(0, 2);
  const auto waypoints = planner.itinerary(*route, 5.0, 0.5);
  ASSERT_GT(waypoints.size(), 100u);
  double max_curvature = 0.0;
  for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
    const double ds = (waypoints[i + 1].pose.translation() - waypoints[i].pose.translation()).norm();
    const double dh = std::abs(normalizeAngle(waypoints[i + 1].pose.heading() - waypoints[i].pose.heading()));
    ASSERT_GT(ds, 1e-6);
    max_curvature = std::max(max_curvature, dh / ds);
  }
  EXPECT_LE(max_curvature, 1.0 / 5.0 + 0.01);
  // The arc keeps 5 m from the corner's centre (30 - 5, 5): every waypoint near the corner is on it.
  int on_arc = 0;
  for (const auto& w : waypoints) {
    const Vec2 p = w.pose.translation();
    if (p.x() > 25.01 && p.y() < 4.99) {
      EXPECT_NEAR((p - Vec2(25, 5)).norm(), 5.0, 1e-9);
      ++on_arc;
    }
  }
  EXPECT_GT(on_arc, 5);
  EXPECT_NEAR(waypoints.back().pose.y(), 30.0, 1e-9);
  EXPECT_DOUBLE_EQ(waypoints.front().speed_limit, 2.0);
}

}  // namespace
}  // namespace avp::parking
