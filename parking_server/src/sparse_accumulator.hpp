#pragma once

#include <cstdint>
#include <vector>

namespace avp::parking {

// A dense accumulator of mass per key, reused across calls: touching a few
// hundred of its slots and clearing only those is far cheaper than a map per
// step (the filter's goal x state pairs, the prediction's states). The user
// reads `mass[key]` for each touched key and sets it back to 0.
struct SparseAccumulator {
  std::vector<double> mass;
  std::vector<std::uint32_t> touched;
  void reset(std::size_t size) {
    if (mass.size() < size) mass.assign(size, 0.0);
    touched.clear();
  }
  void add(std::uint32_t key, double p) {
    if (mass[key] == 0.0) touched.push_back(key);
    mass[key] += p;
  }
};

}  // namespace avp::parking
