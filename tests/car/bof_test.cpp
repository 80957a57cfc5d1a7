#include <cmath>

#include <gtest/gtest.h>

#include "avp/car/bayesian_occupancy_filter.hpp"
#include "avp/sim/laser_scanner.hpp"
#include "bof_slices.hpp"

namespace avp::car {
namespace {

using test::sliceOf;

// Masses are floats: relative precision about 1e-7 per operation.
constexpr double kMass = 1e-6;

BofConfig quiet() {
  BofConfig c;
  c.prior_occupied = 0.0;  // nothing enters: mass can only move or leave
  c.decay_rate = 0.0;
  return c;
}

TEST(Bof, SlicesAreOddAndCentredOnZero) {
  const BayesianOccupancyFilter bof(BofConfig{});
  EXPECT_EQ(bof.slices(), 121);
  EXPECT_TRUE(bof.sliceVelocity(60).isZero());
  EXPECT_TRUE(bof.sliceVelocity(0).isApprox(Vec2(-2.0, -2.0)));
  EXPECT_TRUE(bof.sliceVelocity(120).isApprox(Vec2(2.0, 2.0)));
  EXPECT_NEAR(BayesianOccupancyFilter(BofConfig{}).totalOccupiedMass(), 0.1 * 80 * 80, 640 * kMass);
}

TEST(Bof, RejectsImpossibleConfigurations) {
  const auto refused = [](auto change) {
    BofConfig c;
    change(c);
    EXPECT_THROW(BayesianOccupancyFilter{c}, std::invalid_argument);
  };
  refused([](BofConfig& c) { c.slices_x = 10; });
  refused([](BofConfig& c) { c.cells_y = 0; });
  refused([](BofConfig& c) { c.resolution = std::nan(""); });
  refused([](BofConfig& c) { c.p_detection = 1.5; });
  refused([](BofConfig& c) { c.epsilon = -1.0; });
  refused([](BofConfig& c) { c.threads = 0; });
  EXPECT_NO_THROW(BayesianOccupancyFilter{BofConfig{}});
}

TEST(Bof, PredictionConservesMassInsideTheGrid) {
  BofConfig c = quiet();
  c.epsilon = 0.5;  // velocities spread, mass stays
  BayesianOccupancyFilter bof(c);
  const int fast = sliceOf(bof, {0.8, 0.0});
  for (int x = 30; x < 34; ++x) bof.setCell(x, 40, 0.9, fast);
  const double before = bof.totalOccupiedMass();
  double centre_before = 0.0;
  for (int x = 30; x < 34; ++x) centre_before += x * bof.occupancy(x, 40) / before;
  for (int k = 0; k < 20; ++k) bof.predict(0.1);
  EXPECT_NEAR(bof.totalOccupiedMass(), before, before * kMass);
  // Most of the mass kept its velocity and moved 0.8 m/s x 2 s = 3.2 cells.
  double centre = 0.0, row = 0.0;
  for (int x = 0; x < 80; ++x) {
    centre += x * bof.occupancy(x, 40);
    row += bof.occupancy(x, 40);
  }
  EXPECT_NEAR(centre / row - centre_before, 3.2, 0.6);
}

TEST(Bof, MassLeavesAtTheBorderAndOnlyThere) {
  BayesianOccupancyFilter bof(quiet());
  BofConfig c = quiet();
  c.epsilon = 0.0;
  BayesianOccupancyFilter sharp(c);
  const int right = sliceOf(sharp, {2.0, 0.0});  // 4 cells per second
  sharp.setCell(78, 10, 0.8, right);
  sharp.setCell(40, 10, 0.8, right);
  sharp.predict(0.25);  // one cell
  EXPECT_NEAR(sharp.totalOccupiedMass(), 1.6, kMass);
  EXPECT_NEAR(sharp.occupancy(79, 10), 0.8, kMass);
  sharp.predict(0.25);  // the first leaves
  EXPECT_NEAR(sharp.totalOccupiedMass(), 0.8, kMass);
  EXPECT_NEAR(sharp.occupancy(42, 10), 0.8, kMass);
}

TEST(Bof, SlowObjectsAreNotFrozen) {
  BofConfig c = quiet();
  c.epsilon = 0.0;
  BayesianOccupancyFilter bof(c);
  const int slow = sliceOf(bof, {0.4, 0.0});  // 0.08 of a cell per 10 Hz frame
  bof.setCell(40, 40, 1.0, slow);
  for (int k = 0; k < 6; ++k) bof.predict(0.1);
  EXPECT_NEAR(bof.occupancy(40, 40), 1.0, kMass) << "0.48 of a cell: not yet";
  bof.predict(0.1);
  EXPECT_NEAR(bof.occupancy(41, 40), 1.0, kMass) << "0.56 of a cell: shifted";
  for (int k = 0; k < 50; ++k) bof.predict(0.1);  // 5.7 s at 0.4 m/s = 2.28 m = 4.56 cells
  EXPECT_NEAR(bof.occupancy(45, 40), 1.0, kMass);
}

TEST(Bof, DecayPullsTowardThePrior) {
  BofConfig c;
  c.prior_occupied = 0.2;
  c.decay_rate = 0.5;
  c.slices_x = c.slices_y = 1;  // one (zero) velocity: nothing moves, only the decay acts
  BayesianOccupancyFilter bof(c);
  bof.setCell(40, 40, 1.0, 0);
  bof.setCell(41, 40, 0.0, 0);
  bof.predict(1.0);
  const double k = 1.0 - std::exp(-0.5);
  EXPECT_NEAR(bof.occupancy(40, 40), 1.0 + k * (0.2 - 1.0), kMass);
  EXPECT_NEAR(bof.occupancy(41, 40), k * 0.2, kMass);
}

TEST(Bof, LaserClearsBeforeTheHitAndFillsAtIt) {
  BofConfig c;
  c.range_sigma = 0.05;
  BayesianOccupancyFilter bof(c, Vec2(-20, -20));
  LaserObservation scan;
  scan.sensor = Pose2(0, 0, 0);
  scan.angle_min = -0.1;
  scan.angle_increment = 0.01;
  scan.range_max = 30.0;
  scan.ranges.assign(21, 10.2f);  // a wall about 10 m ahead
  for (int k = 0; k < 3; ++k) bof.updateLaser(scan);
  // Bayes by hand: odds(occ) = 0.1/0.9, times (0.1/0.95)^3 before, (0.9/0.05)^3 at the hit.
  const double prior_odds = 0.1 / 0.9;
  const double free_odds = prior_odds * std::pow(0.1 / 0.95, 3);
  const double hit_odds = prior_odds * std::pow(0.9 / 0.05, 3);
  EXPECT_NEAR(bof.occupancyAt({5.0, 0.0}), free_odds / (1 + free_odds), kMass);
  EXPECT_NEAR(bof.occupancyAt({10.2, 0.0}), hit_odds / (1 + hit_odds), kMass);
  EXPECT_NEAR(bof.occupancyAt({12.0, 0.0}), 0.1, kMass) << "behind the hit: no information";
  EXPECT_NEAR(bof.occupancyAt({5.0, 5.0}), 0.1, kMass) << "out of the field of view";
}

TEST(Bof, ScrollingKeepsTheWorldInPlace) {
  BofConfig c = quiet();
  BayesianOccupancyFilter bof(c, Vec2(0, 0));
  bof.setCell(10, 10, 0.7, 60);
  const Vec2 where = bof.cellCentre(10, 10);
  bof.scrollTo(Vec2(2.0, -1.0));  // 4 cells right, 2 down
  EXPECT_TRUE(bof.origin().isApprox(Vec2(2.0, -1.0)));
  EXPECT_NEAR(bof.occupancyAt(where), 0.7, kMass);
  EXPECT_NEAR(bof.occupancy(6, 12), 0.7, kMass);
}

TEST(Bof, RecoversTheVelocityOfAMovingTarget) {
  // A pedestrian walking at (0.8, 0) m/s seen by a laser at 10 Hz: after 10
  // frames its velocity distribution peaks at the slice of 0.8 m/s.
  const BofConfig c;  // the defaults
  BayesianOccupancyFilter bof(c, Vec2(-10, -10));
  sim::LaserConfig lc;
  lc.range_sigma = 0.0;
  const sim::LaserScanner laser(lc);
  Vec2 target(2.0, 3.0);
  Vec2 mode;
  for (int frame = 0; frame <= 10; ++frame) {
    if (frame > 0) {
      bof.predict(0.1);
      target.x() += 0.08;
    }
    sim::Scene scene;
    scene.circles.push_back({"ped", target, 0.25, Vec2(0.8, 0)});
    const Pose2 sensor(0, 0, 0.8);
    LaserObservation scan{sensor, laser.angleMin(), laser.angleIncrement(), lc.range_max, {}};
    for (double r : laser.castExact(scene, sensor, "self")) scan.ranges.push_back(static_cast<float>(r));
    bof.updateLaser(scan);
  }
  // The pedestrian covers several cells: pool the joint masses of the cells
  // its disc overlaps, then take the mode.
  std::vector<double> pooled(bof.slices(), 0.0);
  double occupied = 0.0;
  for (int y = 0; y < c.cells_y; ++y) {
    for (int x = 0; x < c.cells_x; ++x) {
      const Vec2 gap = ((bof.cellCentre(x, y) - target).cwiseAbs().array() - 0.5 * c.resolution).max(0.0);
      if (gap.norm() >= 0.25) continue;
      for (int s = 0; s < bof.slices(); ++s) pooled[s] += bof.mass(s, x, y);
      occupied += bof.occupancy(x, y);
    }
  }
  ASSERT_GT(occupied, 1.0) << "the target was not seen";
  const auto best = std::max_element(pooled.begin(), pooled.end());
  mode = bof.sliceVelocity(static_cast<int>(best - pooled.begin()));
  EXPECT_TRUE(mode.isApprox(Vec2(0.8, 0.0))) << "mode " << mode.transpose();
}

// The paper's occlusion scenario: a pedestrian walking at 1.2 m/s passes
// behind a parked car (its 1.8 m width across the line of sight, 20 m away)
// and is hidden for about 1.9 s. For the first 1.5 s hidden, the filter's
// prediction must keep a high-occupancy area where the pedestrian is.
TEST(Bof, KeepsAHiddenPedestrianInMemory) {
  BofConfig c;
  c.epsilon = 0.2;
  BayesianOccupancyFilter bof(c, Vec2(-5, -20));
  sim::LaserConfig lc;
  lc.range_sigma = 0.0;
  const sim::LaserScanner laser(lc);
  const Pose2 sensor(0, 0, 0);
  const sim::SceneBox parked{"parked", sim::ShapeKind::kCar, OrientedBox(Pose2(22.25, 0.0, 0.0), 4.5, 1.8), Vec2::Zero()};
  sim::Scene car_only;
  car_only.boxes.push_back(parked);
  const auto shadow = laser.castExact(car_only, sensor, "self");
  const auto beam = [&](const Vec2& p) {
    const int i = static_cast<int>(std::lround((std::atan2(p.y(), p.x()) - laser.angleMin()) / laser.angleIncrement()));
    return std::clamp(i, 0, lc.beams - 1);
  };
  const auto hiddenByCar = [&](const Vec2& p) { return shadow[beam(p)] < p.norm() - 0.3; };
  Vec2 ped(25.0, -5.0);
  int judged = 0;
  for (int frame = 0; frame < 80 && judged < 15; ++frame) {
    if (frame > 0) {
      bof.predict(0.1);
      ped.y() += 0.12;
    }
    sim::Scene scene = car_only;
    scene.circles.push_back({"ped", ped, 0.25, Vec2(0, 1.2)});
    LaserObservation scan{sensor, laser.angleMin(), laser.angleIncrement(), lc.range_max, {}};
    for (double r : laser.castExact(scene, sensor, "self")) scan.ranges.push_back(static_cast<float>(r));
    bof.updateLaser(scan);
    if (!hiddenByCar(ped)) continue;
    ++judged;
    double near = 0.0, far_sum = 0.0;
    int far_count = 0;
    for (int y = 0; y < c.cells_y; ++y) {
      for (int x = 0; x < c.cells_x; ++x) {
        const Vec2 p = bof.cellCentre(x, y);
        const double d = (p - ped).norm();
        if (d < 1.0) near = std::max(near, bof.occupancy(x, y));
        if (hiddenByCar(p) && d > 2.0 && p.x() > 24.5) {  // in the shadow, beyond the car
          far_sum += bof.occupancy(x, y);
          ++far_count;
        }
      }
    }
    ASSERT_GT(far_count, 0);
    EXPECT_GE(near - far_sum / far_count, 0.2) << "frame " << frame << ", pedestrian at " << ped.transpose();
  }
  EXPECT_EQ(judged, 15) << "the pedestrian must be hidden for 1.5 s";
}

}  // namespace
}  // namespace avp::car

