// The reference path and the lane planner's candidates, against geometry
// worked by hand: a rounded corner, the side a car keeps, the lane's centre
// preferred, a way round what stands in the lane, an exact stop, and
// determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "avp/car/lane_planner.hpp"

namespace avp::car {
namespace {

std::vector<LaneWaypoint> straight(double length, double width, double keep_right = 0.0) {
  std::vector<LaneWaypoint> out;
  for (double x = 0.0; x <= length + 1e-9; x += 1.0) out.push_back({Pose2(x, 0.0, 0.0), 2.0, width, keep_right});
  return out;
}

TEST(ReferencePath, RoundsACornerWithAnArcOfTheLeastRadius) {
  // A right angle at (20, 0), radius 5: the arc's middle is r (sqrt 2 - 1)
  // = 2.07 m from the corner, and the curvature nowhere above 1/5.
  std::vector<LaneWaypoint> w{{Pose2(0, 0, 0), 2.0, 3.0, 0.0}, {Pose2(20, 0, 0), 2.0, 3.0, 0.0},
                              {Pose2(20, 20, M_PI / 2), 2.0, 3.0, 0.0}};
  const ReferencePath ref(w, 5.0);
  ASSERT_FALSE(ref.empty());
  const ReferencePath::Frenet f = ref.project(Pose2(20, 0, M_PI / 4));
  EXPECT_NEAR(std::abs(f.d), 5.0 * (std::sqrt(2.0) - 1.0), 0.05);
  for (double s = 0.0; s <= ref.length(); s += 0.1) EXPECT_LE(std::abs(ref.at(s).curvature), 1.0 / 5.0 + 0.01) << s;
  // The length: two straights of 15 m and a quarter circle of radius 5.
  EXPECT_NEAR(ref.length(), 30.0 + 0.5 * M_PI * 5.0, 0.05);
}

TEST(ReferencePath, KeepsToTheRightOfATwoWayLane) {
  const ReferencePath ref(straight(10.0, 6.0, 1.5), 5.0);
  EXPECT_NEAR(ref.at(5.0).position.y(), -1.5, 1e-9);
  EXPECT_NEAR(ref.at(5.0).left_m, 4.5, 1e-9);
  EXPECT_NEAR(ref.at(5.0).right_m, 1.5, 1e-9);
  const ReferencePath::Frenet f = ref.project(Pose2(4.0, 0.0, 0.1));
  EXPECT_NEAR(f.s, 4.0, 1e-9);
  EXPECT_NEAR(f.d, 1.5, 1e-9);  // left positive
  EXPECT_NEAR(f.heading_error, 0.1, 1e-9);
}

TEST(ReferencePath, TurnsAtTheLeastRadiusWhereTheItinerarysArcIsTighter) {
  // The server's itinerary: east along y = 0, a right turn as an arc of
  // radius 4 about (20, -4) in waypoints 0.9 m apart, south along x = 24.
  // Keeping 1.5 m right moves the arc inward to radius 2.5; the lines kept
  // meet at (22.5, -1.5), and the reference turns there by an arc of the
  // least radius 5: its middle r (sqrt 2 - 1) = 2.07 m from that corner,
  // its curvature nowhere above 1/5.
  std::vector<LaneWaypoint> w;
  for (double x = 0.0; x < 20.0 - 1e-9; x += 1.0) w.push_back({Pose2(x, 0.0, 0.0), 2.0, 6.0, 1.5});
  for (int k = 0; k <= 7; ++k) {
    const double a = 0.5 * M_PI * k / 7.0;
    w.push_back({Pose2(20.0 + 4.0 * std::sin(a), -4.0 + 4.0 * std::cos(a), -a), 2.0, 6.0, 1.5});
  }
  for (double y = -5.0; y >= -24.0 - 1e-9; y -= 1.0) w.push_back({Pose2(24.0, y, -M_PI / 2), 2.0, 6.0, 1.5});
  const ReferencePath ref(w, 5.0);
  ASSERT_FALSE(ref.empty());
  for (double s = 0.0; s <= ref.length(); s += 0.1) EXPECT_LE(std::abs(ref.at(s).curvature), 1.0 / 5.0 + 0.01) << s;
  const ReferencePath::Frenet f = ref.project(Pose2(22.5, -1.5, -M_PI / 4));
  EXPECT_NEAR(std::abs(f.d), 5.0 * (std::sqrt(2.0) - 1.0), 0.05);
  // Two straights of 22.5 - 5 m and a quarter circle of radius 5.
  EXPECT_NEAR(ref.length(), 2.0 * 17.5 + 0.5 * M_PI * 5.0, 0.05);
  EXPECT_NEAR(ref.at(1.0).position.y(), -1.5, 1e-9);
  EXPECT_NEAR(ref.at(ref.length() - 1.0).position.x(), 22.5, 1e-9);
}

TEST(ReferencePath, KeepsACurveWiderThanTheLeastRadius) {
  // A quarter circle of radius 12 about (0, 12) in waypoints 1 m apart,
  // between 10 m straights: wider than the least radius 5, it stays, every
  // point of the reference within 5 cm of the circle (joined at the lines'
  // meeting point and rounded at 5, its middle would be 2.9 m outside it).
  std::vector<LaneWaypoint> w;
  for (double x = -10.0; x < 0.0 - 1e-9; x += 1.0) w.push_back({Pose2(x, 0.0, 0.0), 2.0, 6.0, 0.0});
  const int n = 19;
  for (int k = 0; k <= n; ++k) {
    const double a = 0.5 * M_PI * k / n;
    w.push_back({Pose2(12.0 * std::sin(a), 12.0 - 12.0 * std::cos(a), a), 2.0, 6.0, 0.0});
  }
  for (double y = 13.0; y <= 22.0 + 1e-9; y += 1.0) w.push_back({Pose2(12.0, y, M_PI / 2), 2.0, 6.0, 0.0});
  const ReferencePath ref(w, 5.0);
  ASSERT_FALSE(ref.empty());
  for (double s = 10.5; s <= 10.0 + 6.0 * M_PI - 0.5; s += 0.25) {
    EXPECT_NEAR((ref.at(s).position - Vec2(0.0, 12.0)).norm(), 12.0, 0.05) << s;
  }
}

TEST(ReferencePath, RoundsACornerAsTightlyAsTheLastStraightLeavesRoom) {
  // A left turn at (20, 0) with 3 m left after it: the arc's tangents are
  // 3 m long (all of the last straight), its radius 3, not the asked 5.
  std::vector<LaneWaypoint> w{{Pose2(0, 0, 0), 2.0, 3.0, 0.0}, {Pose2(20, 0, 0), 2.0, 3.0, 0.0},
                              {Pose2(20, 3, M_PI / 2), 2.0, 3.0, 0.0}};
  const ReferencePath ref(w, 5.0);
  ASSERT_FALSE(ref.empty());
  EXPECT_NEAR(ref.length(), 17.0 + 0.5 * M_PI * 3.0, 0.05);
  EXPECT_NEAR(ref.at(10.0).curvature, 0.0, 1e-9);
  EXPECT_NEAR(ref.at(17.0 + 0.25 * M_PI * 3.0).curvature, 1.0 / 3.0, 0.01);
}

struct EmptyLane {
  VehicleParams params;
  VehicleModel model{params};
  FutureModel future{StaticObstacleField(Eigen::AlignedBox2d(Vec2(-10, -10), Vec2(60, 10)), {}, 0.05),
                     carCover(params, 0.04)};
  LanePlanner planner{model, future};
};

TEST(LanePlanner, PrefersTheLaneCentreAndJoinsItSmoothly) {
  EmptyLane s;
  const ReferencePath ref(straight(50.0, 6.0), 5.0);
  VehicleState start;
  start.y = 1.0;
  start.speed = 1.0;
  const auto candidates = s.planner.plan(start, 0.0, 8.0, ref, 0.0, std::nullopt, 2.0);
  ASSERT_FALSE(candidates.empty());
  const LaneCandidate& best = candidates.front();
  EXPECT_DOUBLE_EQ(best.offset, 0.0);
  // It starts where the car is, and is on the centre once the transition (6 m) is done.
  EXPECT_NEAR(best.path.front().y(), 1.0, 1e-9);
  for (const Pose2& p : best.path) {
    if (p.x() > 6.5) {
      EXPECT_NEAR(p.y(), 0.0, 1e-6) << p.x();
    }
    EXPECT_LE(std::abs(p.y()), 1.0 + 1e-6);  // no overshoot
  }
  // Every candidate keeps the body inside the 6 m: offsets up to 3 - 0.9 either way.
  for (const LaneCandidate& c : candidates) EXPECT_LE(std::abs(c.offset), 2.1 + 1e-9);
}

TEST(LanePlanner, GoesRoundWhatStandsInTheLaneWhereThereIsRoom) {
  EmptyLane s;
  PredictedObstacle parked;
  parked.id = "parked";
  parked.body = DiscCover::ofBox(4.5, 1.8, 0.0, 0.9, 0.0);
  parked.path = {{0.0, Pose2(20.0, 0.0, 0.0)}, {100.0, Pose2(20.0, 0.0, 0.0)}};
  s.future.setMovingObstacles({parked});
  const ReferencePath ref(straight(50.0, 8.0), 5.0);
  VehicleState start;
  start.x = 2.0;
  start.speed = 1.5;
  const auto candidates = s.planner.plan(start, 0.0, 8.0, ref, 0.0, std::nullopt, 2.0);
  ASSERT_FALSE(candidates.empty());
  const LaneCandidate& best = candidates.front();
  // Beside it (its half width, the car's, the discs' reach) and past it.
  EXPECT_GE(std::abs(best.offset), 2.0);
  // Beside it at speed after 8 s (from x = 2 at 1.5 m/s, up to 2 m/s), on
  // a path free of it as far as the profile goes.
  EXPECT_GT(best.profile.endS(), 13.0);
  EXPECT_GE(best.profile.samples.back().v, 1.5);
  const double step = s.planner.config().station_step_m;
  for (std::size_t j = 0; j * step <= best.profile.endS() && j < best.path.size(); ++j) {
    EXPECT_FALSE(s.future.collidesMoving(best.path[j], 0.0)) << best.path[j].x() << " " << best.path[j].y();
  }
}

// The car at x = 5 (1 m/s) in a 6.4 m lane, and a car overtaking it down
// the middle at 6 m/s from x = -24.
struct Overtaken : EmptyLane {
  const ReferencePath ref{straight(60.0, 6.4), 5.0};
  VehicleState start{5.0, 0.0, 0.0, 1.0, 0.0};
  Overtaken() {
    PredictedObstacle overtaking;
    overtaking.id = "overtaking";
    overtaking.body = DiscCover::ofBox(4.5, 1.8, 0.0, 0.45, 0.0);
    overtaking.path = {{0.0, Pose2(-24.0, 0.0, 0.0)}, {10.0, Pose2(36.0, 0.0, 0.0)}};
    future.setMovingObstacles({overtaking});
  }
  std::vector<LaneCandidate> plan(const LanePlanner& with) const { return with.plan(start, 0.0, 8.0, ref, 0.0, std::nullopt, 2.0); }
};

// The overtaking car catches the car (up to 2 m/s) about 7 s on, once a
// change of offset has had room. Beside it, the two covers need their
// centres 1.046 + 1.006 = 2.05 m apart: the 0.5 m steps give 2.0 at most,
// the lane's edges 3.2 - 0.9 - 0.15 = 2.15. The best candidate is the right
// edge, and it is not cut short.
TEST(LanePlanner, LetsWhatOvertakesPassAtTheLanesEdge) {
  Overtaken s;
  const auto candidates = s.plan(s.planner);
  ASSERT_FALSE(candidates.empty());
  const LaneCandidate& best = candidates.front();
  const double edge = 3.2 - 0.5 * s.params.width - s.planner.config().lane_margin_m;
  EXPECT_NEAR(best.offset, -edge, 1e-9);
  EXPECT_TRUE(best.profile.complete);
  for (const LaneCandidate& c : candidates) {
    if (std::abs(c.offset) < edge - 1e-9) {
      EXPECT_GT(c.cost, best.cost) << c.offset;
    }
  }
}

// Where nothing near the centre is clear every offset is tried; the budget stops the plan
// after `max_profiles` speed profiles (the last cycle's offset besides),
// and what it returns is the same as the unbudgeted plan's first ones.
TEST(LanePlanner, GivesNoMoreProfilesThanItsBudget) {
  Overtaken s;
  LanePlannerConfig unbudgeted;
  unbudgeted.max_profiles = 1000;
  const auto all = s.plan(LanePlanner(s.model, s.future, unbudgeted));
  LanePlannerConfig budgeted;
  budgeted.max_profiles = 3;
  const auto some = s.plan(LanePlanner(s.model, s.future, budgeted));
  ASSERT_GT(all.size(), 3u) << "not vacuous: more than the budget is tried without it";
  ASSERT_EQ(some.size(), 3u);
  // The first three tried: the centre, then 0.5 m right and left, each as
  // the unbudgeted plan has it.
  std::vector<double> offsets;
  for (const LaneCandidate& c : some) {
    offsets.push_back(c.offset);
    const auto same = std::find_if(all.begin(), all.end(), [&](const LaneCandidate& a) { return a.offset == c.offset && !a.returns; });
    ASSERT_NE(same, all.end()) << c.offset;
    EXPECT_EQ(same->cost, c.cost) << c.offset;
    EXPECT_EQ(same->profile.endS(), c.profile.endS()) << c.offset;
  }
  std::sort(offsets.begin(), offsets.end());
  EXPECT_EQ(offsets, (std::vector<double>{-0.5, 0.0, 0.5}));
}

TEST(LanePlanner, EndsExactlyAtTheStop) {
  EmptyLane s;
  const ReferencePath ref(straight(50.0, 6.0), 5.0);
  VehicleState start;
  start.x = 1.0;
  start.speed = 1.0;
  const auto candidates = s.planner.plan(start, 0.0, 8.0, ref, 0.0, LaneStop{9.0, 0.5}, 2.0);
  ASSERT_EQ(candidates.size(), 1u);  // 8 m to the stop: no room to settle elsewhere
  const LaneCandidate& c = candidates.front();
  EXPECT_TRUE(c.ends_at_stop);
  EXPECT_NEAR(c.path.back().x(), 9.0, 0.01);
  EXPECT_NEAR(c.path.back().y(), 0.5, 0.01);
  EXPECT_NEAR(c.path.back().heading(), 0.0, 0.01);
  // The path is the 8 m from x = 1 to 9 (its 0.5 m sideways adds about
  // 0.03 m), and the profile comes to rest within a station of its end (the
  // driver's rollout then stops on it: PmpDriver).
  double length = 0.0;
  for (std::size_t i = 1; i < c.path.size(); ++i) length += (c.path[i].translation() - c.path[i - 1].translation()).norm();
  EXPECT_NEAR(length, 8.0, 0.05);
  EXPECT_LE(c.profile.samples.back().v, 0.15);
  EXPECT_NEAR(c.profile.endS(), 8.0, 0.3);
}

// Planned again every cycle from where the car got to (as the driver does),
// a change of offset gets there: 2 m aside, at 1.5 m/s, the car is within
// 10 cm of the centre after 25 m (a change started afresh each cycle, flat,
// overshoots here by 0.47 m).
TEST(LanePlanner, AChangeOfOffsetPlannedAgainEachCycleGetsThere) {
  EmptyLane s;
  const ReferencePath ref(straight(80.0, 6.0), 5.0);
  VehicleState car;
  car.y = 2.0;
  car.speed = 1.5;
  double t = 0.0;
  while (car.x < 25.0) {
    const auto candidates = s.planner.plan(car, t, 8.0, ref, car.x, std::nullopt, 1.5);
    ASSERT_FALSE(candidates.empty());
    const LaneCandidate& best = candidates.front();
    s.planner.chose(best);
    // One cycle along its path at its profile's speed.
    const double along = best.profile.sAt(0.1) / s.planner.config().station_step_m;
    const std::size_t j = std::min(best.path.size() - 2, static_cast<std::size_t>(along));
    const double u = along - static_cast<double>(j);
    const Pose2& a = best.path[j];
    const Pose2& b = best.path[j + 1];
    car.x = a.x() + u * (b.x() - a.x());
    car.y = a.y() + u * (b.y() - a.y());
    car.heading = a.heading() + u * normalizeAngle(b.heading() - a.heading());
    car.speed = best.profile.vAt(0.1);
    t += 0.1;
  }
  EXPECT_LT(std::abs(car.y), 0.1);
}

TEST(LanePlanner, TheSameInputsGiveTheSameCandidates) {
  EmptyLane s;
  PredictedObstacle walker;
  walker.id = "walker";
  walker.body = DiscCover::ofDisc(0.3);
  walker.path = {{0.0, Pose2(12.0, 4.0, -M_PI / 2)}, {8.0, Pose2(12.0, -4.0, -M_PI / 2)}};
  s.future.setMovingObstacles({walker});
  const ReferencePath ref(straight(50.0, 6.0), 5.0);
  VehicleState start;
  start.speed = 1.8;
  const auto a = s.planner.plan(start, 0.0, 8.0, ref, 0.0, std::nullopt, 2.0);
  const auto b = s.planner.plan(start, 0.0, 8.0, ref, 0.0, std::nullopt, 2.0);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].offset, b[i].offset);
    EXPECT_EQ(a[i].cost, b[i].cost);
    EXPECT_EQ(a[i].profile.endS(), b[i].profile.endS());
  }
}

}  // namespace
}  // namespace avp::car
