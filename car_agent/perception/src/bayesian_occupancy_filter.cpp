#include "avp/car/bayesian_occupancy_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace avp::car {

namespace {

// The element loops, compiled for AVX2 as well as the baseline and picked at
// load time: the binaries stay portable and use the wide units where there.
// Not in a sanitizer build: the choice is made by an instrumented resolver
// during relocation, before the sanitizer's runtime is up.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_THREAD__) && \
    !defined(__SANITIZE_ADDRESS__)
#define AVP_VECTOR_CLONES [[gnu::target_clones("avx2", "default")]]
#else
#define AVP_VECTOR_CLONES
#endif

AVP_VECTOR_CLONES void scaleInto(float* __restrict out, const float* __restrict in, const float* __restrict scale,
                                 const float* __restrict add, int count) {
  for (int i = 0; i < count; ++i) out[i] = in[i] * scale[i] + add[i];
}

AVP_VECTOR_CLONES void scaleInPlace(float* __restrict x, const float* __restrict scale, const float* __restrict add,
                                    int count) {
  for (int i = 0; i < count; ++i) x[i] = x[i] * scale[i] + add[i];
}

// One slice of the velocity-change step over a range of cells: what stays
// plus a quarter share from each neighbouring slice (a missing neighbour is
// a zero image, its share stays), and the cell's occupancy accumulated.
AVP_VECTOR_CLONES void spreadInto(float* __restrict out, const float* __restrict in, const float* __restrict left,
                                  const float* __restrict right, const float* __restrict down,
                                  const float* __restrict up, float* __restrict occupancy, float stay, float quarter,
                                  int count) {
  for (int i = 0; i < count; ++i) {
    out[i] = stay * in[i] + quarter * ((left[i] + right[i]) + (down[i] + up[i]));
    occupancy[i] += in[i];
  }
}

}  // namespace

namespace {

const BofConfig& checked(const BofConfig& c) {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("occupancy filter: " + what); };
  if (c.cells_x < 1 || c.cells_y < 1 || static_cast<long>(c.cells_x) * c.cells_y > 16'000'000) {
    fail(fmt::format("{} x {} cells: each side must be at least 1 and the grid at most 16 M cells", c.cells_x, c.cells_y));
  }
  if (c.slices_x < 1 || c.slices_y < 1 || c.slices_x % 2 == 0 || c.slices_y % 2 == 0) {
    fail(fmt::format("{} x {} velocity slices: counts must be odd, so that zero has a slice", c.slices_x, c.slices_y));
  }
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  const auto probability = [](double v) { return v >= 0.0 && v <= 1.0; };
  if (!positive(c.resolution) || !positive(c.velocity_resolution)) fail("resolutions must be positive and finite");
  if (!(c.epsilon >= 0.0) || !(c.decay_rate >= 0.0) || !std::isfinite(c.epsilon) || !std::isfinite(c.decay_rate)) {
    fail("epsilon and the decay rate must be finite and >= 0");
  }
  if (!probability(c.prior_occupied) || !probability(c.p_detection) || !probability(c.p_false_alarm)) {
    fail("the prior and the laser's probabilities must be within [0, 1]");
  }
  if (!(c.range_sigma >= 0.0) || !std::isfinite(c.range_sigma)) fail("the range sigma must be finite and >= 0");
  if (c.threads < 1) fail("threads must be at least 1");
  return c;
}

}  // namespace

BayesianOccupancyFilter::BayesianOccupancyFilter(const BofConfig& config, const Vec2& origin)
    : config_(checked(config)), origin_(origin) {
  const auto n = static_cast<std::size_t>(cells());
  occupied_.assign(static_cast<std::size_t>(slices()) * n, static_cast<float>(config_.prior_occupied / slices()));
  work_.resize(occupied_.size());
  occupancy_.assign(n, static_cast<float>(config_.prior_occupied));
  scale_.assign(n, 1.0f);
  add_.assign(n, 0.0f);
  offset_x_.assign(slices(), 0.0);
  offset_y_.assign(slices(), 0.0);
}

Vec2 BayesianOccupancyFilter::sliceVelocity(int slice) const {
  const int kx = slice % config_.slices_x - config_.slices_x / 2;
  const int ky = slice / config_.slices_x - config_.slices_y / 2;
  return {kx * config_.velocity_resolution, ky * config_.velocity_resolution};
}

