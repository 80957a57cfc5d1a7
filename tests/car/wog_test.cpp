#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "avp/car/haar.hpp"
#include "avp/car/wavelet_occupancy_grid.hpp"
#include "avp/sim/laser_scanner.hpp"

namespace avp::car {
namespace {

std::vector<double> randomGrid(int levels, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::vector<double> g(static_cast<std::size_t>(1) << (2 * levels));
  for (double& v : g) v = u(rng);
  return g;
}

TEST(Haar, ATwoByTwoBlockByHand) {
  // p[y][x] = {{1, 2}, {3, 4}}: a = 10 / 2, dx = (1 - 2 + 3 - 4) / 2,
  // dy = (1 + 2 - 3 - 4) / 2, dd = (1 - 2 - 3 + 4) / 2.
  std::vector<double> g{1, 2, 3, 4}, scratch(4);
  haarForward<double>(g, 1, scratch);
  EXPECT_DOUBLE_EQ(g[0], 5.0);
  EXPECT_DOUBLE_EQ(g[1], -1.0);
  EXPECT_DOUBLE_EQ(g[2], -2.0);
  EXPECT_DOUBLE_EQ(g[3], 0.0);
  for (int q = 0; q < 4; ++q) EXPECT_DOUBLE_EQ(haarChild(g[0], g[1], g[2], g[3], q % 2, q / 2), q + 1.0);
}

TEST(Haar, InverseUndoesForwardAndTheApproximationIsTheScaledSum) {
  std::mt19937_64 rng(3);
  for (int levels = 1; levels <= 7; ++levels) {
    const auto original = randomGrid(levels, rng);
    auto g = original;
    std::vector<double> scratch(g.size());
    haarForward<double>(g, levels, scratch);
    double sum = 0.0, energy = 0.0, energy_w = 0.0;
    for (double v : original) {
      sum += v;
      energy += v * v;
    }
    for (double v : g) energy_w += v * v;
    EXPECT_NEAR(g[0], sum / std::pow(2.0, levels), 1e-9);
    EXPECT_NEAR(energy_w, energy, 1e-9 * energy) << "orthonormal: energy is kept";
    haarInverse<double>(g, levels, scratch);
    double worst = 0.0;
    for (std::size_t i = 0; i < g.size(); ++i) worst = std::max(worst, std::abs(g[i] - original[i]));
    EXPECT_LT(worst, 1e-9) << "levels " << levels;
  }
}

TEST(Haar, IsLinear) {
  std::mt19937_64 rng(4);
  const int levels = 6;
  auto a = randomGrid(levels, rng), b = randomGrid(levels, rng);
  std::vector<double> sum(a.size()), scratch(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) sum[i] = a[i] + b[i];
  haarForward<double>(a, levels, scratch);
  haarForward<double>(b, levels, scratch);
  haarForward<double>(sum, levels, scratch);
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(sum[i], a[i] + b[i], 1e-9) << i;
}

// A small room with a few boxes and a pillar, scanned from random poses.
struct Room {
  sim::Scene scene;
  sim::LaserConfig laser_config;
  Room() {
    laser_config.range_max = 8.0;
    laser_config.range_sigma = 0.0;
    const auto box = [&](double x, double y, double th, double l, double w) {
      scene.boxes.push_back({"b", sim::ShapeKind::kCar, OrientedBox(Pose2(x, y, th), l, w), Vec2::Zero()});
    };
    box(0.0, 4.6, 0.0, 12.0, 0.4);   // walls
    box(0.0, -4.6, 0.0, 12.0, 0.4);
    box(5.8, 0.0, 0.0, 0.4, 9.0);
    box(-2.0, 1.5, 0.4, 2.0, 0.9);   // furniture
    box(2.5, -2.0, -0.2, 1.2, 1.2);
    scene.circles.push_back({"pillar", Vec2(1.0, 2.5), 0.3, Vec2::Zero()});
  }
  LaserObservation scan(const Pose2& at) const {
    const sim::LaserScanner laser(laser_config);
    LaserObservation z{at, laser.angleMin(), laser.angleIncrement(), laser_config.range_max, {}};
    for (double r : laser.castExact(scene, at, "self")) z.ranges.push_back(static_cast<float>(r));
    return z;
  }
};

Pose2 randomPose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> x(-4.0, 4.0), y(-3.5, 3.5), th(-3.14, 3.14);
  return Pose2(x(rng), y(rng), th(rng));
}

// The plain grid over the tiles the wavelet grid can touch from the room.
GridWindow roomWindow(const WaveletOccupancyGrid& wog) {
  // The room's 12 x 9 m and the 8 m the laser reaches beyond: 32 m a side.
  const double t = wog.tileSize();
  const int tiles = static_cast<int>(std::ceil(32.0 / t));
  return {Vec2(-0.5 * tiles * t, -0.5 * tiles * t), wog.config().resolution, tiles * wog.tileSide(),
          tiles * wog.tileSide()};
}

// Both maps built from the same scans of the room from seeded random poses.
struct BothMaps {
  WaveletOccupancyGrid wog;
  LogOddsGrid grid;
  BothMaps(const WogConfig& c, std::uint64_t seed, int scans) : wog(c), grid(roomWindow(wog), c.update) {
    const Room room;
    std::mt19937_64 rng(seed);
    for (int k = 0; k < scans; ++k) {
      const auto z = room.scan(randomPose(rng));
      wog.update(z);
      grid.update(z);
    }
  }
};

double worstDifference(const WaveletOccupancyGrid& wog, const LogOddsGrid& grid) {
  const auto fine = wog.reconstruct(grid.window());
  double worst = 0.0;
  for (std::size_t i = 0; i < fine.size(); ++i) worst = std::max(worst, std::abs(fine[i] - grid.values()[i]));
  return worst;
}

TEST(Wog, WithoutThresholdItIsThePlainGridUpdate) {
  WogConfig c;
  c.threshold = 0.0;
  const BothMaps maps(c, 5, 100);
  const auto& [wog, grid] = maps;
  // Floats hold the coefficients: about 1e-7 of the largest tile sums.
  EXPECT_LT(worstDifference(wog, grid), 1e-4);
  double occupied = 0.0;
  for (double l : grid.values()) occupied += l > 0.2;
  EXPECT_GT(occupied, 500) << "the comparison is not of two empty maps";
}

TEST(Wog, WithTheThresholdItStaysWithinItsErrorAndIsSparse) {
  WogConfig c;  // threshold 0.05
  const BothMaps maps(c, 6, 100);
  const auto& [wog, grid] = maps;
  // Each update of a tile moves its cells by less than 3 threshold (see
  // WogConfig); a tile is updated at most once per scan.
  const auto fine = wog.reconstruct(grid.window());
  double worst = 0.0, mean = 0.0;
  std::size_t agree = 0;
  for (std::size_t i = 0; i < fine.size(); ++i) {
    const double e = std::abs(fine[i] - grid.values()[i]);
    worst = std::max(worst, e);
    mean += e / static_cast<double>(fine.size());
    agree += classify(fine[i]) == classify(grid.values()[i]);
  }
  EXPECT_LT(worst, 100 * 3 * c.threshold);
  EXPECT_LT(mean, c.threshold);
  EXPECT_GT(static_cast<double>(agree) / static_cast<double>(fine.size()), 0.99);
  const std::size_t mapped_cells = wog.tiles() * wog.tileSide() * wog.tileSide();
  EXPECT_LT(wog.coefficients(), mapped_cells / 4) << "free space is uniform: few coefficients";
  EXPECT_GT(wog.bytes(), wog.coefficients() * 4);
}

TEST(Wog, TheMultiScaleFormulaMatchesBruteForce) {
  WogConfig c;
  c.threshold = 0.0;
  const BothMaps maps(c, 7, 30);
  const auto& [wog, grid] = maps;
  std::mt19937_64 rng(9);
  const GridWindow& w = grid.window();
  std::uniform_int_distribution<int> cell(0, w.cells_x - 1);
  int informative = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int scale = 1 + trial % 3;  // squares of 2, 4 and 8 cells a side
    const int n = 1 << scale;
    // A square aligned with the scale, inside the window.
    const int x0 = cell(rng) / n * n, y0 = cell(rng) / n * n;
    double q_log = 0.0, mean = 0.0;  // log of prod p_occ / prod p_emp, by brute force
    for (int y = y0; y < y0 + n; ++y) {
      for (int x = x0; x < x0 + n; ++x) {
        const double p = 1.0 / (1.0 + std::exp(-grid.logOdds(x, y)));
        q_log += std::log(p) - std::log(1.0 - p);
        mean += grid.logOdds(x, y) / (n * n);
      }
    }
    const Vec2 inside = w.origin + w.resolution * Vec2(x0 + 0.5, y0 + 0.5);
    const double q = std::exp(q_log);
    EXPECT_NEAR(wog.allOccupiedProbability(inside, scale), q / (1.0 + q), 1e-4);
    EXPECT_NEAR(wog.logOdds(inside, scale), mean, 1e-4);
    informative += std::abs(mean) > 0.1;
  }
  EXPECT_GT(informative, 30) << "most squares were unknown";
}

