#pragma once

#include "avp/car/bayesian_occupancy_filter.hpp"

namespace avp::car::test {

// The slice whose velocity is exactly `v`, or -1.
inline int sliceOf(const BayesianOccupancyFilter& bof, const Vec2& v) {
  for (int s = 0; s < bof.slices(); ++s) {
    if ((bof.sliceVelocity(s) - v).norm() < 1e-9) return s;
  }
  return -1;
}

}  // namespace avp::car::test
