// The geometric paths of manoeuvres (OMPL's Reeds-Shepp and Dubins state
// spaces) against lengths computed by hand.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "avp/car/parking_manoeuvre.hpp"

namespace avp::car {
namespace {

// Every step of the path goes the way the car faces (no reverse).
bool forwardOnly(const ParkingManoeuvre& m) {
  for (std::size_t i = 0; i + 1 < m.path.size(); ++i) {
    const Vec2 d = m.path[i + 1].translation() - m.path[i].translation();
    if (d.dot(Vec2(std::cos(m.path[i].heading()), std::sin(m.path[i].heading()))) < -1e-9) return false;
  }
  return true;
}

void expectEndsAt(const ParkingManoeuvre& m, const Pose2& to) {
  ASSERT_FALSE(m.path.empty());
  EXPECT_NEAR(m.path.back().x(), to.x(), 1e-6);
  EXPECT_NEAR(m.path.back().y(), to.y(), 1e-6);
  EXPECT_NEAR(normalizeAngle(m.path.back().heading() - to.heading()), 0.0, 1e-6);
}

TEST(ParkingManoeuvre, AQuarterCircleIsBothShortestPaths) {
  const double r = 5.0;
  const Pose2 from(0, 0, 0), to(r, r, 0.5 * std::numbers::pi);
  for (const ParkingManoeuvre& m : {reedsShepp(from, to, r, 0.25), dubins(from, to, r, 0.25)}) {
    EXPECT_NEAR(m.length, 0.5 * std::numbers::pi * r, 1e-6);
    EXPECT_TRUE(forwardOnly(m));
    expectEndsAt(m, to);
  }
}

TEST(ParkingManoeuvre, BackwardsReedsSheppReversesAndDubinsLoopsRound) {
  // 1 m straight back: Reeds-Shepp reverses 1 m; a Dubins car must turn
  // round and come back: at least a full circle's worth of turning.
  const double r = 2.0;
  const Pose2 from(0, 0, 0), to(-1, 0, 0);
  const ParkingManoeuvre rs = reedsShepp(from, to, r, 0.1);
  EXPECT_NEAR(rs.length, 1.0, 1e-6);
  EXPECT_FALSE(forwardOnly(rs));
  const ParkingManoeuvre d = dubins(from, to, r, 0.1);
  EXPECT_GT(d.length, 2.0 * std::numbers::pi * r);
  EXPECT_TRUE(forwardOnly(d));
  expectEndsAt(d, to);
}

}  // namespace
}  // namespace avp::car