Vec2 BayesianOccupancyFilter::cellCentre(int ix, int iy) const {
  return origin_ + config_.resolution * Vec2(ix + 0.5, iy + 0.5);
}

bool BayesianOccupancyFilter::cellOf(const Vec2& world, int& ix, int& iy) const {
  const double fx = std::floor((world.x() - origin_.x()) / config_.resolution);
  const double fy = std::floor((world.y() - origin_.y()) / config_.resolution);
  if (!(fx >= 0 && fy >= 0 && fx < config_.cells_x && fy < config_.cells_y)) return false;  // NaN too
  ix = static_cast<int>(fx);
  iy = static_cast<int>(fy);
  return true;
}

void BayesianOccupancyFilter::setCell(int ix, int iy, double p, int slice) {
  settle();
  for (int s = 0; s < slices(); ++s) occupied_[index(s, ix, iy)] = s == slice ? static_cast<float>(p) : 0.0f;
  occupancy_[cellIndex(ix, iy)] = static_cast<float>(p);
}

void BayesianOccupancyFilter::settle() const {
  if (!pending_) return;
  const int n = cells(), ns = slices();
#pragma omp parallel for num_threads(config_.threads) if (config_.threads > 1) schedule(static)
  for (int s = 0; s < ns; ++s) scaleInPlace(occupied_.data() + static_cast<std::size_t>(s) * n, scale_.data(), add_.data(), n);
  pending_ = false;
}

void BayesianOccupancyFilter::massesChanged() { recomputeOccupancy(); }

void BayesianOccupancyFilter::recomputeOccupancy() {
  settle();
  const int n = cells();
  std::fill(occupancy_.begin(), occupancy_.end(), 0.0f);
  for (int s = 0; s < slices(); ++s) {
    const float* image = occupied_.data() + static_cast<std::size_t>(s) * n;
    for (int c = 0; c < n; ++c) occupancy_[c] += image[c];
  }
}

void BayesianOccupancyFilter::gatherShifted(int slice, int dx, int dy, int row0, int row1, float* out) const {
  const int nx = config_.cells_x, ny = config_.cells_y, n = cells();
  const float entry = static_cast<float>(config_.prior_occupied / slices());
  const float* from = occupied_.data() + static_cast<std::size_t>(slice) * n;
  // Target cell t (row-major, counted from row0) takes source t - shift. One
  // contiguous run over the rows whose source rows exist; then the columns
  // whose source wrapped into the neighbouring row, and the rows without a
  // source, get the entry prior.
  const long begin = static_cast<long>(row0) * nx, count = static_cast<long>(row1 - row0) * nx;
  const int y0 = std::clamp(dy, row0, row1), y1 = std::clamp(ny + dy, row0, row1);
  const long shift = static_cast<long>(dy) * nx + dx;
  const long t0 = std::max(static_cast<long>(y0) * nx, shift), t1 = std::min(static_cast<long>(y1) * nx, n + shift);
  if (t1 <= t0 || std::abs(dx) >= nx) {
    std::fill(out, out + count, entry);
    return;
  }
  std::fill(out, out + (t0 - begin), entry);
  std::fill(out + (t1 - begin), out + count, entry);
  const long source = t0 - shift;
  if (pending_) {
    scaleInto(out + (t0 - begin), from + source, scale_.data() + source, add_.data() + source, static_cast<int>(t1 - t0));
  } else {
    std::copy(from + source, from + source + (t1 - t0), out + (t0 - begin));
  }
  const int x0 = std::clamp(dx, 0, nx), x1 = std::clamp(nx + dx, 0, nx);  // columns with a source
  for (int y = y0; y < y1; ++y) {
    float* row = out + (static_cast<long>(y) * nx - begin);
    std::fill(row, row + x0, entry);
    std::fill(row + x1, row + nx, entry);
  }
}

