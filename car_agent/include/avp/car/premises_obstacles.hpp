#pragma once

#include <vector>

#include "avp/geometry/polygon.hpp"
#include "avp/premises/premises.hpp"

namespace avp::car {

// What of the map a car must keep out of: the walls, the fixed obstacles, and
// the footpaths (the walkable areas) but for a strip `footpath_edge_m` wide
// along their edges, which the cover of a car parked against a footpath
// reaches over. A footpath is given, whatever its shape, as the squares of a
// `cell_m` grid that lie wholly that far inside it: every point deeper than
// footpath_edge_m + 1.5 cell_m is covered.
std::vector<Polygon> premisesObstacles(const Premises& premises, double footpath_edge_m = 0.7, double cell_m = 0.25);

}  // namespace avp::car