TEST(Wog, UniformBlocksAreUniformAndTheOthersAreNot) {
  WogConfig c;
  c.threshold = 0.0;
  WaveletOccupancyGrid wog(c);
  const Room room;
  std::mt19937_64 rng(8);
  for (int k = 0; k < 20; ++k) wog.update(room.scan(randomPose(rng)));
  const int scale = 3;
  int uniform = 0, mixed = 0;
  for (const auto& b : wog.blocks(scale)) {
    const int n = 1 << scale;
    const GridWindow w{b.min, c.resolution, n, n};
    const auto cells = wog.reconstruct(w);
    const auto [lo, hi] = std::minmax_element(cells.begin(), cells.end());
    if (b.uniform) {
      ++uniform;
      ASSERT_LT(*hi - *lo, 1e-4);
      ASSERT_NEAR(b.mean_log_odds, *lo, 1e-4);
    } else {
      ++mixed;
      ASSERT_GT(*hi - *lo, 1e-6);
    }
  }
  EXPECT_GT(uniform, 100);
  EXPECT_GT(mixed, 10);
}

TEST(Wog, TheMapIsBoundedAndForgetsNothingUnseen) {
  WogConfig c;
  WaveletOccupancyGrid wog(c);
  const Room room;
  const auto z = room.scan(Pose2(0, 0, 0));
  for (int k = 0; k < 200; ++k) wog.update(z);
  // The wall ahead (x = 5.6) is at the upper bound, the space before it at
  // the lower one; behind the wall nothing is known.
  EXPECT_NEAR(wog.logOdds({5.62, 0.0}), c.update.max_log_odds, 3 * c.threshold);
  EXPECT_NEAR(wog.logOdds({3.0, 0.5}), c.update.min_log_odds, 3 * c.threshold);
  EXPECT_NEAR(wog.logOdds({7.0, 0.0}), 0.0, 3 * c.threshold);
  EXPECT_EQ(wog.logOdds({100.0, 100.0}), 0.0) << "no tile there";
  EXPECT_NEAR(wog.probability({3.0, 0.5}), 1.0 / (1.0 + std::exp(-c.update.min_log_odds)), 0.01);
}

TEST(Wog, RejectsImpossibleConfigurations) {
  WogConfig c;
  c.scales = 0;
  EXPECT_THROW(WaveletOccupancyGrid{c}, std::invalid_argument);
  c.scales = 12;
  EXPECT_THROW(WaveletOccupancyGrid{c}, std::invalid_argument);
  c.scales = 7;
  c.resolution = std::nan("");
  EXPECT_THROW(WaveletOccupancyGrid{c}, std::invalid_argument);
}

}  // namespace
}  // namespace avp::car
