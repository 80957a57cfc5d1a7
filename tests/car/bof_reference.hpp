#pragma once

// A deliberately plain reference of the BOF cycle: one element at a time,
// gathering from antecedents (where the filter scatters whole images), in
// double precision, indexed (x, y, vx, vy). Tests hold the filter to it.

#include <vector>

#include "avp/car/bayesian_occupancy_filter.hpp"

namespace avp::car::test {

class ReferenceBof {
 public:
  explicit ReferenceBof(const BayesianOccupancyFilter& start);

  void predict(double dt);
  void updateLaser(const LaserObservation& scan);
  double mass(int x, int y, int kx, int ky) const { return m_[at(x, y, kx, ky)]; }

 private:
  std::size_t at(int x, int y, int kx, int ky) const {
    return ((static_cast<std::size_t>(x) * c_.cells_y + y) * c_.slices_x + kx) * c_.slices_y + ky;
  }

  BofConfig c_;
  Vec2 origin_;
  std::vector<double> m_;                 // [x][y][kx][ky]: a different layout on purpose
  std::vector<double> off_x_, off_y_;     // [kx][ky]
};

}  // namespace avp::car::test
