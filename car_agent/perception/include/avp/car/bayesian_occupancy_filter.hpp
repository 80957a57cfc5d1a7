#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "avp/car/laser_marking.hpp"
#include "avp/geometry/pose2.hpp"

namespace avp::car {

struct BofConfig {
  int cells_x = 80;                 // positions, x
  int cells_y = 80;                 // positions, y
  double resolution = 0.5;          // m per cell
  int slices_x = 11;                // velocity slices in x (odd: one is zero)
  int slices_y = 11;
  double velocity_resolution = 0.4; // m/s per slice
  // 1/s: rate at which objects change velocity. Walkers keep theirs for
  // seconds; 0.3 keeps a pedestrian hidden for 1.5 s in memory (0.5 does
  // not) while a new velocity still emerges in 10 frames. The memory is
  // pinned by Bof.KeepsAHiddenPedestrianInMemory (at 0.2).
  double epsilon = 0.3;
  double decay_rate = 0.02;         // 1/s: occupancy drift toward the prior
  double prior_occupied = 0.1;      // P(occupied) of a cell nothing is known about (and entering the grid)
  // Laser model: an occupied cell on a beam returns it with p_detection; an
  // empty one with p_false_alarm. The hit region is the cell holding the hit
  // and whatever the beam crosses within 2 range_sigma of it.
  double p_detection = 0.9;
  double p_false_alarm = 0.05;
  double range_sigma = 0.05;        // m
  // Worker threads for prediction and the per-element updates (OpenMP). One
  // by default: a car agent shares its cores with the planner, and idle
  // OpenMP workers spin.
  int threads = 1;
};

// The Bayesian Occupancy Filter (docs/design.md, Bayesian Occupancy Filter),
// in the joint formulation: per position the probability of being occupied
// with each velocity, P(O = occ, V = v), and of being empty, summing to one.
//
// Layout: velocity-major — each velocity slice is a contiguous row-major
// image of the positions, so prediction is a shift of whole images.
// Frame: the grid is aligned with the world and its origin is the world
// position of cell (0, 0)'s lower-left corner; velocities are absolute (in
// the world frame). The grid follows the car by whole-cell scrolls.
//
// Speed: masses are floats (half the memory traffic of doubles; the
// double-precision reference agrees to 1e-4, pinned by
// Bof.MatchesTheScalarReferenceOnRandomGridsAndScans). Every per-cell
// correction (the decay, each sensor's likelihood) is the same factor for
// all slices of a cell, so they are multiplied into one pending factor per
// cell and applied to the elements in the next pass that touches them all
// (the prediction's shift, or the first access). A cycle thus makes two
// passes over the elements however many sensors it fuses.
class BayesianOccupancyFilter {
 public:
  explicit BayesianOccupancyFilter(const BofConfig& config, const Vec2& origin = Vec2::Zero());

  const BofConfig& config() const { return config_; }
  const Vec2& origin() const { return origin_; }
  int slices() const { return config_.slices_x * config_.slices_y; }
  int cells() const { return config_.cells_x * config_.cells_y; }
  Vec2 sliceVelocity(int slice) const;
  Vec2 cellCentre(int ix, int iy) const;
  // The cell holding a world point; false when it is outside the grid.
  bool cellOf(const Vec2& world, int& ix, int& iy) const;

  // Constant-velocity prediction over dt seconds: each slice's sub-cell
  // offset advances by v dt and the slice shifts by a whole cell whenever its
  // offset passes half a cell (sharp, no blur); then the velocity-change
  // spreading and the decay toward the prior. Mass leaving the grid is lost;
  // entering cells get the prior.
  void predict(double dt);
  // P(O, V | z) ∝ P(O, V) P(z | O) per position, for the cells the scan
  // informs: cells a beam crosses before its hit are seen through, cells
  // within the hit's half width are seen occupied, the rest learn nothing.
  void updateLaser(const LaserObservation& scan);
  // A likelihood that depends on the position only: the cell's masses are
  // multiplied by l_occ and its empty mass by l_emp, then normalised.
  void weightCell(int ix, int iy, double l_occ, double l_emp);
  // A likelihood that also depends on the velocity: slice s of the cell is
  // multiplied by l_occ[s], the empty mass by l_emp, then normalised.
  void weightCellBySlice(int ix, int iy, std::span<const double> l_occ, double l_emp);
  // Moves the grid by whole cells so that `origin` becomes its origin
  // (rounded to the cell grid); what scrolls in gets the prior.
  void scrollTo(const Vec2& origin);

  double occupancy(int ix, int iy) const { return occupancy_[cellIndex(ix, iy)]; }
  double occupancyAt(const Vec2& world) const;
  // P(V = v | occupied) at a cell, per slice.
  std::vector<double> velocityDistribution(int ix, int iy) const;
  Vec2 velocityMode(int ix, int iy) const;
  double totalOccupiedMass() const;

  // Element access for tests, tools and velocity-bearing observations:
  // P(O = occ, V = slice) of a cell. Writing through `mass` bypasses the
  // per-cell occupancy that the filter keeps: call `massesChanged` after.
  float& mass(int slice, int ix, int iy) {
    settle();
    return occupied_[index(slice, ix, iy)];
  }
  float mass(int slice, int ix, int iy) const {
    settle();
    return occupied_[index(slice, ix, iy)];
  }
  void massesChanged();
  // Sets a cell to a known state: occupied with `p`, all at one slice.
  void setCell(int ix, int iy, double p, int slice);

 private:
  std::size_t cellIndex(int ix, int iy) const { return static_cast<std::size_t>(iy) * config_.cells_x + ix; }
  std::size_t index(int slice, int ix, int iy) const {
    return static_cast<std::size_t>(slice) * cells() + cellIndex(ix, iy);
  }
  // Applies the pending per-cell factors to every element (logically const:
  // the distribution it represents does not change).
  void settle() const;
  // Rows [row0, row1) of a slice shifted by whole cells (dx, dy), with the
  // pending factors applied at the source, into `out`.
  void gatherShifted(int slice, int dx, int dy, int row0, int row1, float* out) const;
  // The prediction's pass: every slice shifted by its step, the velocity
  // changes, the per-cell occupancy; the pending factors are applied on the way.
  void shiftAndSpread(const std::vector<int>& dx, const std::vector<int>& dy, double dt);
  void decayTowardPrior(double dt);
  void recomputeOccupancy();

  BofConfig config_;
  Vec2 origin_;
  mutable std::vector<float> occupied_;  // [slice][y][x]
  // Pending per-cell factor: element = element * scale + add (add only for
  // cells whose mass was ~0 and is reset to a uniform velocity).
  mutable std::vector<float> scale_, add_;
  mutable bool pending_ = false;
  std::vector<float> occupancy_;  // P(occupied) per cell, pending factors included
  std::vector<double> offset_x_;  // per slice, in cells, within (-0.5, 0.5]
  std::vector<double> offset_y_;
  // Work buffers, kept to avoid an allocation per cycle.
  std::vector<float> work_;   // the next elements, swapped in
  std::vector<float> band_;   // per thread: every slice's shifted band of rows
  std::vector<float> zeros_;  // stands in for a missing neighbouring slice
  std::vector<std::uint8_t> seen_;  // BeamMark per cell
};

}  // namespace avp::car
