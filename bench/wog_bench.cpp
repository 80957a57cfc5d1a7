// wog_bench --json: the wavelet occupancy grid of a car park, built from a
// simulated drive, against the plain log-odds grid built from the same scans.
//   grid_cells          fine cells of the plain grid over the area the map holds (its tiles)
//   wog_coefficients    coefficients the wavelet grid stores (approximations and details)
//   wog_bytes           bytes it holds (tiles, keys, coefficient arrays)
//   size_reduction      1 - wog_coefficients / grid_cells
//   class_agreement     share of the plain grid's cells whose class (occupied / free / unknown) the
//                       wavelet grid's reconstruction gives too
//   occupied_f1         F1 of the occupied class against the plain grid
//   update_us_per_scan  median cost of one scan's update of the wavelet grid (grid_update_us_per_scan:
//                       the plain grid's, over the whole premises)
// The drive: along the lane graph from node to node (routes of the parking
// server's planner), 0.2 m per scan (2 m/s at 10 Hz), a 361-beam, 270 degree,
// 30 m laser with 2 cm range noise, among the premises' walls and obstacles
// and parked cars.
#include <algorithm>
#include <chrono>

#include <fmt/format.h>

#include "percentile.hpp"
#include "avp/car/wavelet_occupancy_grid.hpp"
#include "avp/parking/route_planner.hpp"
#include "avp/premises/premises_loader.hpp"
#include "avp/sim/world.hpp"
#include "avp/util/command_line.hpp"
#include "avp/util/expected.hpp"
#include "avp/util/logging.hpp"

namespace avp::car {
namespace {

// Vehicle poses every `step` m along routes from node to node of the lane
// graph (each next node the farthest reachable one not yet visited), until
// `count` poses.
std::vector<Pose2> drive(const Premises& premises, int count, double step) {
  const parking::RoutePlanner planner(premises.lane_graph);
  const auto& nodes = premises.lane_graph.nodes();
  std::vector<bool> visited(nodes.size(), false);
  std::vector<Pose2> poses;
  std::size_t at = 0;
  visited[at] = true;
  double carried = 0.0;  // distance since the last pose, across waypoints
  while (static_cast<int>(poses.size()) < count) {
    std::optional<parking::Route> best;
    double best_distance = -1.0;
    for (std::size_t n = 0; n < nodes.size(); ++n) {
      if (visited[n] || n == at || premises.lane_graph.outgoing(n).empty()) continue;  // no dead ends
      const double d = (nodes[n].position - nodes[at].position).norm();
      if (d <= best_distance) continue;
      auto route = planner.plan(at, n);
      if (route && route->nodes.size() > 1) {
        best = *route;
        best_distance = d;
      }
    }
    if (!best) {
      if (std::count(visited.begin(), visited.end(), true) <= 1) break;  // nowhere to go from here
      std::fill(visited.begin(), visited.end(), false);  // every node seen: start over
      visited[at] = true;
      continue;
    }
    const auto waypoints = planner.itinerary(*best, 4.0, 0.5);
    for (std::size_t i = 1; i < waypoints.size() && static_cast<int>(poses.size()) < count; ++i) {
      const Pose2& a = waypoints[i - 1].pose;
      const Pose2& b = waypoints[i].pose;
      const double length = (b.translation() - a.translation()).norm();
      double s = step - carried;
      for (; s <= length && static_cast<int>(poses.size()) < count; s += step) {
        const Vec2 p = a.translation() + (s / length) * (b.translation() - a.translation());
        poses.emplace_back(p.x(), p.y(), b.heading());
      }
      carried = length - (s - step);
    }
    at = best->nodes.back();
    visited[at] = true;
  }
  return poses;
}

int run(int argc, char** argv) {
  CommandLine cli("wog_bench", "The wavelet occupancy grid of a car park against the plain grid, from one drive.");
  cli.addFlag("json", "print one JSON object");
  cli.addOption("map", "FILE", "premises", AVP_DEFAULT_MAP);
  cli.addOption("scans", "N", "laser scans along the drive", "600");
  cli.addOption("threshold", "T", "detail threshold of the wavelet grid", "0.05");
  cli.addOption("scales", "N", "scales (tile side 2^(N-1) cells)", "7");
  cli.addOption("seed", "S", "seed of the parked cars and the range noise", "1");
  if (const auto exit_code = cli.parseForMain(argc, argv)) return *exit_code;
  (void)setupLogging("wog_bench", "error");
  auto premises = loadPremisesFile(*cli.value("map"));
  if (!premises) {
    fmt::print(stderr, "{}\n", premises.error().format());
    return 2;
  }
  long long scans = 0, scales = 0, seed = 0;
  double threshold = 0.0;
  try {
    scans = valueOrThrow(cli.integer("scans"));
    scales = valueOrThrow(cli.integer("scales"));
    seed = valueOrThrow(cli.integer("seed"));
    threshold = valueOrThrow(cli.number("threshold"));
  } catch (const std::exception& e) {
    fmt::print(stderr, "wog_bench: {}\n", e.what());
    return 64;
  }
  if (scans < 1 || scales < 1 || scales > 9 || !(threshold >= 0.0)) {
    fmt::print(stderr, "wog_bench: --scans must be >= 1, --scales 1 to 9, --threshold >= 0\n");
    return 64;
  }

  sim::WorldConfig world_config;
  world_config.seed = static_cast<std::uint64_t>(seed);
  world_config.pedestrians.count = 0;
  world_config.infrastructure_sensors = false;
  const sim::World world(*premises, world_config);  // the premises with parked cars
  const sim::LaserScanner laser(world_config.laser);
  std::mt19937_64 rng(static_cast<std::uint64_t>(seed));

  WogConfig config;
  config.threshold = threshold;
  config.scales = static_cast<int>(scales);
  WaveletOccupancyGrid wog(config);
  // The plain grid over the premises (and a tile around), on the tile grid.
  const double tile = wog.tileSize();
  const Vec2 lo = premises->bounds.min() - Vec2(tile, tile), hi = premises->bounds.max() + Vec2(tile, tile);
  const Vec2 origin(std::floor(lo.x() / tile) * tile, std::floor(lo.y() / tile) * tile);
  const GridWindow window{origin, config.resolution,
                          static_cast<int>(std::ceil((hi.x() - origin.x()) / tile)) * wog.tileSide(),
                          static_cast<int>(std::ceil((hi.y() - origin.y()) / tile)) * wog.tileSide()};
  LogOddsGrid grid(window, config.update);

  std::vector<double> wog_us, grid_us;
  for (const Pose2& pose : drive(*premises, static_cast<int>(scans), 0.2)) {
    const Pose2 sensor = pose * world_config.laser.mount;
    LaserObservation z{sensor, laser.angleMin(), laser.angleIncrement(), world_config.laser.range_max,
                       laser.scan(world.scene(), sensor, "none", rng)};
    auto t0 = std::chrono::steady_clock::now();
    wog.update(z);
    auto t1 = std::chrono::steady_clock::now();
    grid.update(z);
    auto t2 = std::chrono::steady_clock::now();
    wog_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    grid_us.push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());
  }