#include <random>

#include "bof_reference.hpp"

namespace avp::car {
namespace {

TEST(Bof, MatchesTheScalarReferenceOnRandomGridsAndScans) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  BofConfig c;
  c.cells_x = 30;
  c.cells_y = 24;
  c.slices_x = 5;
  c.slices_y = 7;
  c.decay_rate = 0.1;
  BayesianOccupancyFilter bof(c, Vec2(-7, -6));
  // Random masses, each cell summing to less than one.
  for (int y = 0; y < c.cells_y; ++y) {
    for (int x = 0; x < c.cells_x; ++x) {
      double total = 0.0;
      std::vector<double> w(bof.slices());
      for (double& v : w) total += v = u(rng);
      const double occupied = u(rng);
      for (int s = 0; s < bof.slices(); ++s) bof.mass(s, x, y) = occupied * w[s] / total;
    }
  }
  test::ReferenceBof reference(bof);
  for (int cycle = 0; cycle < 15; ++cycle) {
    LaserObservation scan{Pose2(u(rng) * 4 - 2, u(rng) * 4 - 2, u(rng) * 6.28), -1.5, 0.02, 12.0, {}};
    for (int b = 0; b < 151; ++b) scan.ranges.push_back(static_cast<float>(u(rng) < 0.2 ? 12.0 : 1.0 + 10.0 * u(rng)));
    const double dt = 0.05 + 0.1 * u(rng);
    bof.predict(dt);
    reference.predict(dt);
    bof.updateLaser(scan);
    reference.updateLaser(scan);
  }
  double worst = 0.0;
  for (int y = 0; y < c.cells_y; ++y)
    for (int x = 0; x < c.cells_x; ++x)
      for (int kx = 0; kx < c.slices_x; ++kx)
        for (int ky = 0; ky < c.slices_y; ++ky) {
          worst = std::max(worst, std::abs(bof.mass(ky * c.slices_x + kx, x, y) - reference.mass(x, y, kx, ky)));
        }
  EXPECT_LT(worst, 1e-4);
  EXPECT_GT(bof.totalOccupiedMass(), 1.0) << "the comparison is not of two empty grids";
}

}  // namespace
}  // namespace avp::car
