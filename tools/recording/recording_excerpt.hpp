#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "avp/geometry/pose2.hpp"
#include "proto/recording.pb.h"

namespace avp::sim {

// Which part of a recording (avp_world --record) to print.
struct ExcerptFilter {
  double from_s = -std::numeric_limits<double>::infinity();  // simulated time
  double to_s = std::numeric_limits<double>::infinity();
  // Around an object of the ground truth (where it was last recorded), or
  // a fixed point; neither: everything.
  std::optional<std::string> near_id;
  std::optional<Vec2> near_point;
  double radius_m = 6.0;
  bool detections = true;  // the infrastructure sensors' detections too
};

// The CSV rows' header: t,kind,source,id,class,x,y,heading,vx,vy.
std::string excerptHeader();

// The frames within the filter as CSV rows, in their order: each ground-
// truth object (kind "truth"), each detection ("detection", source = the
// sensor) and each collision ("collision", source = the car, id = what it
// hit) within radius_m of the reference, and the reference object itself.
// Laser scans are left out. Frames before the reference object is first
// recorded have no reference: nothing of them is printed.
std::vector<std::string> excerpt(const std::vector<proto::RecordFrame>& frames, const ExcerptFilter& filter);

}  // namespace avp::sim
