// The distance-time search against cases worked by hand: what the fastest
// profile reaches on a free road, a yield where passing first is out of
// reach, a pass where it is not, an exact stop, and determinism.
#include <gtest/gtest.h>

#include "avp/car/distance_time_search.hpp"

namespace avp::car {
namespace {

// 8 s in steps of 0.2 s, 30 m in stations of 0.25 m, a limit of 2 m/s.
DistanceTimeMap road() {
  DistanceTimeMap map(41, 121, 0.2, 0.25);
  for (std::size_t j = 0; j < map.stations(); ++j) map.speedLimit(j) = 2.0;
  return map;
}

// Stations [s0, s1) m blocked from t0 to t1 s (both included).
void block(DistanceTimeMap& map, double s0, double s1, double t0, double t1) {
  for (std::size_t k = 0; k < map.times(); ++k) {
    const double t = k * map.dt();
    if (t < t0 - 1e-9 || t > t1 + 1e-9) continue;
    for (std::size_t j = 0; j < map.stations(); ++j) {
      if (j * map.ds() >= s0 - 1e-9 && j * map.ds() < s1 - 1e-9) map.block(k, j);
    }
  }
}

TEST(DistanceTimeSearch, OnAFreeRoadAcceleratesToTheLimitAndHoldsIt) {
  // From rest at 1 m/s^2 to 2 m/s takes 2 s and 2 m; then 6 s at 2 m/s: 14 m.
  const auto profile = searchSpeedProfile(road(), 0.0, 0.0, std::nullopt);
  ASSERT_TRUE(profile);
  ASSERT_EQ(profile->samples.size(), 41u);
  EXPECT_NEAR(profile->samples.back().v, 2.0, 0.05);
  EXPECT_NEAR(profile->endS(), 14.0, 0.3);
  EXPECT_FALSE(profile->yields);
  for (const auto& s : profile->samples) EXPECT_LE(s.v, 2.0 + 0.05);
}

TEST(DistanceTimeSearch, YieldsToWhatCrossesWhenPassingFirstIsOutOfReach) {
  // Someone on stations [5, 7) m from 2 s to 6 s. At the limit from 2 m/s the
  // car is at 4 m at 2 s: it cannot be past 7 m by then, so it must not be
  // at 5 m or beyond (the station at or after s) until 6 s has passed.
  DistanceTimeMap map = road();
  block(map, 5.0, 7.0, 2.0, 6.0);
  const auto profile = searchSpeedProfile(map, 2.0, 0.0, std::nullopt);
  ASSERT_TRUE(profile);
  double slowest = 2.0;
  for (const auto& s : profile->samples) {
    if (s.t >= 2.0 - 1e-9 && s.t <= 6.0 + 1e-9) {
      EXPECT_LE(s.s, 4.75 + 1e-9) << "at " << s.t << " s";
    }
    slowest = std::min(slowest, s.v);
  }
  EXPECT_LT(slowest, 1.0);
  // ...and goes on once it has passed: at most 2 m/s from 6 s, so short of 4.75 + 4 m.
  EXPECT_GT(profile->endS(), 7.0);
  EXPECT_LE(profile->endS(), 4.75 + 2.0 * 2.0 + 1e-6);
}

TEST(DistanceTimeSearch, PassesBeforeWhatCrossesWhenItIsPastInTime) {
  // Someone on stations [8, 10) m from 6 s to 8 s: at 2 m/s the car is past
  // 10 m at 5 s, a second before: it keeps its speed.
  DistanceTimeMap map = road();
  block(map, 8.0, 10.0, 6.0, 8.0);
  const auto profile = searchSpeedProfile(map, 2.0, 0.0, std::nullopt);
  ASSERT_TRUE(profile);
  for (const auto& s : profile->samples) EXPECT_GE(s.v, 1.9) << "at " << s.t << " s";
  EXPECT_NEAR(profile->endS(), 16.0, 0.3);
}

TEST(DistanceTimeSearch, StopsAtTheStopAndNotBeyond) {
  // From 2 m/s, a stop 6 m ahead (the comfortable deceleration, 1 m/s^2,
  // needs 2 m of it): the profile ends at rest within a station of it.
  const auto profile = searchSpeedProfile(road(), 2.0, 0.0, 6.0);
  ASSERT_TRUE(profile);
  for (const auto& s : profile->samples) EXPECT_LE(s.s, 6.0 + 1e-6);
  EXPECT_NEAR(profile->endS(), 6.0, 0.25);
  EXPECT_DOUBLE_EQ(profile->samples.back().v, 0.0);
}

TEST(DistanceTimeSearch, NothingWhenTheFirstStepIsBlocked) {
  DistanceTimeMap map = road();
  block(map, 0.0, 30.0, 0.0, 0.2);
  EXPECT_FALSE(searchSpeedProfile(map, 1.0, 0.0, std::nullopt));
}

TEST(DistanceTimeSearch, TheSameInputsGiveTheSameProfile) {
  DistanceTimeMap map = road();
  block(map, 5.0, 7.0, 2.0, 6.0);
  block(map, 12.0, 13.0, 5.0, 7.0);
  const auto a = searchSpeedProfile(map, 1.3, 0.2, 20.0);
  const auto b = searchSpeedProfile(map, 1.3, 0.2, 20.0);
  ASSERT_TRUE(a && b);
  ASSERT_EQ(a->samples.size(), b->samples.size());
  for (std::size_t k = 0; k < a->samples.size(); ++k) {
    EXPECT_EQ(a->samples[k].s, b->samples[k].s);
    EXPECT_EQ(a->samples[k].v, b->samples[k].v);
  }
  EXPECT_EQ(a->cost, b->cost);
}

TEST(SpeedProfile, InterpolatesWithinAStepAndStandsWhereItStops) {
  SpeedProfile p;
  p.samples = {{0.0, 0.0, 2.0, -2.0}, {1.0, 1.0, 0.0, 0.0}, {2.0, 1.0, 0.0, 0.0}};
  EXPECT_DOUBLE_EQ(p.sAt(0.5), 2.0 * 0.5 - 0.5 * 2.0 * 0.25);
  EXPECT_DOUBLE_EQ(p.vAt(0.5), 1.0);
  EXPECT_DOUBLE_EQ(p.sAt(1.5), 1.0);
  EXPECT_DOUBLE_EQ(p.aAt(1.5), 0.0);
}

}  // namespace
}  // namespace avp::car
