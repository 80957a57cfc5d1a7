#include "avp/car/log_odds_grid.hpp"

namespace avp::car {

LogOddsGrid::LogOddsGrid(const GridWindow& window, const LogOddsUpdate& update)
    : window_(window), update_(update), log_odds_(static_cast<std::size_t>(window.cells_x) * window.cells_y, 0.0) {}

void LogOddsGrid::update(const LaserObservation& scan) {
  markLaserBeams(scan, window_, update_.hit_half_width, marks_);
  for (std::size_t c = 0; c < log_odds_.size(); ++c) log_odds_[c] = update_.apply(log_odds_[c], marks_[c]);
}

}  // namespace avp::car