  const auto fine = wog.reconstruct(window);
  std::size_t agree = 0, true_positive = 0, false_positive = 0, false_negative = 0;
  for (std::size_t i = 0; i < fine.size(); ++i) {
    const CellClass mine = classify(fine[i]), truth = classify(grid.values()[i]);
    agree += mine == truth;
    true_positive += mine == CellClass::kOccupied && truth == CellClass::kOccupied;
    false_positive += mine == CellClass::kOccupied && truth != CellClass::kOccupied;
    false_negative += mine != CellClass::kOccupied && truth == CellClass::kOccupied;
  }
  const double f1 = 2.0 * static_cast<double>(true_positive) /
                    static_cast<double>(std::max<std::size_t>(1, 2 * true_positive + false_positive + false_negative));
  const std::size_t grid_cells = wog.tiles() * static_cast<std::size_t>(wog.tileSide()) * wog.tileSide();
  const double reduction = 1.0 - static_cast<double>(wog.coefficients()) / static_cast<double>(grid_cells);
  const double agreement = static_cast<double>(agree) / static_cast<double>(fine.size());
  const double update_us = bench::percentile(wog_us, 0.5), grid_update_us = bench::percentile(grid_us, 0.5);
  if (cli.flag("json")) {
    fmt::print(
        R"({{"grid_cells": {}, "wog_coefficients": {}, "wog_bytes": {}, "grid_bytes": {}, "size_reduction": {:.4f}, )"
        R"("class_agreement": {:.5f}, "occupied_f1": {:.4f}, "occupied_cells": {}, "update_us_per_scan": {:.1f}, )"
        R"("update_us_p99": {:.1f}, "grid_update_us_per_scan": {:.1f}, "scans": {}, "tiles": {}, "threshold": {}, )"
        R"("resolution_m": {}, "scales": {}}})"
        "\n",
        grid_cells, wog.coefficients(), wog.bytes(), grid_cells * sizeof(float), reduction, agreement, f1,
        true_positive + false_negative, update_us, bench::percentile(wog_us, 0.99), grid_update_us, wog_us.size(),
        wog.tiles(), config.threshold, config.resolution, config.scales);
  } else {
    fmt::print("{} scans, {} tiles of {} m\n", wog_us.size(), wog.tiles(), tile);
    fmt::print("plain grid {} cells, wavelet grid {} coefficients ({} bytes): {:.1f} % smaller\n", grid_cells,
               wog.coefficients(), wog.bytes(), 100.0 * reduction);
    fmt::print("class agreement {:.3f} %, occupied F1 {:.4f}\n", 100.0 * agreement, f1);
    fmt::print("update: {:.0f} us per scan (median; plain grid {:.0f} us)\n", update_us, grid_update_us);
  }
  return 0;
}

}  // namespace
}  // namespace avp::car

int main(int argc, char** argv) { return avp::car::run(argc, argv); }
