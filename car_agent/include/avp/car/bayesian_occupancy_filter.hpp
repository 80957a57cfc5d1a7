#pragma once

#include <vector>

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
  // seconds; 0.3 keeps a pedestrian hidden for 1.5 s in memory (0.5 did not:
  // see the occlusion test) while a new velocity still emerges in 10 frames.
  double epsilon = 0.3;
  double decay_rate = 0.02;         // 1/s: occupancy drift toward the prior
  double prior_occupied = 0.1;      // P(occupied) of a cell nothing is known about (and entering the grid)
  // Laser model: an occupied cell on a beam returns it with p_detection; an
  // empty one with p_false_alarm. Range noise widens the hit region.
  double p_detection = 0.9;
  double p_false_alarm = 0.05;
  double range_sigma = 0.05;        // m
};

// What a laser scan says, in the world frame.
struct LaserObservation {
  Pose2 sensor;                     // world pose of the scanner
  double angle_min = 0.0;           // rad, in the sensor frame
  double angle_increment = 0.0;
  double range_max = 30.0;
  std::vector<float> ranges;        // >= range_max: nothing seen on that beam
};

// The Bayesian Occupancy Filter of DESIGN.md section 5.1, in the joint
// formulation: per position the probability of being occupied with each
// velocity, P(O = occ, V = v), and of being empty, summing to one.
//
// Layout: velocity-major — each velocity slice is a contiguous row-major
// image of the positions, so prediction is a shift of whole images.
// Frame: the grid is aligned with the world and its origin is the world
// position of cell (0, 0)'s lower-left corner; velocities are absolute (in
// the world frame). The grid follows the car by whole-cell scrolls.
class BayesianOccupancyFilter {
 public:
  explicit BayesianOccupancyFilter(const BofConfig& config, const Vec2& origin = Vec2::Zero());

  const BofConfig& config() const { return config_; }
  const Vec2& origin() const { return origin_; }
  int slices() const { return config_.slices_x * config_.slices_y; }
  int cells() const { return config_.cells_x * config_.cells_y; }
  Vec2 sliceVelocity(int slice) const;
  Vec2 cellCentre(int ix, int iy) const;

  // Constant-velocity prediction over dt seconds: each slice's sub-cell
  // offset advances by v dt and the slice shifts by a whole cell whenever its
  // offset passes half a cell (sharp, no blur); then the velocity-change
  // spreading and the decay toward the prior. Mass leaving the grid is lost;
  // entering cells get the prior.
  void predict(double dt);
  // P(O, V | z) ∝ P(O, V) P(z | O) per position, for the cells the scan
  // informs (before a hit: seen through; at a hit: seen; elsewhere nothing).
  void updateLaser(const LaserObservation& scan);
  // Moves the grid by whole cells so that `origin` becomes its origin
  // (rounded to the cell grid); what scrolls in gets the prior.
  void scrollTo(const Vec2& origin);

  double occupancy(int ix, int iy) const;
  double occupancyAt(const Vec2& world) const;
  // P(V = v | occupied) at a cell, per slice.
  std::vector<double> velocityDistribution(int ix, int iy) const;
  Vec2 velocityMode(int ix, int iy) const;
  double totalOccupiedMass() const;

  // Direct access for tests and tools: P(O = occ, V = slice) of a cell.
  double& mass(int slice, int ix, int iy) { return occupied_[index(slice, ix, iy)]; }
  double mass(int slice, int ix, int iy) const { return occupied_[index(slice, ix, iy)]; }
  // Sets a cell to a known state: occupied with `p`, all at one slice.
  void setCell(int ix, int iy, double p, int slice);

 private:
  std::size_t index(int slice, int ix, int iy) const {
    return (static_cast<std::size_t>(slice) * config_.cells_y + iy) * config_.cells_x + ix;
  }
  void shiftSlice(int slice, int dx, int dy);
  void spreadVelocities(double dt);
  void decayTowardPrior(double dt);
  // sums_[cell] = P(occupied) of each cell, summed slice by slice (contiguous).
  void occupancySums();
  // Every slice of cell c: mass * scale[c] + add[c].
  void scaleCells(const std::vector<double>& scale, const std::vector<double>& add);

  BofConfig config_;
  Vec2 origin_;
  std::vector<double> occupied_;  // [slice][y][x]
  std::vector<double> offset_x_;  // per slice, in cells, within (-0.5, 0.5]
  std::vector<double> offset_y_;
  // Work buffers, kept to avoid an allocation per cycle.
  std::vector<double> scratch_, spread_, sums_, scale_, add_;
};

}  // namespace avp::car
