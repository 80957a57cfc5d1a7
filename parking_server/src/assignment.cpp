#include "avp/parking/assignment.hpp"

#include <algorithm>
#include <limits>

namespace avp::parking {

std::vector<int> optimalAssignment(const std::vector<std::vector<double>>& cost, double forbidden) {
  const int rows = static_cast<int>(cost.size());
  const int cols = rows > 0 ? static_cast<int>(cost[0].size()) : 0;
  std::vector<int> result(static_cast<std::size_t>(rows), -1);
  if (rows == 0 || cols == 0) return result;
  // A square problem of side n = rows + cols: each row may also take a
  // "leave unassigned" column, each column a "leave unassigned" row, at the
  // forbidden cost; forbidden pairs cost more than leaving both out.
  const int n = rows + cols;
  const double unassigned = forbidden;
  const double never = 2.0 * forbidden + 1.0;
  auto at = [&](int i, int j) -> double {
    if (i < rows && j < cols) return cost[i][j] >= forbidden ? never : cost[i][j];
    if (i < rows || j < cols) return unassigned;  // a real row left out, or a real column left out
    return 0.0;                                   // dummy to dummy
  };
  // Jonker-Volgenant style potentials (1-based, e-maxx formulation).
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(n + 1, 0.0);
  std::vector<int> p(n + 1, 0), way(n + 1, 0);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(n + 1, kInf);
    std::vector<char> used(n + 1, 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = kInf;
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double c = at(i0 - 1, j - 1) - u[i0] - v[j];
        if (c < minv[j]) {
          minv[j] = c;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= n; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  for (int j = 1; j <= n; ++j) {
    const int i = p[j] - 1;
    if (i < rows && j - 1 < cols && cost[i][j - 1] < forbidden) result[i] = j - 1;
  }
  return result;
}

}  // namespace avp::parking
