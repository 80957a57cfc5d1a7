#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "avp/car/laser_marking.hpp"

namespace avp::car {

// How one scan changes a cell's log-odds L = log(p(occ) / p(emp)), shared by
// the plain grid and the wavelet grid (docs/design.md, Wavelet Occupancy
// Grid). The defaults are OctoMap's: a hit adds log(0.7 / 0.3), a beam
// through adds log(0.4 / 0.6), and L stays within [log(0.12 / 0.88),
// log(0.97 / 0.03)], so that a wall seen 500 times still gives way when it
// moves, and a cell seen free for minutes still turns occupied after a few
// hits.
struct LogOddsUpdate {
  double hit = 0.847;           // log-odds added by a hit
  double free = -0.405;         // log-odds added by a beam passing through
  double max_increment = 1.0;   // bound of one scan's increment, either sign
  double min_log_odds = -1.992;
  double max_log_odds = 3.476;
  double hit_half_width = 0.04; // m: the hit region (the cell holding the hit, and within this of it)

  double increment(std::uint8_t mark) const {
    const double raw = mark == kBeamHit ? hit : mark == kBeamFree ? free : 0.0;
    return std::clamp(raw, -max_increment, max_increment);
  }
  // The cell's log-odds after a scan that marked it so: the bound is applied
  // to the cell itself, where it is updated.
  double apply(double log_odds, std::uint8_t mark) const {
    if (mark == kBeamUnseen) return log_odds;
    return std::clamp(log_odds + increment(mark), min_log_odds, max_log_odds);
  }
};

// Occupied, free or unknown, from a cell's log-odds: a dead band around 0
// (p between 0.45 and 0.55) is unknown.
enum class CellClass : std::uint8_t { kUnknown, kFree, kOccupied };
inline CellClass classify(double log_odds, double band = 0.2) {
  return log_odds > band ? CellClass::kOccupied : log_odds < -band ? CellClass::kFree : CellClass::kUnknown;
}

// The plain dense log-odds grid over a fixed window: the baseline the wavelet
// grid is measured against, and a map for small areas.
class LogOddsGrid {
 public:
  LogOddsGrid(const GridWindow& window, const LogOddsUpdate& update = {});

  void update(const LaserObservation& scan);

  const GridWindow& window() const { return window_; }
  double logOdds(int ix, int iy) const { return log_odds_[static_cast<std::size_t>(iy) * window_.cells_x + ix]; }
  const std::vector<double>& values() const { return log_odds_; }

 private:
  GridWindow window_;
  LogOddsUpdate update_;
  std::vector<double> log_odds_;
  std::vector<std::uint8_t> marks_;
};

}  // namespace avp::car
