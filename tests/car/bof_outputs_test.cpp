#include <cmath>

#include <gtest/gtest.h>

#include "avp/car/bof_outputs.hpp"
#include "bof_slices.hpp"

namespace avp::car {
namespace {

using test::sliceOf;

BofConfig empty() {
  BofConfig c;
  c.prior_occupied = 0.0;
  return c;
}

// The car stands at the origin facing +x; a 4.5 x 1.8 footprint.
const OrientedBox kCar(Pose2(0, 0, 0), 4.5, 1.8);

TEST(Danger, AnApproachingTargetIsDangerousWithinTheHorizonOnly) {
  BayesianOccupancyFilter bof(empty(), Vec2(-20, -20));
  // A target 6 m ahead of the car's centre (3.75 m from its bumper), coming at 1.2 m/s.
  const int ix = static_cast<int>((6.0 + 20) / 0.5), iy = static_cast<int>((0.1 + 20) / 0.5);
  bof.setCell(ix, iy, 0.8, sliceOf(bof, {-1.2, 0.0}));
  const DangerMap soon = dangerMap(bof, kCar, Vec2::Zero(), 5.0);
  const std::size_t i = static_cast<std::size_t>(iy) * 80 + ix;
  EXPECT_NEAR(soon.probability[i], 0.8, 1e-6);
  // The cell centre (6.25, 0.25) reaches the footprint grown by half a cell
  // (x <= 2.5) after (6.25 - 2.5) / 1.2 s.
  EXPECT_NEAR(soon.time_to_collision[i], (6.25 - 2.5) / 1.2, 1e-9);
  EXPECT_NEAR(dangerMap(bof, kCar, Vec2::Zero(), 2.0).probability[i], 0.0, 0.0) << "beyond the horizon";
  // The same target moving away, or the car driving away faster than it comes: no danger.
  BayesianOccupancyFilter away(empty(), Vec2(-20, -20));
  away.setCell(ix, iy, 0.8, sliceOf(away, {1.2, 0.0}));
  EXPECT_EQ(dangerMap(away, kCar, Vec2::Zero(), 5.0).max_probability, 0.0);
  // A car driving at it: relative velocity doubles, time halves.
  const DangerMap driving = dangerMap(bof, kCar, Vec2(1.2, 0.0), 5.0);
  EXPECT_NEAR(driving.time_to_collision[i], (6.25 - 2.5) / 2.4, 1e-9);
}

TEST(Danger, SafeSpeedLetsTheCarStopBeforeTheDanger) {
  BayesianOccupancyFilter bof(empty(), Vec2(-20, -20));
  const int ix = static_cast<int>((8.0 + 20) / 0.5), iy = static_cast<int>((0.1 + 20) / 0.5);
  bof.setCell(ix, iy, 0.9, sliceOf(bof, {-0.8, 0.0}));
  const DangerMap danger = dangerMap(bof, kCar, Vec2::Zero(), 10.0);
  const double v = safeSpeed(bof, danger, kCar, 2.0, 10.0);
  // Gap: cell centre (8.25, 0.25) to the bumper x = 2.25 is 6.0, less half a cell and 0.5 m: 5.25 m.
  EXPECT_NEAR(v, std::sqrt(2.0 * 2.0 * 5.25), 1e-9);
  EXPECT_EQ(safeSpeed(bof, dangerMap(bof, kCar, Vec2::Zero(), 1.0), kCar, 2.0, 10.0), 10.0) << "nothing within 1 s";
  EXPECT_EQ(safeSpeed(bof, danger, kCar, 2.0, 3.0), 3.0) << "never above the car's own limit";
}

TEST(MovingObstacles, ConfidentMovingCellsOnly) {
  BayesianOccupancyFilter bof(empty(), Vec2(0, 0));
  bof.setCell(10, 10, 0.9, sliceOf(bof, {0.8, 0.0}));   // moving, sure
  bof.setCell(20, 20, 0.9, sliceOf(bof, {0.0, 0.0}));   // standing
  bof.setCell(30, 30, 0.3, sliceOf(bof, {0.8, 0.0}));   // unsure
  const auto obstacles = movingObstacles(bof);
  ASSERT_EQ(obstacles.size(), 1u);
  EXPECT_TRUE(obstacles[0].velocity.isApprox(Vec2(0.8, 0.0)));
  EXPECT_TRUE(obstacles[0].positionAt(2.0).isApprox(bof.cellCentre(10, 10) + Vec2(1.6, 0.0)));
}

TEST(TrackedObservation, WeighsTheVelocitySlicesOfTheCellsAtTheTrack) {
  BofConfig c;
  c.prior_occupied = 0.3;
  BayesianOccupancyFilter bof(c, Vec2(0, 0));
  updateTracked(bof, {Vec2(10.25, 10.25), Vec2(1.2, -0.4), 0.3, 0.3, 0.9});
  // At the track: occupancy up, velocity distribution peaked at the track's velocity.
  EXPECT_GT(bof.occupancy(20, 20), 0.3);
  EXPECT_TRUE(bof.velocityMode(20, 20).isApprox(Vec2(1.2, -0.4)));
  // Far from it: untouched.
  EXPECT_NEAR(bof.occupancy(40, 40), 0.3, 1e-6);
  // Each cell still sums to one at most.
  EXPECT_LE(bof.occupancy(20, 20), 1.0 + 1e-6);
}

}  // namespace
}  // namespace avp::car