void BayesianOccupancyFilter::shiftAndSpread(const std::vector<int>& dx, const std::vector<int>& dy, double dt) {
  // A share epsilon dt of each slice's mass goes equally to its (up to four)
  // neighbouring slices; mass that would leave the velocity grid stays.
  const float share = static_cast<float>(std::clamp(config_.epsilon * dt, 0.0, 1.0));
  const int nx = config_.cells_x, ny = config_.cells_y, sx = config_.slices_x, sy = config_.slices_y;
  const int n = cells(), ns = slices();
  // Bands of whole rows, each through every slice: the shifted band of every
  // slice is gathered into a buffer that stays in cache, and spread from
  // there into the output. One pass over memory, and no two threads write
  // one cell.
  const int rows = std::clamp(2048 / nx, 1, ny);
  const int bands = (ny + rows - 1) / rows;
  const int threads = std::max(1, config_.threads);
  const auto band_cells = static_cast<std::size_t>(rows) * nx;
  if (band_.size() < static_cast<std::size_t>(threads) * ns * band_cells) {
    band_.resize(static_cast<std::size_t>(threads) * ns * band_cells);
  }
  if (zeros_.size() < band_cells) zeros_.assign(band_cells, 0.0f);
  std::fill(occupancy_.begin(), occupancy_.end(), 0.0f);
#pragma omp parallel for num_threads(threads) if (threads > 1) schedule(static)
  for (int band = 0; band < bands; ++band) {
#ifdef _OPENMP
    const int me = omp_get_thread_num();
#else
    const int me = 0;
#endif
    float* gathered = band_.data() + static_cast<std::size_t>(me) * ns * band_cells;
    const int row0 = band * rows, row1 = std::min(ny, row0 + rows);
    const int count = (row1 - row0) * nx;
    const std::size_t c0 = static_cast<std::size_t>(row0) * nx;
    for (int s = 0; s < ns; ++s) gatherShifted(s, dx[s], dy[s], row0, row1, gathered + s * band_cells);
    for (int s = 0; s < ns; ++s) {
      const int kx = s % sx, ky = s / sx;
      auto image = [&](int nkx, int nky) -> const float* {
        if (nkx < 0 || nkx >= sx || nky < 0 || nky >= sy) return nullptr;
        return gathered + static_cast<std::size_t>(nky * sx + nkx) * band_cells;
      };
      const float* nb[4] = {image(kx - 1, ky), image(kx + 1, ky), image(kx, ky - 1), image(kx, ky + 1)};
      int missing = 0;
      for (const float*& p : nb) {
        if (p == nullptr) {
          p = zeros_.data();
          ++missing;
        }
      }
      const float stay = 1.0f - share + 0.25f * share * static_cast<float>(missing);
      spreadInto(work_.data() + static_cast<std::size_t>(s) * n + c0, gathered + s * band_cells, nb[0], nb[1], nb[2],
                 nb[3], occupancy_.data() + c0, stay, 0.25f * share, count);
    }
  }
  occupied_.swap(work_);
  pending_ = false;
}

void BayesianOccupancyFilter::decayTowardPrior(double dt) {
  const float k = static_cast<float>(1.0 - std::exp(-config_.decay_rate * dt));
  const float prior = static_cast<float>(config_.prior_occupied);
  const float ns = static_cast<float>(slices());
  // Also caps each cell at 1: several slices may bring mass into one cell,
  // and a cell cannot be more than surely occupied.
  for (int c = 0; c < cells(); ++c) {
    const float p = occupancy_[c];
    const float target = std::min(1.0f, p + k * (prior - p));
    if (p > 1e-12f) {
      scale_[c] = target / p;
      add_[c] = 0.0f;
    } else {
      scale_[c] = 0.0f;
      add_[c] = target / ns;
    }
    occupancy_[c] = target;
  }
  pending_ = true;
}

void BayesianOccupancyFilter::predict(double dt) {
  std::vector<int> dx(slices()), dy(slices());
  for (int s = 0; s < slices(); ++s) {
    const Vec2 v = sliceVelocity(s);
    offset_x_[s] += v.x() * dt / config_.resolution;
    offset_y_[s] += v.y() * dt / config_.resolution;
    // Whole cells once the offset passes half a cell.
    dx[s] = static_cast<int>(std::round(offset_x_[s]));
    dy[s] = static_cast<int>(std::round(offset_y_[s]));
    offset_x_[s] -= dx[s];
    offset_y_[s] -= dy[s];
  }
  shiftAndSpread(dx, dy, dt);
  decayTowardPrior(dt);
}

