#pragma once

#include <cstdint>
#include <vector>

#include "avp/geometry/pose2.hpp"

namespace avp::car {

// What a laser scan says, in the world frame.
struct LaserObservation {
  Pose2 sensor;                     // world pose of the scanner
  double angle_min = 0.0;           // rad, in the sensor frame
  double angle_increment = 0.0;
  double range_max = 30.0;
  std::vector<float> ranges;        // >= range_max: nothing seen on that beam
};

// A world-aligned grid of square cells: `origin` is the world position of
// cell (0, 0)'s lower-left corner; cells are row-major.
struct GridWindow {
  Vec2 origin;
  double resolution;
  int cells_x;
  int cells_y;
};

enum BeamMark : std::uint8_t { kBeamUnseen = 0, kBeamFree = 1, kBeamHit = 2 };

// Per cell of `grid`, what the scan says of it, with the cells found exactly
// (every cell a beam crosses, however briefly): kBeamHit where a beam's
// stretch in the cell reaches its hit region (the hit, less
// `hit_half_width`, and up to the hit plus it), else kBeamFree where a beam
// crosses it before, else kBeamUnseen (behind the hits, outside the field of
// view). A max-range reading crosses free cells only. NaN and non-positive
// ranges say nothing.
void markLaserBeams(const LaserObservation& scan, const GridWindow& grid, double hit_half_width,
                    std::vector<std::uint8_t>& marks);

}  // namespace avp::car
