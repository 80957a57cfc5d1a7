#pragma once

#include <vector>

namespace avp::parking {

// The optimal assignment of rows to columns of a cost matrix (Hungarian
// method, O(n^3)): the one with the least total cost, each row to at most
// one column and each column to at most one row. Pairs whose cost is at or
// above `forbidden` are never made (a gate); rows and columns may be left
// unassigned. result[row] = column, or -1.
std::vector<int> optimalAssignment(const std::vector<std::vector<double>>& cost, double forbidden);

}  // namespace avp::parking