void BayesianOccupancyFilter::weightCell(int ix, int iy, double l_occ, double l_emp) {
  const std::size_t c = cellIndex(ix, iy);
  const double p = occupancy_[c];
  const double norm = l_occ * p + l_emp * std::max(0.0, 1.0 - p);
  if (!(norm > 0.0)) return;  // a likelihood that rules out everything says nothing usable
  if (!pending_) {
    std::fill(scale_.begin(), scale_.end(), 1.0f);
    std::fill(add_.begin(), add_.end(), 0.0f);
    pending_ = true;
  }
  const auto factor = static_cast<float>(l_occ / norm);
  scale_[c] *= factor;
  add_[c] *= factor;
  occupancy_[c] = static_cast<float>(p * l_occ / norm);
}

void BayesianOccupancyFilter::weightCellBySlice(int ix, int iy, std::span<const double> l_occ, double l_emp) {
  settle();
  double occupied = 0.0, weighted = 0.0;
  for (int s = 0; s < slices(); ++s) {
    const double m = occupied_[index(s, ix, iy)];
    occupied += m;
    weighted += m * l_occ[s];
  }
  const double norm = weighted + std::max(0.0, 1.0 - occupied) * l_emp;
  if (!(norm > 0.0)) return;
  double total = 0.0;
  for (int s = 0; s < slices(); ++s) {
    float& m = occupied_[index(s, ix, iy)];
    m = static_cast<float>(m * l_occ[s] / norm);
    total += m;
  }
  occupancy_[cellIndex(ix, iy)] = static_cast<float>(total);
}

void BayesianOccupancyFilter::updateLaser(const LaserObservation& scan) {
  markLaserBeams(scan, {origin_, config_.resolution, config_.cells_x, config_.cells_y}, 2.0 * config_.range_sigma,
                 seen_);
  const double occ_hit = config_.p_detection, emp_hit = config_.p_false_alarm;
  const double occ_free = 1.0 - config_.p_detection, emp_free = 1.0 - config_.p_false_alarm;
  for (int iy = 0; iy < config_.cells_y; ++iy) {
    for (int ix = 0; ix < config_.cells_x; ++ix) {
      const std::uint8_t s = seen_[cellIndex(ix, iy)];
      if (s == kBeamHit) weightCell(ix, iy, occ_hit, emp_hit);
      if (s == kBeamFree) weightCell(ix, iy, occ_free, emp_free);
    }
  }
}

void BayesianOccupancyFilter::scrollTo(const Vec2& origin) {
  const int dx = static_cast<int>(std::round((origin.x() - origin_.x()) / config_.resolution));
  const int dy = static_cast<int>(std::round((origin.y() - origin_.y()) / config_.resolution));
  if (dx == 0 && dy == 0) return;
  // The world stands still while the grid moves: contents shift the other way.
  for (int s = 0; s < slices(); ++s) {
    gatherShifted(s, -dx, -dy, 0, config_.cells_y, work_.data() + static_cast<std::size_t>(s) * cells());
  }
  occupied_.swap(work_);
  pending_ = false;
  origin_ += config_.resolution * Vec2(dx, dy);
  recomputeOccupancy();
}

double BayesianOccupancyFilter::occupancyAt(const Vec2& world) const {
  int ix = 0, iy = 0;
  if (!cellOf(world, ix, iy)) return config_.prior_occupied;
  return occupancy(ix, iy);
}

std::vector<double> BayesianOccupancyFilter::velocityDistribution(int ix, int iy) const {
  std::vector<double> out(slices());
  double total = 0.0;
  for (int s = 0; s < slices(); ++s) total += out[s] = mass(s, ix, iy);
  if (total > 0.0) {
    for (double& v : out) v /= total;
  }
  return out;
}

Vec2 BayesianOccupancyFilter::velocityMode(int ix, int iy) const {
  const auto d = velocityDistribution(ix, iy);
  return sliceVelocity(static_cast<int>(std::max_element(d.begin(), d.end()) - d.begin()));
}

double BayesianOccupancyFilter::totalOccupiedMass() const {
  settle();
  double total = 0.0;
  for (float m : occupied_) total += m;
  return total;
}

}  // namespace avp::car
