#pragma once

#include <span>

namespace avp::car {

// The orthonormal 2-D Haar transform of a square array of side 2^levels
// (row-major, index y * side + x), in place, in the Mallat layout: after
// `levels` steps the approximation is at [0], and the details of level j
// (1 finest) for node (u, v), u, v < side / 2^j, are at
//   x-difference  (u + h, v),  y-difference  (u, v + h),  diagonal  (u + h, v + h),
// h = side / 2^j. For a 2 x 2 block p[y][x]:
//   a = (p00 + p01 + p10 + p11) / 2,  dx = (p00 - p01 + p10 - p11) / 2,
//   dy = (p00 + p01 - p10 - p11) / 2, dd = (p00 - p01 - p10 + p11) / 2,
// so the approximation of a block of side 2^j is its sum / 2^j.
// `scratch` holds at least side * side values.
template <typename T>
void haarForward(std::span<T> data, int levels, std::span<T> scratch);
template <typename T>
void haarInverse(std::span<T> data, int levels, std::span<T> scratch);

// The four children of a node from its approximation and details: child
// (qx, qy) in {0, 1}^2 gets (a + sx dx + sy dy + sx sy dd) / 2 with
// sx = 1 - 2 qx, sy = 1 - 2 qy.
template <typename T>
constexpr T haarChild(T a, T dx, T dy, T dd, int qx, int qy) {
  const T sx = qx ? T(-1) : T(1), sy = qy ? T(-1) : T(1);
  return (a + sx * dx + sy * dy + sx * sy * dd) / T(2);
}

}  // namespace avp::car
