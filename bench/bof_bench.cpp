// bof_bench: one Bayesian Occupancy Filter cycle (prediction + a 361-beam
// laser update), per position x velocity element. Run with
//   build/bench/bof_bench --benchmark_format=json
// Cases BM_BofCycle/<elements>: 20 x 20 positions x 11 x 15 slices (about the
// paper's 64,000: 20 x 20 x 10 x 16, with odd slice counts), 100 x 100 x 11 x 9
// and 200 x 200 x 11 x 9; BM_BofCycleThreaded the same on two threads (wall
// time).
#include <benchmark/benchmark.h>

#include "avp/car/bayesian_occupancy_filter.hpp"
#include "avp/sim/laser_scanner.hpp"

namespace {

avp::car::BofConfig configFor(int elements) {
  avp::car::BofConfig c;
  if (elements < 100'000) {
    c.cells_x = c.cells_y = 20;
    c.slices_x = 11;
    c.slices_y = 15;
  } else if (elements < 2'000'000) {
    c.cells_x = c.cells_y = 100;
    c.slices_x = 11;
    c.slices_y = 9;
  } else {
    c.cells_x = c.cells_y = 200;
    c.slices_x = 11;
    c.slices_y = 9;
  }
  return c;
}

void runCycles(benchmark::State& state, int threads) {
  avp::car::BofConfig c = configFor(static_cast<int>(state.range(0)));
  c.threads = threads;
  const double half = 0.5 * c.cells_x * c.resolution;
  avp::car::BayesianOccupancyFilter bof(c, avp::Vec2(-half, -half));
  avp::sim::LaserConfig lc;
  const avp::sim::LaserScanner laser(lc);
  avp::sim::Scene scene;
  scene.circles.push_back({"ped", {3.0, 1.0}, 0.25, avp::Vec2::Zero()});
  scene.boxes.push_back({"car", avp::sim::ShapeKind::kCar, avp::OrientedBox(avp::Pose2(-4, 2, 0.3), 4.5, 1.8),
                         avp::Vec2::Zero()});
  const avp::Pose2 sensor(0, 0, 0);
  avp::car::LaserObservation scan{sensor, laser.angleMin(), laser.angleIncrement(), lc.range_max, {}};
  for (double r : laser.castExact(scene, sensor, "self")) scan.ranges.push_back(static_cast<float>(r));
  for (auto _ : state) {
    bof.predict(0.1);
    bof.updateLaser(scan);
    benchmark::DoNotOptimize(bof.occupancy(0, 0));
  }
  const double cells = static_cast<double>(bof.cells()) * bof.slices();
  state.counters["cells"] = cells;
  state.counters["ns_per_cell"] = benchmark::Counter(
      cells * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_BofCycle(benchmark::State& state) { runCycles(state, 1); }
// The element passes on two OpenMP threads (the beam walk stays on one).
void BM_BofCycleThreaded(benchmark::State& state) { runCycles(state, 2); }

BENCHMARK(BM_BofCycle)->Arg(66'000)->Arg(990'000)->Arg(3'960'000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BofCycleThreaded)->Arg(66'000)->Arg(990'000)->Arg(3'960'000)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
