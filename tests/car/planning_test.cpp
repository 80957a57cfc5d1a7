#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "avp/car/ics_checker.hpp"
#include "avp/car/partial_motion_planner.hpp"
#include "avp/car/pmp_driver.hpp"
#include "planning_world.hpp"

namespace avp::car {
namespace {

constexpr double kMargin = 0.1;

// The cover's reach beyond the front bumper along the car's axis, plus the
// field's slack: how much nearer than the bumper a wall counts.
double frontExcess(const VehicleParams& p, const FutureModel& f) {
  const DiscCover& c = f.car();
  const double front_disc = c.centres.back().x() + c.radii.back();
  return front_disc - (p.length - p.rear_overhang);
}

// A corridor along +x, too narrow to turn in (the cover's half width is
// 1.37 m at its ends), closed by a wall at `wall_x` (its near face).
FutureModel corridor(const VehicleParams& p, double wall_x, double half_width) {
  std::vector<Polygon> walls{OrientedBox(Pose2(wall_x + 0.5, 0, 0), 1.0, 10.0).toPolygon(),
                             OrientedBox(Pose2(0, half_width + 0.5, 0), 200.0, 1.0).toPolygon(),
                             OrientedBox(Pose2(0, -half_width - 0.5, 0), 200.0, 1.0).toPolygon()};
  return FutureModel(StaticObstacleField(Eigen::AlignedBox2d(Vec2(-20, -6), Vec2(60, 6)), walls), carCover(p, kMargin));
}

TEST(Ics, AWallAheadIsAnIcsExactlyWithinTheBrakingDistance) {
  const VehicleParams p;
  const VehicleModel model(p);
  for (const double v : {1.0, 2.0, 3.0}) {
    const double braking = v * v / (2.0 * p.max_deceleration);
    const double bumper = p.length - p.rear_overhang;  // rear axle at x = 0
    for (const double gap : {-0.3, -0.1, 0.25, 0.5}) {
      // The wall's face `gap` beyond where the cover stops.
      const FutureModel probe = corridor(p, 100.0, 1.6);
      const double stop_reach = bumper + frontExcess(p, probe) + braking;
      const FutureModel f = corridor(p, stop_reach + gap, 1.6);
      IcsChecker ics(model, f);
      ics.setHorizonEnd(5.0);
      const bool expected = gap < 0.0;
      // The field's raster and lookup may count a wall up to two half cell
      // diagonals (0.07 m) nearer: gaps of 0.1 m and more are unambiguous.
      EXPECT_EQ(ics.isIcs({0, 0, 0, v, 0}, 0.0), expected) << "v " << v << " gap " << gap;
    }
  }
}

TEST(Ics, AMovingObstacleBearingDownOnAStoppedCarIsAnIcs) {
  const VehicleParams p;
  const VehicleModel model(p);
  FutureModel f(StaticObstacleField(Eigen::AlignedBox2d(Vec2(-30, -30), Vec2(30, 30)), {}), carCover(p, kMargin));
  const auto walkerThrough = [&](double arrival) {
    // A walker at 1.5 m/s reaching the car's centre at `arrival`.
    PredictedObstacle w{"w", DiscCover::ofDisc(0.25), {}, 0.0, 0.0, 0.0};
    const Vec2 centre(0.5 * p.length - p.rear_overhang, 0.0);
    for (double t = 0.0; t <= 10.0; t += 0.5) {
      const Vec2 at = centre + Vec2(0.0, 1.5 * (arrival - t));
      w.path.push_back({t, Pose2(at.x(), at.y(), 0)});
    }
    f.setMovingObstacles({w});
  };
  IcsChecker ics(model, f);
  ics.setHorizonEnd(5.0);
  walkerThrough(3.0);
  EXPECT_TRUE(ics.isIcs({0, 0, 0, 0, 0}, 0.0)) << "standing is the only braking trajectory, and it is hit";
  walkerThrough(8.0);
  EXPECT_FALSE(ics.isIcs({0, 0, 0, 0, 0}, 0.0)) << "hit only after the horizon";
}

TEST(Ics, OneFreeBrakingTrajectoryIsEnough) {
  const VehicleParams p;
  const VehicleModel model(p);
  const double v = 3.0;
  // A block ahead, within braking distance, overlapping the right side of the
  // straight path by 0.15 m: straight and right-turning braking hit it.
  // The cover's half width at its front disc.
  const double half = carCover(p, kMargin).radii.back();
  const OrientedBox block(Pose2(5.5, -half - 2.0 + 0.15, 0), 1.0, 4.0);
  const Eigen::AlignedBox2d bounds(Vec2(-20, -20), Vec2(40, 20));
  FutureModel open(StaticObstacleField(bounds, {block.toPolygon()}), carCover(p, kMargin));
  IcsChecker ics(model, open);
  ics.setHorizonEnd(5.0);
  const VehicleState s{0, 0, 0, v, 0};
  const auto way_out = ics.escape(s, 0.0);
  ASSERT_TRUE(way_out.has_value());
  EXPECT_DOUBLE_EQ(way_out->front().control.steering_rate, p.max_steering_rate) << "only the left turn is free";
  EXPECT_FALSE(ics.isIcs(s, 0.0));
  // Close the left side as well: now every braking trajectory collides.
  const OrientedBox left(Pose2(5.5, half + 2.0 - 0.15, 0), 1.0, 4.0);
  FutureModel closed(StaticObstacleField(bounds, {block.toPolygon(), left.toPolygon()}), carCover(p, kMargin));
  IcsChecker closed_ics(model, closed);
  closed_ics.setHorizonEnd(5.0);
  EXPECT_TRUE(closed_ics.isIcs(s, 0.0));
}

// The property test of the issue: over 1,000 seeded random worlds, every
// partial motion the planner returns, and its braking fallback, is free of
// collisions as the simulator's monitor judges it at 1 ms with the car's
// exact footprint.
TEST(Pmp, EveryPlanAndItsFallbackIsCollisionFreeOverAThousandWorlds) {
  const VehicleParams p;
  const VehicleModel model(p);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int planned = 0, reached = 0, collided = 0;
  for (int world = 0; world < 1000; ++world) {
    const auto w = test::PlanningWorld::random(rng);
    const FutureModel f = w.future(p, kMargin, 6.0);
    PmpConfig config;
    config.max_nodes = 120;
    config.max_wall_s = 0.0;  // work budget only: reproducible
    PartialMotionPlanner pmp(model, f, config);
    const VehicleState start{2.0 + 2.0 * u(rng), 4.0 + 12.0 * u(rng), 0.6 * (u(rng) - 0.5), 1.5 * u(rng), 0.0};
    // Goals within what 5 s of driving (and braking) can reach, and farther.
    const PlanGoal goal{Pose2(start.x + 3 + 10 * u(rng), 2 + 16 * u(rng), 0.0)};
    const auto plan = pmp.plan(start, 0.0, goal);
    if (!plan) continue;  // the start itself is an ICS (a walker on it): nothing to judge
    ++planned;
    reached += plan->reached;
    const int c = w.collisions(plan->trajectory, model, plan->trajectory.back().t);
    collided += c > 0;
    EXPECT_EQ(c, 0) << "world " << world;
  }
  EXPECT_EQ(collided, 0);
  EXPECT_GT(planned, 850) << "most starts are free";
  EXPECT_GT(reached, 0) << "some goals are reached within the budget";
}

TEST(Pmp, ACutBudgetStillGivesASafeMotion) {
  const VehicleParams p;
  const VehicleModel model(p);
  std::mt19937_64 rng(12);
  for (int world = 0; world < 50; ++world) {
    const auto w = test::PlanningWorld::random(rng);
    const FutureModel f = w.future(p, kMargin, 6.0);
    PmpConfig config;
    config.max_nodes = 1;
    config.max_wall_s = 0.0;
    PartialMotionPlanner pmp(model, f, config);
    const VehicleState start{3.0, 10.0, 0.0, 2.0, 0.0};
    const auto plan = pmp.plan(start, 0.0, PlanGoal{Pose2(25, 10, 0)});
    if (!plan) continue;
    EXPECT_LE(plan->nodes, 1);
    ASSERT_FALSE(plan->trajectory.empty());
    EXPECT_EQ(pmp.ics().isIcs(plan->trajectory.front().state, 0.0), plan->out_of_ics);
    EXPECT_FALSE(pmp.ics().isIcs(stateAt(plan->trajectory, plan->partial_end, model), plan->partial_end));
    EXPECT_EQ(w.collisions(plan->trajectory, model, plan->trajectory.back().t), 0) << "world " << world;
    EXPECT_NEAR(plan->trajectory.back().state.speed, 0.0, 1e-9) << "it ends standing";
  }
}

// A car standing where a walker will cross it in 5.6 s: standing is its only
// braking trajectory, so the check condemns it, and every state within a few
// edges of it too. The planner finds a way out through them (forward or back
// 3.4 m and more clears the walker's line), collision-free to a free state;
// with walls 0.3 m beyond either bumper there is none, and it says so.
TEST(Pmp, FromAStateTheCheckCondemnsItFindsAWayOutWhenThereIsOne) {
  const VehicleParams p;
  const VehicleModel model(p);
  const VehicleState start{10.0, 10.0, 0.0, 0.0, 0.0};
  const auto world = [&](bool walled) {
    test::PlanningWorld w;
    w.bounds = Eigen::AlignedBox2d(Vec2(0, 0), Vec2(40, 20));
    w.walkers.push_back({"w", Vec2(12.0, 0.0), Vec2(0.0, 1.5)});
    if (walled) {
      const double front = start.x + p.length - p.rear_overhang + kMargin + 0.3;
      const double rear = start.x - p.rear_overhang - kMargin - 0.3;
      w.boxes.push_back(OrientedBox(Pose2(front + 0.5, 10.0, 0.0), 1.0, 6.0));
      w.boxes.push_back(OrientedBox(Pose2(rear - 0.5, 10.0, 0.0), 1.0, 6.0));
    }
    return w;
  };
  PmpConfig config;
  config.horizon_s = 8.0;
  config.max_nodes = 300;
  config.max_wall_s = 0.0;
  {
    const test::PlanningWorld w = world(false);
    const FutureModel f = w.future(p, kMargin, 10.0);
    PartialMotionPlanner pmp(model, f, config);
    pmp.ics().setHorizonEnd(config.horizon_s);
    ASSERT_TRUE(pmp.ics().isIcs(start, 0.0)) << "not vacuous: the start is condemned";
    const auto plan = pmp.plan(start, 0.0, PlanGoal{Pose2(30, 10, 0)});
    ASSERT_TRUE(plan.has_value());
    EXPECT_TRUE(plan->out_of_ics);
    EXPECT_FALSE(plan->reached);
    EXPECT_EQ(w.collisions(plan->trajectory, model, plan->trajectory.back().t), 0);
    const VehicleState end = stateAt(plan->trajectory, plan->partial_end, model);
    EXPECT_FALSE(pmp.ics().isIcs(end, plan->partial_end));
    // Where its braking brings it to rest: off the walker's line.
    EXPECT_GT(std::abs(plan->trajectory.back().state.x - start.x), 3.0) << "out of the walker's way";
  }
  {
    const test::PlanningWorld w = world(true);
    const FutureModel f = w.future(p, kMargin, 10.0);
    PartialMotionPlanner pmp(model, f, config);
    EXPECT_FALSE(pmp.plan(start, 0.0, PlanGoal{Pose2(30, 10, 0)}).has_value()) << "walled in: no way out";
  }
}

// The same car in closed loop: the driver takes the way out over the braking
// it had committed to (which stands where the walker will pass), and the
// car is never touched. Before, a condemned start gave no plan, and the car
// stood and was hit.
TEST(PmpDriver, ACarStandingWhereAWalkerWillCrossMovesOutOfTheWay) {
  const VehicleParams p;
  const VehicleModel model(p);
  test::PlanningWorld w;
  w.bounds = Eigen::AlignedBox2d(Vec2(0, 0), Vec2(40, 20));
  w.walkers.push_back({"w", Vec2(12.0, 0.0), Vec2(0.0, 1.5)});
  const FutureModel f = w.future(p, kMargin, 25.0);
  PmpConfig config;
  config.horizon_s = 8.0;
  config.max_nodes = 150;
  config.max_wall_s = 0.0;
  PmpDriver driver(model, f, config);
  const PlanGoal goal{Pose2(10, 10, 0)};  // where it stands: it would rather not move
  VehicleState car{10.0, 10.0, 0.0, 0.0, 0.0};
  Trajectory driven;
  const double dt = 0.01;
  for (int k = 0; k <= 1200; ++k) {
    const double t = k * dt;
    if (k % 10 == 0) driver.cycle(car, t, goal);
    const VehicleControl u = driver.command(car, t);
    driven.push_back({t, car, u});
    car = model.stepMidpoint(car, u, dt);
  }
  EXPECT_EQ(w.collisions(driven, model, driven.back().t), 0);
  double farthest = 0.0;
  for (const TimedState& s : driven) farthest = std::max(farthest, std::abs(s.state.x - 10.0));
  EXPECT_GT(farthest, 3.0) << "not vacuous: it had to move";
}

// A plan's sample times are sums of steps; one due a hair after the
// command's time is the control from now on, not the one before it (which
// cost the car a whole command period of steering at the opposite bound).
TEST(TrajectoryTracker, ASampleDueNowGivesTheControlFromNow) {
  const VehicleParams p;
  const VehicleModel model(p);
  const TrajectoryTracker tracker(model);
  VehicleState s{0.0, 0.0, 0.0, 1.0, 0.0};
  Trajectory plan;
  double t = 0.0;
  for (int k = 0; k < 20; ++k) {
    const double gamma = k < 15 ? -p.max_steering_rate : p.max_steering_rate;
    plan.push_back({t, s, {0.0, gamma}});
    s = model.propagate(s, {0.0, gamma}, 0.05);
    t += 0.05;  // 0.49999999999999994 at k = 10, 0.7500000000000001 at k = 15
  }
  ASSERT_GT(plan[15].t, 0.75);  // not vacuous: the sum is past the command's time
  for (int k : {3, 10, 15}) {
    const double now = 0.05 * k;
    const VehicleControl u = tracker.command(plan, plan[k].state, now);
    EXPECT_NEAR(u.steering_rate, plan[k].control.steering_rate, 1e-9) << k;
  }
}

// Off track is judged at the body's corners: the front ones are
// hypot(3.6, 0.9) = 3.71 m from the rear axle, so a heading error alone of
// 0.05 rad moves them 0.186 m (over a 0.15 m bound), 0.03 rad 0.111 m (within it).
TEST(PmpDriver, OffTrackIsJudgedAtTheBodysCorners) {
  const VehicleParams p;
  const VehicleModel model(p);
  const FutureModel f(StaticObstacleField(Eigen::AlignedBox2d(Vec2(0, 0), Vec2(40, 20)), {}), carCover(p, kMargin));
  PmpConfig config;
  config.max_nodes = 50;
  config.max_wall_s = 0.0;
  TrajectoryTrackerConfig tracker;
  tracker.off_track_m = 0.15;
  const PlanGoal goal{Pose2(10, 10, 0)};
  struct Case {
    double dx, dy, dheading;
    bool off;
  };
  for (const Case& c : {Case{0.0, 0.0, 0.05, true}, Case{0.0, 0.0, 0.03, false}, Case{0.0, 0.14, 0.0, false},
                        Case{0.12, 0.12, 0.0, true}, Case{0.0, 0.0, -0.05, true}}) {
    PmpDriver driver(model, f, config, tracker);
    driver.cycle({10.0, 10.0, 0.0, 0.0, 0.0}, 0.0, goal);
    VehicleState actual = stateAt(driver.committed(), 0.1, model);
    actual.x += c.dx;
    actual.y += c.dy;
    actual.heading += c.dheading;
    driver.cycle(actual, 0.1, goal);
    EXPECT_EQ(driver.stats().off_track, c.off ? 1 : 0) << c.dx << " " << c.dy << " " << c.dheading;
  }
}

// A planner with 2,000 nodes a cycle in an empty rectangle from (0, 0) to `far`.
struct OpenSpace {
  explicit OpenSpace(const Vec2& far, double horizon_s = PmpConfig{}.horizon_s)
      : f(StaticObstacleField(Eigen::AlignedBox2d(Vec2(0, 0), far), {}), carCover(p, kMargin)),
        pmp(model, f, budget(horizon_s)) {}
  static PmpConfig budget(double horizon_s) {
    PmpConfig config;
    config.max_nodes = 2000;
    config.max_wall_s = 0.0;
    config.horizon_s = horizon_s;
    return config;
  }
  const VehicleParams p;
  const VehicleModel model{p};
  const FutureModel f;
  PartialMotionPlanner pmp;
};

TEST(Pmp, ReachesAGoalInOpenSpace) {
  OpenSpace space(Vec2(40, 20));
  PartialMotionPlanner& pmp = space.pmp;
  // 5 m ahead from rest: 2 s to reach 2 m/s, then cruising; the partial
  // motion and its braking must end within the 5 s horizon.
  const auto plan = pmp.plan({5, 10, 0, 0, 0}, 0.0, PlanGoal{Pose2(10, 10, 0)});
  ASSERT_TRUE(plan.has_value());
  EXPECT_TRUE(plan->reached) << "distance left " << plan->goal_distance;
  EXPECT_LT(plan->goal_distance, 1.0);
}

// A search's random streams start from the planner's seed and the plan's
// time: the same inputs give the same trajectory, in a new planner after
// other planners and other searches have drawn (OMPL's own process-wide
// stream would have moved on); a cycle later, or another seed, another tree.
TEST(Pmp, TheSameInputsGiveTheSamePlanWhateverRanBefore) {
  const VehicleParams p;
  const VehicleModel model(p);
  std::mt19937_64 rng(21);
  const auto w = test::PlanningWorld::random(rng);
  const FutureModel f = w.future(p, kMargin, 6.0);
  PmpConfig config;
  config.max_nodes = 120;
  config.max_wall_s = 0.0;
  const VehicleState start{3.0, 10.0, 0.0, 1.0, 0.0};
  const PlanGoal goal{Pose2(20, 12, 0)};
  // The plan from `start` at t0, its times from t0.
  const auto trajectory = [&](PartialMotionPlanner& pmp, double t0 = 0.0) {
    const auto plan = pmp.plan(start, t0, goal);
    EXPECT_TRUE(plan.has_value());
    std::vector<double> out;
    if (plan) {
      for (const TimedState& q : plan->trajectory) out.insert(out.end(), {q.t - t0, q.state.x, q.state.y, q.state.heading});
    }
    return out;
  };
  PartialMotionPlanner first(model, f, config);
  const auto reference = trajectory(first);
  ASSERT_FALSE(reference.empty());
  EXPECT_EQ(trajectory(first), reference) << "the same planner, again";
  PartialMotionPlanner other(model, f, config);
  (void)other.plan({5.0, 6.0, 0.5, 0.0, 0.0}, 0.0, PlanGoal{Pose2(15, 4, 0)});  // draws of its own
  PartialMotionPlanner second(model, f, config);
  EXPECT_EQ(trajectory(second), reference) << "a new planner, after others drew";
  // The same state planned a cycle later (a car standing still): other samples.
  EXPECT_NE(trajectory(second, 0.1), reference) << "another cycle, another tree";
  config.seed = 2;
  PartialMotionPlanner reseeded(model, f, config);
  EXPECT_NE(trajectory(reseeded), reference) << "another seed, another tree";
}

// A goal's speed limit holds in every plan of a planner, its first and those
// after (OMPL drops the planner's sampler at each clear() and allocates
// another: limits once set on the old one were lost), forward and reverse.
TEST(Pmp, AGoalsSpeedLimitHoldsInEveryPlan) {
  OpenSpace space(Vec2(60, 20));
  PartialMotionPlanner& pmp = space.pmp;
  double fastest_free = 0.0;
  for (const Pose2& goal : {Pose2(45, 10, 0), Pose2(5, 10, 0)}) {  // ahead, and behind
    for (const double limit : {std::numeric_limits<double>::infinity(), 0.6}) {
      PlanGoal g{goal};
      g.max_speed = limit;
      for (int k = 0; k < 3; ++k) {
        const auto plan = pmp.plan({20, 10, 0, 0, 0}, 0.0, g);
        ASSERT_TRUE(plan.has_value());
        for (const TimedState& s : plan->trajectory) {
          if (std::isinf(limit)) {
            fastest_free = std::max(fastest_free, std::abs(s.state.speed));
          } else {
            ASSERT_LE(std::abs(s.state.speed), limit + 1e-9) << "plan " << k << " at t " << s.t;
          }
        }
      }
    }
  }
  EXPECT_GT(fastest_free, 0.9);  // not vacuous: unlimited, the plans go faster
}

// Along an aisle the planner keeps the car within the goal's corridor, and a
// car outside it gets no farther out; without one, it goes where the goal is.
TEST(Pmp, ACorridorHoldsTheCarNearTheItinerary) {
  // 8 s: time enough to turn from the aisle's heading and reach the goal,
  // so that without a corridor the plans go well beyond it.
  OpenSpace space(Vec2(60, 30), 8.0);
  PartialMotionPlanner& pmp = space.pmp;
  const Polyline aisle({Vec2(0, 10), Vec2(60, 10)});
  // The farthest the partial motion's rear axle gets from the aisle's line.
  const auto farthest = [&](const VehicleState& start, PlanGoal goal) {
    double out = 0.0;
    for (int k = 0; k < 3; ++k) {
      const auto plan = pmp.plan(start, 0.0, goal);
      EXPECT_TRUE(plan.has_value());
      if (!plan) continue;
      for (const TimedState& s : plan->trajectory) {
        if (s.t <= plan->partial_end + 1e-9) out = std::max(out, std::abs(s.state.y - 10.0));
      }
    }
    return out;
  };
  PlanGoal beside{Pose2(20, 16, 0.8)};  // 6 m off the line
  EXPECT_GT(farthest({10, 10, 0, 0, 0}, beside), 4.0) << "not vacuous: it heads for the goal";
  beside.corridor = aisle;
  beside.corridor_half_width_m = 2.5;
  // Edges are checked at their ends; within one a turning car strays a little.
  EXPECT_LE(farthest({10, 10, 0, 0, 0}, beside), 2.5 + 0.1);
  // Outside (5 m off), it comes no farther out, though the goal is.
  EXPECT_LE(farthest({10, 15, 0, 0, 0}, beside), 5.0 + 0.1);
}

}  // namespace
}  // namespace avp::car
