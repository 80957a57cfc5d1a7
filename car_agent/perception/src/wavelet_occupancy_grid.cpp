#include "avp/car/wavelet_occupancy_grid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "avp/car/haar.hpp"

namespace avp::car {

namespace {

double sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

}  // namespace

WaveletOccupancyGrid::WaveletOccupancyGrid(const WogConfig& config) : config_(config) {
  if (config_.scales < 1 || config_.scales > 9) {
    // 2^8 = 256 cells a side is the most a 16-bit position can address.
    throw std::invalid_argument(fmt::format("wavelet grid: scales must be 1 to 9, not {}", config_.scales));
  }
  if (!(config_.resolution > 0.0) || !std::isfinite(config_.resolution)) {
    throw std::invalid_argument("wavelet grid: the resolution must be a positive number of metres");
  }
  levels_ = config_.scales - 1;
  side_ = 1 << levels_;
  dense_.resize(static_cast<std::size_t>(side_) * side_);
  scratch_.resize(dense_.size());
}

void WaveletOccupancyGrid::locate(const Vec2& world, int& tx, int& ty, int& cx, int& cy) const {
  const auto fx = static_cast<long>(std::floor(world.x() / config_.resolution));
  const auto fy = static_cast<long>(std::floor(world.y() / config_.resolution));
  const auto floorDiv = [](long a, long b) { return a >= 0 ? a / b : -((-a + b - 1) / b); };
  tx = static_cast<int>(floorDiv(fx, side_));
  ty = static_cast<int>(floorDiv(fy, side_));
  cx = static_cast<int>(fx - static_cast<long>(tx) * side_);
  cy = static_cast<int>(fy - static_cast<long>(ty) * side_);
}

const WaveletOccupancyGrid::Tile* WaveletOccupancyGrid::find(int tx, int ty) const {
  const auto it = tiles_.find(key(tx, ty));
  return it == tiles_.end() ? nullptr : &it->second;
}

float WaveletOccupancyGrid::coefficient(const Tile& tile, int position) const {
  const auto it = std::lower_bound(tile.index.begin(), tile.index.end(), static_cast<std::uint16_t>(position));
  return it != tile.index.end() && *it == position ? tile.detail[static_cast<std::size_t>(it - tile.index.begin())]
                                                   : 0.0f;
}

double WaveletOccupancyGrid::approximation(const Tile& tile, int cx, int cy, int scale) const {
  // Down the tree from the tile's approximation to the node of `scale`.
  double a = tile.approximation;
  for (int j = levels_; j > scale; --j) {
    const int h = side_ >> j, u = cx >> j, v = cy >> j;
    const double dx = coefficient(tile, v * side_ + u + h);
    const double dy = coefficient(tile, (v + h) * side_ + u);
    const double dd = coefficient(tile, (v + h) * side_ + u + h);
    a = haarChild(a, dx, dy, dd, (cx >> (j - 1)) & 1, (cy >> (j - 1)) & 1);
  }
  return a;
}

double WaveletOccupancyGrid::logOddsSum(const Vec2& world, int scale) const {
  scale = std::clamp(scale, 0, levels_);
  int tx = 0, ty = 0, cx = 0, cy = 0;
  locate(world, tx, ty, cx, cy);
  const Tile* tile = find(tx, ty);
  if (tile == nullptr) return 0.0;
  return approximation(*tile, cx, cy, scale) * static_cast<double>(1 << scale);  // sum = a * 2^scale
}

double WaveletOccupancyGrid::logOdds(const Vec2& world, int scale) const {
  scale = std::clamp(scale, 0, levels_);
  return logOddsSum(world, scale) / static_cast<double>(1 << (2 * scale));
}

double WaveletOccupancyGrid::probability(const Vec2& world, int scale) const { return sigmoid(logOdds(world, scale)); }

double WaveletOccupancyGrid::allOccupiedProbability(const Vec2& world, int scale) const {
  return sigmoid(logOddsSum(world, scale));
}

void WaveletOccupancyGrid::expand(const Tile& tile, std::vector<double>& out) const {
  out.assign(static_cast<std::size_t>(side_) * side_, 0.0);
  out[0] = tile.approximation;
  for (std::size_t i = 0; i < tile.index.size(); ++i) out[tile.index[i]] = tile.detail[i];
  haarInverse<double>(out, levels_, scratch_);
}

void WaveletOccupancyGrid::compress(std::vector<double>& dense, Tile& tile) {
  haarForward<double>(dense, levels_, scratch_);
  tile.approximation = static_cast<float>(dense[0]);
  // Below 1e-6 a detail is the rounding of float coefficients: never kept,
  // or a uniform tile would never read as uniform again.
  const double threshold = std::max(config_.threshold, 1e-6);
  std::size_t kept = 0;
  for (std::size_t i = 1; i < dense.size(); ++i) kept += std::abs(dense[i]) >= threshold;
  // Sized once: the arrays hold exactly what is kept (the footprint counts
  // capacity), without a reallocation per update.
  tile.index.resize(kept);
  tile.detail.resize(kept);
  if (tile.index.capacity() > kept + kept / 4 + 8) {
    tile.index.shrink_to_fit();
    tile.detail.shrink_to_fit();
  }
  std::size_t k = 0;
  for (std::size_t i = 1; i < dense.size(); ++i) {
    if (std::abs(dense[i]) >= threshold) {
      tile.index[k] = static_cast<std::uint16_t>(i);
      tile.detail[k++] = static_cast<float>(dense[i]);
    }
  }
}

void WaveletOccupancyGrid::updateTile(int tx, int ty, const std::uint8_t* marks, int stride) {
  const LogOddsUpdate& u = config_.update;
  Tile& tile = tiles_[key(tx, ty)];
  if (tile.index.empty()) {
    // Uniform: nothing changes if every mark would leave the cells where
    // they are (seen free again at the free bound, say).
    const double level = tile.approximation / static_cast<double>(side_);
    bool changes = false;
    for (int y = 0; y < side_ && !changes; ++y) {
      for (int x = 0; x < side_ && !changes; ++x) changes = u.apply(level, marks[y * stride + x]) != level;
    }
    if (!changes) return;
  }
  expand(tile, dense_);
  bool changed = false;
  for (int y = 0; y < side_; ++y) {
    for (int x = 0; x < side_; ++x) {
      const std::uint8_t mark = marks[y * stride + x];
      if (mark == kBeamUnseen) continue;
      double& l = dense_[static_cast<std::size_t>(y) * side_ + x];
      const double next = u.apply(l, mark);
      changed |= next != l;
      l = next;
    }
  }
  if (changed) compress(dense_, tile);
}

void WaveletOccupancyGrid::update(const LaserObservation& scan) {
  if (!scan.sensor.translation().allFinite()) return;
  // The window: whole tiles around everything the beams can reach.
  const double reach = scan.range_max + config_.update.hit_half_width;
  if (!(reach > 0.0) || !std::isfinite(reach)) return;
  const double tile_m = tileSize();
  const Vec2 s = scan.sensor.translation();
  const int tx0 = static_cast<int>(std::floor((s.x() - reach) / tile_m));
  const int ty0 = static_cast<int>(std::floor((s.y() - reach) / tile_m));
  const int tx1 = static_cast<int>(std::floor((s.x() + reach) / tile_m));
  const int ty1 = static_cast<int>(std::floor((s.y() + reach) / tile_m));
  const int tiles_x = tx1 - tx0 + 1, tiles_y = ty1 - ty0 + 1;
  const GridWindow window{Vec2(tx0 * tile_m, ty0 * tile_m), config_.resolution, tiles_x * side_, tiles_y * side_};
  markLaserBeams(scan, window, config_.update.hit_half_width, marks_);
  for (int ty = 0; ty < tiles_y; ++ty) {
    for (int tx = 0; tx < tiles_x; ++tx) {
      const std::uint8_t* origin = marks_.data() + static_cast<std::size_t>(ty) * side_ * window.cells_x +
                                   static_cast<std::size_t>(tx) * side_;
      bool touched = false;
      for (int y = 0; y < side_ && !touched; ++y) {
        const std::uint8_t* row = origin + static_cast<std::size_t>(y) * window.cells_x;
        touched = std::any_of(row, row + side_, [](std::uint8_t m) { return m != kBeamUnseen; });
      }
      if (touched) updateTile(tx0 + tx, ty0 + ty, origin, window.cells_x);
    }
  }
}

std::vector<WaveletOccupancyGrid::Block> WaveletOccupancyGrid::blocks(int scale) const {
  scale = std::clamp(scale, 0, levels_);
  const int per_side = side_ >> scale;
  const double size = config_.resolution * (1 << scale);
  std::vector<Block> out;
  std::vector<char> uniform;
  for (const auto& [k, tile] : tiles_) {
    const int tx = static_cast<int>(k >> 32), ty = static_cast<int>(static_cast<std::int32_t>(k & 0xffffffff));
    // A detail of level j <= scale lies inside one block of `scale`: that
    // block is not uniform. Coarser details shift whole blocks.
    uniform.assign(static_cast<std::size_t>(per_side) * per_side, 1);
    for (std::uint16_t position : tile.index) {
      const int x = position % side_, y = position / side_;
      // The level of a Mallat position: h = side / 2^j is the highest power
      // of two <= max(x, y).
      const int m = std::max(x, y);
      int h = 1;
      while (2 * h <= m) h *= 2;
      const int j = levels_ - static_cast<int>(std::log2(h));
      if (j > scale) continue;
      const int u = x >= h ? x - h : x, v = y >= h ? y - h : y;  // node at level j
      const int bx = (u << j) >> scale, by = (v << j) >> scale;
      uniform[static_cast<std::size_t>(by) * per_side + bx] = 0;
    }
    for (int by = 0; by < per_side; ++by) {
      for (int bx = 0; bx < per_side; ++bx) {
        const int cx = bx << scale, cy = by << scale;
        const double mean = approximation(tile, cx, cy, scale) / static_cast<double>(1 << scale);
        out.push_back({Vec2((static_cast<double>(tx) * side_ + cx) * config_.resolution,
                            (static_cast<double>(ty) * side_ + cy) * config_.resolution),
                       size, mean, uniform[static_cast<std::size_t>(by) * per_side + bx] != 0});
      }
    }
  }
  return out;
}

std::vector<double> WaveletOccupancyGrid::reconstruct(const GridWindow& window) const {
  std::vector<double> out(static_cast<std::size_t>(window.cells_x) * window.cells_y, 0.0);
  const long gx0 = std::lround(window.origin.x() / config_.resolution);
  const long gy0 = std::lround(window.origin.y() / config_.resolution);
  std::vector<double> dense;
  for (const auto& [k, tile] : tiles_) {
    const long tx = k >> 32, ty = static_cast<std::int32_t>(k & 0xffffffff);
    // The tile's cells in window coordinates.
    const long x0 = tx * side_ - gx0, y0 = ty * side_ - gy0;
    if (x0 + side_ <= 0 || y0 + side_ <= 0 || x0 >= window.cells_x || y0 >= window.cells_y) continue;
    expand(tile, dense);
    for (int y = 0; y < side_; ++y) {
      const long wy = y0 + y;
      if (wy < 0 || wy >= window.cells_y) continue;
      for (int x = 0; x < side_; ++x) {
        const long wx = x0 + x;
        if (wx < 0 || wx >= window.cells_x) continue;
        out[static_cast<std::size_t>(wy) * window.cells_x + wx] = dense[static_cast<std::size_t>(y) * side_ + x];
      }
    }
  }
  return out;
}

std::size_t WaveletOccupancyGrid::coefficients() const {
  std::size_t n = 0;
  for (const auto& [k, tile] : tiles_) n += 1 + tile.detail.size();
  return n;
}

std::size_t WaveletOccupancyGrid::bytes() const {
  // The hash node holds the key and the record; its next pointer and the
  // bucket array come on top.
  std::size_t n = tiles_.bucket_count() * sizeof(void*);
  for (const auto& [k, tile] : tiles_) {
    n += sizeof(void*) + sizeof(TileKey) + sizeof(Tile) + tile.index.capacity() * sizeof(std::uint16_t) +
         tile.detail.capacity() * sizeof(float);
  }
  return n;
}

}  // namespace avp::car
