#pragma once

#include <vector>

#include "avp/geometry/polygon.hpp"
#include "avp/premises/premises.hpp"

namespace avp::car {

// What of the map a car must keep out of: its walls (a box per segment) and
// its fixed obstacles. (Not the footpaths: as obstacles they left a car that
// had strayed onto one stuck at its edge; see the notes of 2026-12-17.)
std::vector<Polygon> premisesObstacles(const Premises& premises);

}  // namespace avp::car
