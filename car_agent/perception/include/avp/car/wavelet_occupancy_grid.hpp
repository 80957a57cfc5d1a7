#pragma once

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "avp/car/laser_marking.hpp"
#include "avp/car/log_odds_grid.hpp"

namespace avp::car {

struct WogConfig {
  double resolution = 0.0625;  // m, the finest cells (the paper's 6.25 cm)
  // Scales 0 (a cell) to scales - 1 (a tile of 2^(scales-1) cells a side:
  // 4 m with the defaults, the paper's coarsest).
  int scales = 7;
  // Detail coefficients of the accumulated map smaller than this (absolute,
  // orthonormal basis) are dropped each time their tile is updated. One
  // dropped coefficient of scale j moves the cells under it by less than
  // threshold / 2^j; a whole drop pass moves a cell by less than
  // 3 * threshold. Coefficients of unchanged tiles are kept as they are, so
  // errors grow only where the map changes. Details below 1e-6 (float
  // rounding) are dropped whatever this says.
  double threshold = 0.05;
  LogOddsUpdate update;
};

// A log-odds occupancy map held in Haar wavelet space (docs/design.md,
// Wavelet Occupancy Grid): the world is cut into square tiles of
// 2^(scales-1) cells, each tile holds its orthonormal 2-D Haar transform —
// one approximation (the tile's scaling coefficient) and the detail
// coefficients above the threshold, sparse. An unobserved tile is not
// stored (L = 0: unknown).
//
// Update: the Haar transform is linear, W(L + Obs) = W(L) + W(Obs); the
// bound on the map is not, so a touched tile is reconstructed, each marked
// cell gets its bounded increment and is clamped there, and the tile is
// transformed back and thresholded. Tiles whose change would be nothing (a
// uniform tile already at the free bound, seen free again) are skipped.
class WaveletOccupancyGrid {
 public:
  explicit WaveletOccupancyGrid(const WogConfig& config = {});

  const WogConfig& config() const { return config_; }
  int tileSide() const { return side_; }              // cells
  double tileSize() const { return side_ * config_.resolution; }  // m

  void update(const LaserObservation& scan);

  // Mean log-odds of the block of side 2^scale cells holding `world`
  // (scale 0: the cell itself); 0 where nothing is known.
  double logOdds(const Vec2& world, int scale = 0) const;
  double probability(const Vec2& world, int scale = 0) const;
  // Sum of the log-odds over that block: for its n cells,
  // Σ L = log(Π p_occ / Π p_emp), so that
  // P(all occupied | all occupied or all empty) = σ(Σ L).
  double logOddsSum(const Vec2& world, int scale) const;
  double allOccupiedProbability(const Vec2& world, int scale) const;

  // Blocks of one scale, for the planner's free space: a block whose
  // sub-tree holds no detail coefficient is uniform (every cell has the mean
  // log-odds, within the threshold's error); a non-uniform block is where a
  // finer scale is needed. Only stored tiles are listed.
  struct Block {
    Vec2 min;              // world, lower-left corner
    double size;           // m
    double mean_log_odds;
    bool uniform;
  };
  std::vector<Block> blocks(int scale) const;

  // The fine log-odds over `window` (its resolution must be the map's and
  // its origin on the cell grid): 0 where nothing is known.
  std::vector<double> reconstruct(const GridWindow& window) const;

  std::size_t tiles() const { return tiles_.size(); }
  // Stored coefficients: every tile's approximation and its details.
  std::size_t coefficients() const;
  // Bytes held: per tile its key, record and coefficient arrays (capacity).
  std::size_t bytes() const;

 private:
  struct Tile {
    float approximation = 0.0f;
    std::vector<std::uint16_t> index;  // detail positions in the Mallat layout, ascending
    std::vector<float> detail;
  };
  using TileKey = std::int64_t;
  static TileKey key(int tx, int ty) {
    return (static_cast<std::int64_t>(tx) << 32) ^ static_cast<std::uint32_t>(ty);
  }
  // Tile and cell within it of a world point.
  void locate(const Vec2& world, int& tx, int& ty, int& cx, int& cy) const;
  const Tile* find(int tx, int ty) const;
  float coefficient(const Tile& tile, int position) const;
  // Approximation at `scale` of the block holding cell (cx, cy) of a tile.
  double approximation(const Tile& tile, int cx, int cy, int scale) const;
  // tile -> dense log-odds (side * side) in `out`.
  void expand(const Tile& tile, std::vector<double>& out) const;
  // Dense log-odds -> thresholded coefficients of `tile`.
  void compress(std::vector<double>& dense, Tile& tile);
  void updateTile(int tx, int ty, const std::uint8_t* marks, int stride);

  WogConfig config_;
  int levels_;  // scales - 1
  int side_;    // 2^levels
  std::unordered_map<TileKey, Tile> tiles_;
  // Work buffers.
  std::vector<std::uint8_t> marks_;
  mutable std::vector<double> dense_, scratch_;
};

}  // namespace avp::car
