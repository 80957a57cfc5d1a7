#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "avp/parking/growing_hmm.hpp"
#include "avp/parking/motion_filter.hpp"
#include "avp/parking/motion_prediction.hpp"

namespace avp::parking {
namespace {

TEST(Gwr, CoversThreeSegmentsAndStopsGrowingAtThePrecision) {
  GwrConfig c;
  GrowWhenRequired gwr(c);
  std::mt19937_64 rng(41);
  std::normal_distribution<double> jitter(0.0, 0.05);
  // Points on three segments: along y = 0, up x = 20, and a separate one at y = 15.
  std::vector<Vec2> shape;
  for (double s = 0; s <= 20; s += 0.25) shape.emplace_back(s, 0.0);
  for (double s = 0.25; s <= 10; s += 0.25) shape.emplace_back(20.0, s);
  for (double s = 0; s <= 12; s += 0.25) shape.emplace_back(s, 15.0);
  std::uniform_int_distribution<std::size_t> pick(0, shape.size() - 1);
  for (int k = 0; k < 20000; ++k) gwr.learn(shape[pick(rng)] + Vec2(jitter(rng), jitter(rng)));
  // Every point of the distribution is within about the insertion distance of a node...
  for (const Vec2& p : shape) {
    EXPECT_LT((gwr.nodes().at(gwr.nearest(p)).weight - p).norm(), c.insertion_distance + 0.2) << p.transpose();
  }
  // ...every node lies on a segment (no node stranded between them)...
  for (const auto& [id, n] : gwr.nodes()) {
    const Vec2 w = n.weight;
    const double off = std::min({std::abs(w.y()) + std::max(0.0, w.x() - 20.0), std::abs(w.x() - 20.0) + std::max(0.0, w.y() - 10.0),
                                 std::abs(w.y() - 15.0) + std::max(0.0, w.x() - 12.0)});
    EXPECT_LT(off, 0.5) << w.transpose();
  }
  // ...and growth has stopped: the precision bounds the number of nodes (the
  // segments' 42 m at no closer than min_distance), and more of the same
  // grows nothing.
  EXPECT_LE(gwr.nodes().size(), static_cast<std::size_t>(42.0 / c.min_distance));
  EXPECT_GT(gwr.nodes().size(), 20u);
  const std::size_t before = gwr.nodes().size();
  for (int k = 0; k < 2000; ++k) gwr.learn(shape[pick(rng)] + Vec2(jitter(rng), jitter(rng)));
  EXPECT_LE(gwr.nodes().size(), before + 1);
  int crowded = 0;
  for (const auto& [a, na] : gwr.nodes()) {
    for (const auto& [b, nb] : gwr.nodes()) crowded += a < b && (na.weight - nb.weight).norm() < 0.5 * c.min_distance;
  }
  EXPECT_EQ(crowded, 0);
  EXPECT_GE(gwr.sigma(gwr.nearest({5, 0})), c.min_sigma);
}

TEST(Gwr, ANodeWhoseEdgesAllAgeOutIsRemoved) {
  // A - B - C on a line; inputs between B and C make B the winner and C the
  // runner-up every time, so B-C is refreshed and B-A ages by one per input.
  GwrConfig c;
  c.insertion_distance = 100.0;  // nothing grows
  c.max_edge_age = 5;
  GrowWhenRequired gwr(c);
  gwr.restore({{1, {Vec2(0, 0)}}, {2, {Vec2(1, 0)}}, {3, {Vec2(2, 0)}}}, {{1, 2, 0}, {2, 3, 0}}, 4);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(gwr.learn({1.4, 0.0}), 2u);
  EXPECT_TRUE(gwr.nodes().contains(1)) << "age 5 is not beyond 5";
  EXPECT_TRUE(gwr.takeRemoved().empty());
  gwr.learn({1.4, 0.0});
  EXPECT_FALSE(gwr.nodes().contains(1));
  EXPECT_EQ(gwr.takeRemoved(), std::vector<std::uint32_t>{1});
  EXPECT_EQ(gwr.edgeCount(), 1u);
}

// A growing HMM whose state network learning does not change: these nodes
// and edges, ids as given.
GrowingHmm onFixedStates(std::map<std::uint32_t, GrowWhenRequired::Node> nodes,
                         const std::vector<GrowWhenRequired::Edge>& edges) {
  GrowingHmmConfig c;
  c.states.insertion_distance = 100.0;  // nothing grows
  c.states.winner_rate = 0.0;           // nothing moves
  c.states.neighbour_rate = 0.0;
  c.states.max_edge_age = 1000000;      // nothing ages out
  GrowingHmm hmm(c);
  GrowWhenRequired states(c.states);
  const std::uint32_t next_id = nodes.empty() ? 1 : nodes.rbegin()->first + 1;
  states.restore(std::move(nodes), edges, next_id);
  hmm.restore(states, GrowWhenRequired(c.goals), {}, 0);
  return hmm;
}

// Four states on a line 1 m apart (ids 1..4), edges between neighbours.
GrowingHmm fixedLine() {
  return onFixedStates({{1, {Vec2(0, 0)}}, {2, {Vec2(1, 0)}}, {3, {Vec2(2, 0)}}, {4, {Vec2(3, 0)}}},
                       {{1, 2, 0}, {2, 3, 0}, {3, 4, 0}});
}

TEST(GrowingHmm, CountsTheTransitionsOfHandMadeTrajectories) {
  GrowingHmm hmm = fixedLine();
  const std::vector<Vec2> east{{0, 0}, {0, 0}, {1, 0}, {2, 0}, {2, 0}, {3, 0}};
  EXPECT_EQ(hmm.stateSequence(0, east), (std::vector<std::uint32_t>{1, 1, 2, 3, 3, 4}));
  hmm.learn(east);
  hmm.learn(east);
  ASSERT_EQ(hmm.goals().nodes().size(), 1u);
  const std::uint32_t g = hmm.goals().nodes().begin()->first;
  // Counts per learn: (1,1) (1,2) (2,3) (3,3) (3,4); alpha = 0.1.
  EXPECT_NEAR(hmm.transition(g, 1, 1), 2.1 / 4.2, 1e-12);
  EXPECT_NEAR(hmm.transition(g, 1, 2), 2.1 / 4.2, 1e-12);
  EXPECT_NEAR(hmm.transition(g, 2, 3), 2.1 / 2.3, 1e-12);  // 2's successors: 2, 1, 3
  EXPECT_NEAR(hmm.transition(g, 2, 1), 0.1 / 2.3, 1e-12);
  EXPECT_NEAR(hmm.transition(g, 3, 3), 2.1 / 4.3, 1e-12);
  EXPECT_NEAR(hmm.transition(g, 3, 4), 2.1 / 4.3, 1e-12);
  EXPECT_NEAR(hmm.transition(g, 4, 4), 0.5, 1e-12) << "a row without counts is uniform";
  EXPECT_EQ(hmm.transition(g, 1, 3), 0.0) << "no edge, no transition";
  // The frozen model agrees, row by row.
  const auto m = hmm.model();
  ASSERT_EQ(m->states(), 4u);
  for (std::uint32_t i = 0; i < 4; ++i) {
    const auto next = m->successors(i);
    const auto p = m->row(0, i);
    double total = 0.0;
    for (std::size_t k = 0; k < next.size(); ++k) {
      EXPECT_NEAR(p[k], hmm.transition(g, m->state_ids[i], m->state_ids[next[k]]), 1e-12);
      total += p[k];
    }
    EXPECT_NEAR(total, 1.0, 1e-12);
  }
  // Where the walkers went next, self-loops aside: 1 -> 2 -> 3 -> 4, then nowhere.
  EXPECT_EQ(m->next_hop[0], 1u);
  EXPECT_EQ(m->next_hop[1], 2u);
  EXPECT_EQ(m->next_hop[2], 3u);
  EXPECT_EQ(m->next_hop[3], MotionModel::kNone);
  EXPECT_TRUE(m->flow[1].isApprox(Vec2(1, 0)));
}

TEST(GrowingHmm, LearnsWhereWalkersWentOnFromEachStateMeasuredFromWhereTheyCrossedItsCentroid) {
  GrowingHmm hmm = fixedLine();
  // East 0.2 m either side of the line, then north to (2, 1): one goal.
  const std::vector<Vec2> left{{0, 0.2}, {0.4, 0.2}, {0.8, 0.2}, {1.2, 0.2}, {1.6, 0.2}, {2, 0.2}, {2, 0.6}, {2, 1}};
  const std::vector<Vec2> right{{0, -0.2}, {0.4, -0.2}, {0.8, -0.2}, {1.2, -0.2}, {1.6, -0.2}, {2, -0.2},
                                {2, 0.2}, {2, 0.6}, {2, 1}};
  EXPECT_EQ(hmm.stateSequence(0, left), (std::vector<std::uint32_t>{1, 1, 2, 2, 3, 3, 3, 3}));
  hmm.learn(left);
  hmm.learn(right);
  ASSERT_EQ(hmm.goals().nodes().size(), 1u);
  const std::uint32_t g = hmm.goals().nodes().begin()->first;
  // In state 2 (centroid (1, 0)) at x = 0.8 and 1.2, heading east: each
  // measured from (1, +-0.2), 0.2 m behind or ahead, so both give the same
  // way on every 0.5 m from there: 1.5 m along, 2 m (the corner), then
  // north. The left walk ends 2.8 m along (1.8 m from x = 1), the right one
  // 3.2 m (2.2 m): the 4th step only on the right, twice.
  const GrowingHmm::OnwardPath& path = hmm.counts().onward.at(g).at(2);
  EXPECT_EQ(path.visits, 4.0);
  ASSERT_EQ(path.sum.size(), 24u);
  const std::vector<Vec2> way{{0.5, 0}, {1, 0}, {1, 0.5}, {1, 1}};
  const std::vector<double> reached{4, 4, 4, 2, 0};
  for (std::size_t k = 0; k < reached.size(); ++k) {
    EXPECT_EQ(path.reached[k], reached[k]) << k;
    if (k < way.size()) {
      EXPECT_NEAR((path.sum[k] - reached[k] * way[k]).norm(), 0.0, 1e-9) << k;
    }
  }
  // The model's path: the mean while at least half of them went on; it
  // ends there, where they stopped.
  const auto m = hmm.model();
  const auto on = m->onwardPath(0, 1);  // state 2 is the second
  ASSERT_EQ(on.size(), 4u);
  for (std::size_t k = 0; k < on.size(); ++k) EXPECT_NEAR((on[k] - way[k]).norm(), 0.0, 1e-9) << k;
  EXPECT_FALSE(m->onwardPathGoesOn(0, 1));
  // State 4 (3, 0) was never visited: no path.
  EXPECT_TRUE(m->onwardPath(0, 3).empty());
  // Their heading in state 3, the corner where they ended (no state to go
  // on to): each observation's way over the last two steps, as a unit
  // vector: east, east, north-east, north on the left; east, east,
  // north-east, north, north on the right.
  const double d = std::sqrt(0.5);
  const Vec2 came = Vec2(1, 0) * 4 + Vec2(d, d) * 2 + Vec2(0, 1) * 3;
  EXPECT_EQ(m->next_hop[2], MotionModel::kNone);
  EXPECT_NEAR((m->flow[2] - came.normalized()).norm(), 0.0, 1e-9) << m->flow[2].transpose();
}

TEST(GrowingHmm, KeepsEachGoalsTransitionsApartAndLearnsHowOftenEachIsTheEnd) {
  GrowingHmm hmm = fixedLine();
  const std::vector<Vec2> east{{0, 0}, {1, 0}, {2, 0}, {3, 0}};
  const std::vector<Vec2> west{{3, 0}, {2, 0}, {1, 0}, {0, 0}};
  hmm.learn(east);
  for (int k = 0; k < 3; ++k) hmm.learn(west);
  ASSERT_EQ(hmm.goals().nodes().size(), 2u);
  const std::uint32_t to_east = hmm.goals().nearest({3, 0}), to_west = hmm.goals().nearest({0, 0});
  ASSERT_NE(to_east, to_west);
  EXPECT_NEAR((hmm.goalCentre(to_west) - Vec2(0, 0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(hmm.transition(to_east, 2, 3), 1.1 / 1.3, 1e-12);
  EXPECT_NEAR(hmm.transition(to_east, 2, 1), 0.1 / 1.3, 1e-12);
  EXPECT_NEAR(hmm.transition(to_west, 2, 1), 3.1 / 3.3, 1e-12);
  EXPECT_NEAR(hmm.transition(to_west, 2, 3), 0.1 / 3.3, 1e-12);
  // p(goal): (ended + 1) / (learnt + goals) = 2/6 and 4/6.
  const auto m = hmm.model();
  for (std::uint32_t g = 0; g < m->goals(); ++g) {
    EXPECT_NEAR(m->goal_prior[g], m->goal_ids[g] == to_east ? 2.0 / 6.0 : 4.0 / 6.0, 1e-12);
  }
}

TEST(GrowingHmm, CountsEachJourneyByTheGoalItsTrajectoryStartedAt) {
  // Eleven states 1 m apart on a line (ids 1..11 at x = 0..10).
  std::map<std::uint32_t, GrowWhenRequired::Node> nodes;
  std::vector<GrowWhenRequired::Edge> edges;
  for (std::uint32_t id = 1; id <= 11; ++id) {
    nodes[id] = {Vec2(static_cast<double>(id - 1), 0.0)};
    if (id > 1) edges.push_back({id - 1, id, 0});
  }
  GrowingHmm hmm = onFixedStates(nodes, edges);
  const auto walk = [](double from, double to) {
    std::vector<Vec2> out;
    const double step = to > from ? 1.0 : -1.0;
    for (double x = from; step * (to - x) >= -1e-9; x += step) out.emplace_back(x, 0.0);
    return out;
  };
  hmm.learn(walk(10, 0));  // no goal known yet: from nowhere
  hmm.learn(walk(0, 10));  // from the goal at x = 0 to a new one at 10
  hmm.learn(walk(10, 0));  // from 10 back to 0
  hmm.learn(walk(5, 0));   // 5 m from both goals (origin_radius_m 3): from nowhere
  ASSERT_EQ(hmm.goals().nodes().size(), 2u);
  const std::uint32_t west = hmm.goals().nearest({0, 0}), east = hmm.goals().nearest({10, 0});
  EXPECT_EQ(hmm.originOf({0.5, 0.5}), west);
  EXPECT_EQ(hmm.originOf({5, 0}), 0u);
  const auto& c = hmm.counts();
  EXPECT_EQ(c.journeys, (std::map<GrowingHmm::Journey, double>{{{west, east}, 1.0}, {{east, west}, 1.0}}));
  // East to west holds its one walk's ten steps; the goal holds all three
  // walks that ended in the west.
  EXPECT_EQ(c.journey_transitions.at({east, west}).size(), 10u);
  EXPECT_EQ(c.journey_transitions.at({east, west}).at({6, 5}), 1.0);
  EXPECT_EQ(c.transitions.at(west).at({6, 5}), 3.0);
  EXPECT_EQ(c.journey_onward.at({east, west}).at(6).visits, 1.0);
  EXPECT_EQ(c.onward.at(west).at(6).visits, 3.0);
  // The model: a walker who came from the east steps from state 6 (x = 5)
  // by its journey's count plus one step's worth of the goal's row, whose
  // successors are 6 itself, 5 and 7 with (0.1, 3.1, 0.1) / 3.3.
  const auto m = hmm.model();
  const auto dense = [&](std::uint32_t id) {
    return static_cast<std::uint32_t>(std::find(m->goal_ids.begin(), m->goal_ids.end(), id) - m->goal_ids.begin());
  };
  const std::uint32_t o = dense(east), g = dense(west), i = 5;
  ASSERT_EQ(m->state_ids[i], 6u);
  EXPECT_EQ(m->originOf({9.5, 0.2}), o);
  EXPECT_EQ(m->originOf({5, 0}), MotionModel::kNone);
  const auto next = m->successors(i);
  const std::vector<double> base{0.1 / 3.3, 3.1 / 3.3, 0.1 / 3.3};
  std::vector<double> row;
  m->journeyRow(o, g, i, 1.0, row);
  ASSERT_EQ(row.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(m->row(g, i)[k], base[k], 1e-12) << k;
    const double count = m->state_ids[next[k]] == 5 ? 1.0 : 0.0;
    EXPECT_NEAR(row[k], (count + base[k]) / 2.0, 1e-12) << k;
  }
  // No journey from the west to the west, and none from nowhere: the goal's row.
  EXPECT_EQ(m->journey(g, g), nullptr);
  for (const std::uint32_t from : {g, MotionModel::kNone}) {
    m->journeyRow(from, g, i, 1.0, row);
    for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(row[k], base[k], 1e-12) << k;
  }
}

TEST(GrowingHmm, AStepNoEdgeExplainsSplitsTheStateSequence) {
  // Two separate pairs: 1-2 at y = 0 and 3-4 at y = 10.
  const GrowingHmm hmm =
      onFixedStates({{1, {Vec2(0, 0)}}, {2, {Vec2(1, 0)}}, {3, {Vec2(0, 10)}}, {4, {Vec2(1, 10)}}}, {{1, 2, 0}, {3, 4, 0}});
  EXPECT_EQ(hmm.stateSequence(0, {{0, 0}, {1, 0}, {0, 10}, {1, 10}}), (std::vector<std::uint32_t>{1, 2, 0, 3, 4}));
}

TEST(GrowingHmm, AStepAcrossAHoleInTheNetworkIsLearntAsALink) {
  // 1-2 and 3-4 on one line, 1 m apart, with no edge 2-3 (within max_link_m).
  GrowingHmm hmm =
      onFixedStates({{1, {Vec2(0, 0)}}, {2, {Vec2(1, 0)}}, {3, {Vec2(2, 0)}}, {4, {Vec2(3, 0)}}}, {{1, 2, 0}, {3, 4, 0}});
  // Observations between the nodes keep the GWR from joining 2 and 3 itself
  // (each one's best and second best are 1-2 or 3-4).
  const std::vector<Vec2> east{{0.1, 0}, {0.9, 0}, {2.1, 0}, {2.9, 0}};
  EXPECT_EQ(hmm.stateSequence(0, east), (std::vector<std::uint32_t>{1, 2, 3, 4}));
  hmm.learn(east);
  ASSERT_FALSE(hmm.states().neighbours(2).contains(3)) << "the GWR did not join them";
  const std::uint32_t g = hmm.goals().nodes().begin()->first;
  EXPECT_EQ(hmm.counts().links.at(2), std::set<std::uint32_t>{3});
  // 2's successors are 2, 1 and the link to 3; counts (2,3) = 1.
  EXPECT_NEAR(hmm.transition(g, 2, 3), 1.1 / 1.3, 1e-12);
  EXPECT_EQ(hmm.model()->next_hop[1], 2u) << "the route goes on across the hole";
}

// Walkers from (0, 0) along a corridor to a fork at (10, 0), then to B up at
// (20, 8) or to C down at (20, -8), 0.5 s apart at 1.2 m/s.
std::vector<Vec2> forkWalk(bool to_b, double lateral) {
  std::vector<Vec2> out;
  const Vec2 fork(10, 0), end = to_b ? Vec2(20, 8) : Vec2(20, -8);
  for (double s = 0; s < 10; s += 0.6) out.emplace_back(s, lateral);
  const Vec2 dir = (end - fork).normalized();
  for (double s = 0; s <= (end - fork).norm(); s += 0.6) out.push_back(fork + s * dir + Vec2(0, lateral));
  return out;
}

GrowingHmm learntFork() {
  GrowingHmm hmm;
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> lateral(-0.3, 0.3);
  for (int k = 0; k < 40; ++k) hmm.learn(forkWalk(k % 2 == 0, lateral(rng)));
  return hmm;
}

double massNear(const MotionFilter& f, const Vec2& where) {
  const auto p = f.goalProbabilities();
  double sum = 0.0;
  for (std::size_t g = 0; g < p.size(); ++g) sum += (f.model().goal_centre[g] - where).norm() < 2.0 ? p[g] : 0.0;
  return sum;
}

class ForkFilter : public ::testing::TestWithParam<MotionFilterConfig::Method> {};

TEST_P(ForkFilter, TheGoalBecomesCertainAfterTheFork) {
  const GrowingHmm hmm = learntFork();
  EXPECT_EQ(hmm.learnt(), 40u);
  EXPECT_EQ(hmm.goals().nodes().size(), 2u);
  MotionFilterConfig config;
  config.method = GetParam();
  config.seed = 7;
  MotionFilter filter(hmm.model(), config);
  const auto walk = forkWalk(false, 0.1);
  for (std::size_t k = 0; k < 12; ++k) filter.observe(walk[k]);  // up to x = 6.6
  // Before the fork both goals stay possible...
  EXPECT_GT(massNear(filter, {20, 8}), 0.15);
  EXPECT_GT(massNear(filter, {20, -8}), 0.15);
  double total = 0.0;
  for (const auto& h : filter.hypotheses()) total += h.p;
  EXPECT_NEAR(total, 1.0, 1e-9);
  // ...3.5 m past it, the walker heading down goes to C (the tempered
  // likelihoods and transitions take 1-2 observations more than the full
  // product would: 0.93 at 2.4 m).
  for (std::size_t k = 12; k < 24; ++k) filter.observe(walk[k]);
  EXPECT_GT(massNear(filter, {20, -8}), 0.95);
  for (std::size_t k = 24; k < walk.size(); ++k) filter.observe(walk[k]);
  EXPECT_GT(massNear(filter, {20, -8}), 0.99);
}

INSTANTIATE_TEST_SUITE_P(Methods, ForkFilter,
                         ::testing::Values(MotionFilterConfig::Method::kExact, MotionFilterConfig::Method::kParticles),
                         [](const ::testing::TestParamInfo<MotionFilterConfig::Method>& param) {
                           return std::string(param.param == MotionFilterConfig::Method::kExact ? "Exact" : "Particles");
                         });

TEST(MotionFilter, TemperedLikelihoodsMakeALessCertainButStillRightGoal) {
  const GrowingHmm hmm = learntFork();
  const auto walk = forkWalk(false, 0.0);
  const auto certainty = [&](double power) {
    MotionFilterConfig config;
    config.likelihood_power = power;
    MotionFilter filter(hmm.model(), config);
    for (std::size_t k = 0; k < 21; ++k) filter.observe(walk[k]);  // 2.4 m past the fork
    return massNear(filter, {20, -8});
  };
  const double full = certainty(1.0), tempered = certainty(0.5);
  EXPECT_GT(tempered, 0.5);
  EXPECT_LT(tempered, full);
}

TEST(MotionFilter, TheParticleFilterIsReproducibleForASeed) {
  const GrowingHmm hmm = learntFork();
  MotionFilterConfig config;
  config.method = MotionFilterConfig::Method::kParticles;
  config.seed = 3;
  MotionFilter a(hmm.model(), config), b(hmm.model(), config);
  for (const Vec2& z : forkWalk(true, 0.0)) {
    a.observe(z);
    b.observe(z);
  }
  EXPECT_EQ(a.goalProbabilities(), b.goalProbabilities());
}

TEST(MotionPrediction, TheSpeedIsTheMeanOfTheRecentOneSecondChords) {
  MotionPredictionConfig c;  // 0.5 s steps, 1 s chords, a 4 s (8-step) window
  // x = 0, 1, ..., 5, then 5.5, 6, ..., 8: twelve observations, the chords
  // ending at t = 11 down to 5 are the ones wholly inside the last 8 steps.
  std::vector<Vec2> z;
  for (int k = 0; k <= 5; ++k) z.emplace_back(k, 0.0);
  for (int k = 1; k <= 6; ++k) z.emplace_back(5.0 + 0.5 * k, 0.0);
  double sum = 0.0;
  for (int t = 11; t >= 5; --t) sum += z[static_cast<std::size_t>(t)].x() - z[static_cast<std::size_t>(t - 2)].x();
  EXPECT_NEAR(recentSpeed(z, c), sum / (7 * 1.0), 1e-12);
  EXPECT_NEAR(recentSpeed(std::vector<Vec2>{{0, 0}, {0.6, 0}}, c), 1.2, 1e-12);
  EXPECT_EQ(recentSpeed(std::vector<Vec2>{{0, 0}}, c), 0.0);
}

TEST(MotionPrediction, AWalkerWhoPausedWalksOnAtTheirOwnPace) {
  MotionPredictionConfig c;  // chords slower than 0.6 m/s left out while walking
  // Stands at x = 0 for 2.5 s (six observations), then walks at 1.2 m/s
  // (0.6 m a step) for 2 s: of the seven 1 s chords in the last 4 s, three
  // are 1.2 m/s, one 0.6 m/s (half standing) and three 0.
  std::vector<Vec2> z(6, Vec2(0, 0));
  for (int k = 1; k <= 4; ++k) z.emplace_back(0.6 * k, 0.0);
  EXPECT_NEAR(recentSpeed(z, c), (3 * 1.2 + 0.6) / 4.0, 1e-12);
  // All seven, as the mean was: 0.6 m/s, half the walker's pace.
  c.walking_speed_mps = 100.0;
  EXPECT_NEAR(recentSpeed(z, c), (3 * 1.2 + 0.6) / 7.0, 1e-12);
  // Slowing down to a stop, the last chord slow: every chord counts.
  c.walking_speed_mps = 0.6;
  std::vector<Vec2> stopping;
  for (int k = 0; k <= 6; ++k) stopping.emplace_back(0.6 * k, 0.0);
  for (int k = 0; k < 3; ++k) stopping.emplace_back(3.6, 0.0);
  EXPECT_NEAR(recentSpeed(stopping, c), (1.2 + 1.2 + 1.2 + 1.2 + 0.6 + 0.0 + 0.0) / 7.0, 1e-12);
}

TEST(MotionPrediction, FollowsTheLearntTurnWhereConstantVelocityGoesStraight) {
  // An L: east along y = 0 to (12, 0), then north to (12, 12), at 1.2 m/s.
  const auto l_walk = [](double lateral) {
    std::vector<Vec2> out;
    for (double s = 0; s <= 24.0; s += 0.6) {
      out.push_back(s <= 12.0 ? Vec2(s, lateral) : Vec2(12.0 - lateral, s - 12.0));
    }
    return out;
  };
  GrowingHmm hmm;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> lateral(-0.2, 0.2);
  for (int k = 0; k < 30; ++k) hmm.learn(l_walk(lateral(rng)));
  const auto walk = l_walk(0.0);
  MotionFilter filter(hmm.model());
  std::size_t k = 0;
  for (; walk[k].x() < 9.0; ++k) filter.observe(walk[k]);  // 3 m before the corner
  const auto ahead = predictMotion(filter);
  ASSERT_EQ(ahead.size(), 10u);
  const Vec2 now = walk[k - 1];
  const Vec2 truth = walk[k - 1 + 10];  // 5 s on: 6 m on, 3 m up the north leg
  const Vec2 straight = now + Vec2(6.0, 0.0);
  EXPECT_GT(truth.y(), 2.5);
  // On the north leg, a little further up than the walker (the GWR's corner
  // nodes and the smoothing cut the corner); constant velocity is 4.2 m off.
  EXPECT_NEAR(ahead[9].mean.x(), 12.0, 0.5) << ahead[9].mean.transpose() << " vs " << truth.transpose();
  EXPECT_GT(ahead[9].mean.y(), 1.5);
  EXPECT_LT((ahead[9].mean - truth).norm(), 0.3 * (straight - truth).norm());
  EXPECT_GT(ahead[9].spread, ahead[0].spread);
}

TEST(MotionPrediction, WhereWalkersSplitRoundAPillarTheRouteIsTheirMeanPath) {
  // From (0, 0) east to (24, 0), round a pillar at (12, 0): two walkers in
  // three north of it (y = +1.5 from x = 9 to 15), one south (y = -1.5),
  // 0.5 s apart at 1.2 m/s, all bound for the same end.
  const auto walk = [](double side) {
    std::vector<Vec2> out;
    for (double x = 0; x <= 24.0 + 1e-9; x += 0.6) {
      const double bulge = std::clamp(1.0 - (std::abs(x - 12.0) - 3.0) / 2.0, 0.0, 1.0);  // 1 within 3 m, 0 beyond 5 m
      out.emplace_back(x, side * 1.5 * bulge);
    }
    return out;
  };
  GrowingHmm hmm;
  for (int k = 0; k < 45; ++k) hmm.learn(walk(k % 3 == 2 ? -1.0 : 1.0));
  ASSERT_EQ(hmm.goals().nodes().size(), 1u);
  MotionFilter filter(hmm.model());
  std::size_t k = 0;
  const auto straight = walk(0.0);
  for (; straight[k].x() < 6.0 - 1e-9; ++k) filter.observe(straight[k]);
  // Observed up to x = 5.4; 5 s on is x = 11.4, beside the pillar, where the
  // walkers were at y = +1.5 (2/3) and -1.5 (1/3): their mean is +0.5. The
  // strongest successor at each state takes the north side (y = +1.5).
  const auto ahead = predictMotion(filter);
  ASSERT_EQ(ahead.size(), 10u);
  EXPECT_NEAR(ahead[9].mean.x(), 11.4, 0.6) << ahead[9].mean.transpose();
  EXPECT_NEAR(ahead[9].mean.y(), 0.5, 0.35) << ahead[9].mean.transpose();
}

TEST(MotionPrediction, WalkersKeepTheirLaneRoundACorner) {
  // East along y = o from x = 0, then north along x = 10 - o up to y = 10:
  // each walker keeps its lane, up to 0.9 m either side of the middle, and
  // turns inside or outside the corner with it (1.2 m/s, 0.5 s apart).
  const auto walk = [](double o) {
    std::vector<Vec2> out;
    const double corner = 10.0 - o;  // along the east leg
    for (double s = 0.0; s <= corner + 10.0 - o + 1e-9; s += 0.6) {
      out.push_back(s <= corner ? Vec2(s, o) : Vec2(corner, o + (s - corner)));
    }
    return out;
  };
  const auto predictedAt5s = [&](double o) {
    GrowingHmm hmm;
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> lane(-0.9, 0.9);
    for (int k = 0; k < 60; ++k) hmm.learn(walk(lane(rng)));
    EXPECT_EQ(hmm.goals().nodes().size(), 1u);
    MotionFilter filter(hmm.model());
    const auto w = walk(o);
    for (std::size_t k = 0; k < 9; ++k) filter.observe(w[k]);  // up to x = 4.8
    return predictMotion(filter)[9].mean;
  };
  std::map<double, Vec2> at;
  for (double o : {0.8, -0.8}) {
    // 6 m on from x = 4.8: 5.2 - o to its own corner, then north.
    const double to_corner = 10.0 - o - 4.8;
    const Vec2 expected = to_corner < 6.0 ? Vec2(10.0 - o, o + 6.0 - to_corner) : Vec2(10.8, o);
    // (The model's states each hold walkers of several lanes: 0.35 and 0.80
    // m off by hand, 0.3 and 0.7 while the filter's flow was the way to the
    // next state, which told the lanes' chains of states apart by the
    // zigzags between them; the transitions' chain, which forgets the lane,
    // 0.9 and 2.0 m.)
    at[o] = predictedAt5s(o);
    EXPECT_LT((at[o] - expected).norm(), 0.85) << "lane " << o << ": " << at[o].transpose();
  }
  // The inside lane round its corner first, 1.6 m before the outside one
  // (the chain: 0.35 m after it).
  EXPECT_GT(at[-0.8].x() - at[0.8].x(), 0.8) << at[-0.8].transpose() << " / " << at[0.8].transpose();
}

TEST(MotionPrediction, AWalkerIsPredictedToStopWhereTheWalkersBoundForItsGoalStopped) {
  // Walks east from (0, 0) that end at (12, 0): the goal.
  const auto walk = [](double lateral) {
    std::vector<Vec2> out;
    for (double x = 0; x <= 12.0 + 1e-9; x += 0.6) out.emplace_back(x, lateral);
    return out;
  };
  GrowingHmm hmm;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> lateral(-0.2, 0.2);
  for (int k = 0; k < 30; ++k) hmm.learn(walk(lateral(rng)));
  MotionFilter walking(hmm.model());
  const auto w = walk(0.0);
  for (std::size_t k = 0; k < 15; ++k) walking.observe(w[k]);  // up to x = 8.4
  // Still walking at 1.2 m/s, 3.6 m before the goal: it stops there (at the
  // last state the walks went through, the smoothing a little short of it),
  // not 6 m on at x = 14.4 as constant velocity has it.
  const auto ahead = predictMotion(walking);
  ASSERT_EQ(ahead.size(), 10u);
  EXPECT_NEAR(ahead[9].mean.x(), 12.0, 0.8) << ahead[9].mean.transpose();
  EXPECT_NEAR(ahead[9].mean.y(), 0.0, 0.3);
  EXPECT_LT((ahead[9].mean - ahead[8].mean).norm(), 0.05) << "at rest by 5 s";
  // One that has stood at the goal for 4 s is predicted to stay there.
  MotionFilter stopped(hmm.model());
  for (const Vec2& z : w) stopped.observe(z);
  for (int k = 0; k < 8; ++k) stopped.observe(w.back());
  for (const auto& p : predictMotion(stopped)) EXPECT_LT((p.mean - w.back()).norm(), 0.05) << p.mean.transpose();
}

TEST(MotionPrediction, AWalkerGoesTheWayOfThoseWhoCameFromWhereItCame) {
  // From O1 (-10, 6) and O2 (-10, -6) into one corridor from (0, 0) to
  // (12, 0), then on to G (26, 0): those from O1 round the north, by
  // (19, 5), those from O2 round the south, by (19, -5). 1.2 m/s, 0.5 s
  // apart. Walks back from G to each end make O1 and O2 goals first.
  const auto along = [](std::vector<Vec2> corners, double lateral) {
    std::vector<Vec2> out;
    for (std::size_t k = 1; k < corners.size(); ++k) {
      const Vec2 a = corners[k - 1], d = corners[k] - a;
      for (double s = out.empty() ? 0.0 : 0.6; s < d.norm(); s += 0.6) out.push_back(a + s * d.normalized() + Vec2(0, lateral));
    }
    out.push_back(corners.back() + Vec2(0, lateral));
    return out;
  };
  const Vec2 o1(-10, 6), o2(-10, -6), j1(0, 0), j2(12, 0), north(19, 5), south(19, -5), g(26, 0);
  GrowingHmm hmm;
  hmm.learn(along({g, north, j2, j1, o1}, 0.0));
  hmm.learn(along({g, south, j2, j1, o2}, 0.0));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> lateral(-0.3, 0.3);
  for (int k = 0; k < 30; ++k) {
    hmm.learn(k % 2 == 0 ? along({o1, j1, j2, north, g}, lateral(rng)) : along({o2, j1, j2, south, g}, lateral(rng)));
  }
  ASSERT_EQ(hmm.goals().nodes().size(), 3u);
  const auto walk = along({o1, j1, j2, north, g}, 0.0);
  const auto at5s = [&](double journey_backoff) {
    MotionFilterConfig config;
    config.journey_backoff = journey_backoff;
    MotionFilter filter(hmm.model(), config);
    for (std::size_t k = 0; k < walk.size() && walk[k].x() <= 10.0; ++k) filter.observe(walk[k]);
    EXPECT_EQ(filter.origin() == MotionModel::kNone, journey_backoff < 0.0);
    return predictMotion(filter)[9].mean;
  };
  // Observed up to x = 9.8 in the corridor; 6 m on is 2.2 m to the split
  // and 3.8 m up the north side: (15.1, 2.2).
  const Vec2 own = at5s(1.0);
  EXPECT_LT((own - Vec2(15.1, 2.2)).norm(), 1.0) << own.transpose();
  // Without its origin it is half the walkers bound for G, who went either
  // way: between the two sides.
  const Vec2 pooled = at5s(-1.0);
  EXPECT_LT(std::abs(pooled.y()), 1.0) << pooled.transpose();
}

TEST(MotionPrediction, WhereTheModelKnowsNothingItIsConstantVelocity) {
  const GrowingHmm hmm = learntFork();
  MotionFilter filter(hmm.model());
  // Walking north-west 40 m away from every walk learnt, 1 m per step.
  for (int k = 0; k < 6; ++k) filter.observe(Vec2(50.0 - 0.6 * k, 40.0 + 0.8 * k));
  const auto ahead = predictMotion(filter);
  ASSERT_EQ(ahead.size(), 10u);
  for (int k = 1; k <= 10; ++k) {
    EXPECT_LT((ahead[static_cast<std::size_t>(k - 1)].mean - Vec2(47.0 - 0.6 * k, 44.0 + 0.8 * k)).norm(), 1e-9) << k;
  }
}

}  // namespace
}  // namespace avp::parking
