#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "avp/sim/laser_scanner.hpp"

namespace avp::sim {
namespace {

constexpr double kPi = std::numbers::pi;

Scene wallScene(double x) {
  Scene scene;
  scene.statics.push_back({"wall", ShapeKind::kWall, Polygon({{x, -50}, {x + 0.2, -50}, {x + 0.2, 50}, {x, 50}})});
  scene.segments.push_back({{x, -50}, {x, 50}, 0});
  return scene;
}

LaserConfig noiseless() {
  LaserConfig c;
  c.range_sigma = 0.0;
  return c;
}

int beamAt(const LaserScanner& laser, double angle) {
  return static_cast<int>(std::lround((angle - laser.angleMin()) / laser.angleIncrement()));
}

TEST(LaserScanner, WallAtKnownDistanceAndAngle) {
  const LaserScanner laser(noiseless());
  ASSERT_NEAR(laser.angleIncrement(), 0.75 * kPi / 180.0, 1e-12);  // 270 deg over 360 intervals
  const auto ranges = laser.castExact(wallScene(5.0), Pose2(0, 0, 0), "self");
  // Beam k at angle a meets the wall x = 5 after 5 / cos(a).
  for (double deg : {0.0, 30.0, -45.0, 60.0}) {
    const int i = beamAt(laser, deg * kPi / 180.0);
    const double a = laser.angleMin() + i * laser.angleIncrement();
    EXPECT_NEAR(ranges[i], 5.0 / std::cos(a), 1e-9) << deg;
  }
  // Beams pointing away from the wall see nothing.
  EXPECT_EQ(ranges[beamAt(laser, kPi * 0.75)], 30.0);
  // Beyond 80.4 degrees the wall is farther than 30 m: 5 / cos(a) > 30.
  EXPECT_EQ(ranges[beamAt(laser, 81.0 * kPi / 180.0)], 30.0);
  EXPECT_LT(ranges[beamAt(laser, 80.0 * kPi / 180.0)], 30.0);
}

TEST(LaserScanner, SensorPoseRotatesTheScan) {
  const LaserScanner laser(noiseless());
  // Facing +y with the wall x = 5 on the right: the beam at -90 degrees meets it at 5 - 1 = 4.
  const auto ranges = laser.castExact(wallScene(5.0), Pose2(1, 0, kPi / 2), "self");
  EXPECT_NEAR(ranges[beamAt(laser, -kPi / 2)], 4.0, 1e-9);
  EXPECT_EQ(ranges[beamAt(laser, 0.0)], 30.0);  // straight ahead, parallel to the wall
}

TEST(LaserScanner, CircleAndOcclusionByANearerObject) {
  const LaserScanner laser(noiseless());
  Scene scene;
  scene.circles.push_back({"ped", {10, 0}, 1.0, Vec2::Zero()});
  auto ranges = laser.castExact(scene, Pose2(0, 0, 0), "self");
  EXPECT_NEAR(ranges[beamAt(laser, 0.0)], 9.0, 1e-9);
  // The circle subtends 2 asin(1 / 10) = 11.5 degrees: 15 beams of 0.75 degrees.
  int hits = 0;
  for (double r : ranges) hits += r < 30.0;
  EXPECT_EQ(hits, 15);
  // A car box between the sensor and the pedestrian hides it.
  scene.boxes.push_back({"car", ShapeKind::kCar, OrientedBox(Pose2(5, 0, 0), 2.0, 4.0), Vec2::Zero()});
  ranges = laser.castExact(scene, Pose2(0, 0, 0), "self");
  EXPECT_NEAR(ranges[beamAt(laser, 0.0)], 4.0, 1e-9);
  // ...but not the carrying car itself.
  ranges = laser.castExact(scene, Pose2(0, 0, 0), "car");
  EXPECT_NEAR(ranges[beamAt(laser, 0.0)], 9.0, 1e-9);
}

TEST(LaserScanner, NoiseIsSeededAndBounded) {
  LaserConfig config;
  config.range_sigma = 0.05;
  const LaserScanner laser(config);
  const Scene scene = wallScene(5.0);
  std::mt19937_64 a(7), b(7);
  const auto first = laser.scan(scene, Pose2(), "self", a);
  const auto second = laser.scan(scene, Pose2(), "self", b);
  EXPECT_EQ(first, second);
  const int i = beamAt(laser, 0.0);
  EXPECT_NEAR(first[i], 5.0, 0.25);
  EXPECT_NE(first[i], 5.0f);
}

}  // namespace
}  // namespace avp::sim
