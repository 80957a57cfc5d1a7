#include <gtest/gtest.h>

#include "avp/premises/lane_graph.hpp"

namespace avp {
namespace {

// a -> b -> c, b <-> d, c -> a: a triangle with a spur d.
LaneGraph makeGraph(std::vector<LaneGraph::TurnRestriction> restrictions = {}) {
  std::vector<LaneGraph::Node> nodes{{"a", {0, 0}}, {"b", {10, 0}}, {"c", {10, 10}}, {"d", {20, 0}}};
  std::vector<LaneGraph::Edge> edges{{0, 1, 2.0, 3.0, 10.0}, {1, 2, 2.0, 3.0, 10.0}, {2, 0, 2.0, 3.0, 14.1},
                                     {1, 3, 2.0, 3.0, 10.0}, {3, 1, 2.0, 3.0, 10.0}};
  return LaneGraph(std::move(nodes), std::move(edges), std::move(restrictions));
}

TEST(LaneGraph, LooksUpNodesAndOutgoingEdges) {
  const LaneGraph g = makeGraph();
  EXPECT_EQ(g.nodeIndex("c").value(), 2u);
  EXPECT_FALSE(g.nodeIndex("zz").has_value());
  EXPECT_EQ(g.outgoing(1).size(), 2u);
}

TEST(LaneGraph, NoUTurns) {
  const LaneGraph g = makeGraph();
  EXPECT_FALSE(g.turnAllowed(3, 4));  // b -> d then d -> b
  EXPECT_TRUE(g.turnAllowed(4, 1));   // d -> b then b -> c
  EXPECT_FALSE(g.turnAllowed(0, 2));  // edges that do not meet
  // From d a car can only come back: d is a dead end, yet b and c are
  // reachable when starting at d (a standing car may leave either way).
  const auto from_d = g.reachableFrom(3);
  EXPECT_TRUE(from_d[1] && from_d[2] && from_d[0]);
}

TEST(LaneGraph, TurnRestrictionCutsReachability) {
  // Forbid a -> b -> c: from a the only way on is the spur d, whose only
  // exit is the U-turn back to b: c becomes unreachable from a.
  const LaneGraph g = makeGraph({{0, 1, 2}});
  EXPECT_FALSE(g.turnAllowed(0, 1));
  const auto from_a = g.reachableFrom(0);
  EXPECT_TRUE(from_a[1]);
  EXPECT_TRUE(from_a[3]);
  EXPECT_FALSE(from_a[2]);
  // Arriving at b from d the turn to c is still allowed.
  EXPECT_TRUE(g.reachableFrom(3)[2]);
}

}  // namespace
}  // namespace avp
