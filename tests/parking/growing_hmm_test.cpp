#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "avp/parking/growing_hmm.hpp"

namespace avp::parking {
namespace {

TEST(Gwr, RepresentsTheInputsAndNeverCrowdsBelowThePrecision) {
  GwrConfig c;
  GrowWhenRequired gwr(c);
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> u(0.0, 20.0);
  std::normal_distribution<double> jitter(0.0, 0.05);
  // Points along an L-shaped corridor, over and over.
  std::vector<Vec2> corridor;
  for (double s = 0; s <= 20; s += 0.5) corridor.emplace_back(s, 0.0);
  for (double s = 0.5; s <= 10; s += 0.5) corridor.emplace_back(20.0, s);
  for (int round = 0; round < 30; ++round) {
    for (const Vec2& p : corridor) gwr.learn(p + Vec2(jitter(rng), jitter(rng)));
  }
  // Every input is within about the insertion distance of a node...
  for (const Vec2& p : corridor) {
    EXPECT_LT((gwr.nodes().at(gwr.nearest(p)).weight - p).norm(), c.insertion_distance + 0.2);
  }
  // ...and growth has stopped far short of a node per input.
  EXPECT_LT(gwr.nodes().size(), corridor.size());
  EXPECT_GT(gwr.nodes().size(), 15u);
  const std::size_t before = gwr.nodes().size();
  for (const Vec2& p : corridor) gwr.learn(p);
  EXPECT_LE(gwr.nodes().size(), before + 1);
  // No node was inserted nearer than the precision to the node it grew from:
  // no two nodes are much closer than that.
  int crowded = 0;
  for (const auto& [a, na] : gwr.nodes()) {
    for (const auto& [b, nb] : gwr.nodes()) crowded += a < b && (na.weight - nb.weight).norm() < 0.5 * c.min_distance;
  }
  EXPECT_EQ(crowded, 0);
  EXPECT_GE(gwr.sigma(gwr.nearest({5, 0})), c.min_sigma);
}

// Walkers from (0, 0) along a corridor to a fork at (10, 0), then to B up at
// (20, 8) or to C down at (20, -8), 0.5 s apart at 1.2 m/s.
std::vector<Vec2> walk(bool to_b, double lateral) {
  std::vector<Vec2> out;
  const Vec2 fork(10, 0), end = to_b ? Vec2(20, 8) : Vec2(20, -8);
  for (double s = 0; s < 10; s += 0.6) out.emplace_back(s, lateral);
  const Vec2 dir = (end - fork).normalized();
  for (double s = 0; s <= (end - fork).norm(); s += 0.6) out.push_back(fork + s * dir + Vec2(0, lateral));
  return out;
}

TEST(GrowingHmm, LearnsWhereWalkersGoAndPredictsIt) {
  GrowingHmm hmm;
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> lateral(-0.3, 0.3);
  for (int k = 0; k < 40; ++k) hmm.learn(walk(k % 2 == 0, lateral(rng)));
  EXPECT_EQ(hmm.learnt(), 40u);
  EXPECT_GE(hmm.goals().nodes().size(), 2u);
  // Rows of the transition matrix are distributions, per goal.
  for (const auto& [g, gn] : hmm.goals().nodes()) {
    for (const auto& [i, n] : hmm.states().nodes()) {
      double total = hmm.transition(g, i, i);
      for (std::uint32_t j : hmm.states().neighbours(i)) total += hmm.transition(g, i, j);
      ASSERT_NEAR(total, 1.0, 1e-9);
    }
  }
  const auto goal_near = [&](const std::map<std::uint32_t, double>& p, const Vec2& where) {
    double sum = 0.0;
    for (const auto& [g, q] : p) sum += (hmm.goalCentre(g) - where).norm() < 2.0 ? q : 0.0;
    return sum;
  };
  // Before the fork both goals stay possible...
  const auto c_walk = walk(false, 0.0);
  std::vector<Vec2> seen(c_walk.begin(), c_walk.begin() + 12);  // up to x = 6.6
  auto belief = hmm.filter(seen);
  const auto before = hmm.goalProbabilities(belief);
  EXPECT_GT(goal_near(before, {20, 8}), 0.15);
  EXPECT_GT(goal_near(before, {20, -8}), 0.15);
  // ...past it, the walker heading down goes to C.
  seen.assign(c_walk.begin(), c_walk.begin() + 22);
  belief = hmm.filter(seen);
  const auto after = hmm.goalProbabilities(belief);
  EXPECT_GT(goal_near(after, {20, -8}), 0.9);
  // And 2 s (4 steps) ahead it is further down the C branch.
  const auto ahead = hmm.predict(belief, seen.back(), 4);
  ASSERT_EQ(ahead.size(), 4u);
  const Vec2 truth = c_walk[std::min<std::size_t>(25, c_walk.size() - 1)];
  // Self-loops make the mass lag a walker who keeps going: the prediction is
  // asked to beat standing still by a clear margin, not to be exact.
  const double standing = (seen.back() - truth).norm();
  EXPECT_LT((ahead.back().mean - truth).norm(), 0.75 * standing)
      << ahead.back().mean.transpose() << " vs " << truth.transpose();
  EXPECT_LT(ahead.back().mean.y(), seen.back().y()) << "it keeps going down";
  EXPECT_GT(ahead.back().spread, 0.0);
}

}  // namespace
}  // namespace avp::parking
