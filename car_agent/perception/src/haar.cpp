#include "avp/car/haar.hpp"

#include <algorithm>
#include <cassert>

namespace avp::car {

template <typename T>
void haarForward(std::span<T> data, int levels, std::span<T> scratch) {
  const int side = 1 << levels;
  assert(data.size() >= static_cast<std::size_t>(side) * side && scratch.size() >= data.size());
  for (int j = 1; j <= levels; ++j) {
    const int half = side >> j;  // the approximation being split has side 2 * half
    for (int v = 0; v < half; ++v) {
      const T* r0 = data.data() + static_cast<std::size_t>(2 * v) * side;
      const T* r1 = r0 + side;
      T* a = scratch.data() + static_cast<std::size_t>(v) * side;
      T* dy = scratch.data() + static_cast<std::size_t>(v + half) * side;
      for (int u = 0; u < half; ++u) {
        const T p00 = r0[2 * u], p01 = r0[2 * u + 1], p10 = r1[2 * u], p11 = r1[2 * u + 1];
        a[u] = (p00 + p01 + p10 + p11) / T(2);
        a[u + half] = (p00 - p01 + p10 - p11) / T(2);
        dy[u] = (p00 + p01 - p10 - p11) / T(2);
        dy[u + half] = (p00 - p01 - p10 + p11) / T(2);
      }
    }
    for (int y = 0; y < 2 * half; ++y) {
      std::copy_n(scratch.data() + static_cast<std::size_t>(y) * side, 2 * half,
                  data.data() + static_cast<std::size_t>(y) * side);
    }
  }
}

template <typename T>
void haarInverse(std::span<T> data, int levels, std::span<T> scratch) {
  const int side = 1 << levels;
  assert(data.size() >= static_cast<std::size_t>(side) * side && scratch.size() >= data.size());
  for (int j = levels; j >= 1; --j) {
    const int half = side >> j;
    for (int v = 0; v < half; ++v) {
      const T* a = data.data() + static_cast<std::size_t>(v) * side;
      const T* dy = data.data() + static_cast<std::size_t>(v + half) * side;
      T* r0 = scratch.data() + static_cast<std::size_t>(2 * v) * side;
      T* r1 = r0 + side;
      for (int u = 0; u < half; ++u) {
        const T s = a[u], dx = a[u + half], ey = dy[u], dd = dy[u + half];
        r0[2 * u] = (s + dx + ey + dd) / T(2);
        r0[2 * u + 1] = (s - dx + ey - dd) / T(2);
        r1[2 * u] = (s + dx - ey - dd) / T(2);
        r1[2 * u + 1] = (s - dx - ey + dd) / T(2);
      }
    }
    for (int y = 0; y < 2 * half; ++y) {
      std::copy_n(scratch.data() + static_cast<std::size_t>(y) * side, 2 * half,
                  data.data() + static_cast<std::size_t>(y) * side);
    }
  }
}

template void haarForward<float>(std::span<float>, int, std::span<float>);
template void haarForward<double>(std::span<double>, int, std::span<double>);
template void haarInverse<float>(std::span<float>, int, std::span<float>);
template void haarInverse<double>(std::span<double>, int, std::span<double>);

}  // namespace avp::car
