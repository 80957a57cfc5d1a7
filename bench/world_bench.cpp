// world_bench --json: the simulator's cost, without DDS.
//   scan_us          one 361-beam laser scan in the default map with 20 pedestrians (median over poses)
//   realtime_factor  simulated seconds per wall second of the world alone: 20 cars with 10 Hz lasers,
//                    50 pedestrians, the infrastructure sensors and the collision monitor, one core
//                    (median of --runs runs)
#include <algorithm>
#include <chrono>

#include <fmt/format.h>

#include "percentile.hpp"
#include "avp/premises/premises_loader.hpp"
#include "avp/sim/world.hpp"
#include "avp/util/command_line.hpp"
#include "avp/util/logging.hpp"

namespace avp::sim {
namespace {

// Cars along the aisles, driving slowly with a command renewed every tick.
std::vector<VehicleState> carPoses(const Premises& premises, int count) {
  std::vector<VehicleState> out;
  const auto& nodes = premises.lane_graph.nodes();
  for (int i = 0; i < count; ++i) {
    const auto& n = nodes[(i * 7) % nodes.size()];
    out.push_back({n.position.x(), n.position.y(), (i % 2) * 3.14159, 0.5, 0.0});
  }
  return out;
}

double scanMicroseconds(const Premises& premises) {
  WorldConfig config;
  config.pedestrians.count = 20;
  config.infrastructure_sensors = false;
  World world(premises, config);
  world.advanceTo(fromSeconds(5.0));  // let the walkers spread out
  const LaserScanner laser(config.laser);
  std::mt19937_64 rng(1);
  std::vector<double> samples;
  for (const auto& state : carPoses(premises, 40)) {
    const Pose2 sensor = state.pose() * config.laser.mount;
    constexpr int kRepeats = 50;
    const auto start = std::chrono::steady_clock::now();
    for (int r = 0; r < kRepeats; ++r) {
      auto ranges = laser.scan(world.scene(), sensor, "none", rng);
      asm volatile("" : : "g"(ranges.data()) : "memory");
    }
    samples.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count() /
                      kRepeats);
  }
  return bench::percentile(samples, 0.5);
}

double realtimeFactor(const Premises& premises, int cars, int pedestrians, double sim_s, std::uint64_t seed) {
  WorldConfig config;
  config.seed = seed;
  config.pedestrians.count = pedestrians;
  World world(premises, config);
  const auto poses = carPoses(premises, cars);
  for (int i = 0; i < cars; ++i) world.spawnCar(fmt::format("car-{}", i + 1), poses[i]);
  const auto start = std::chrono::steady_clock::now();
  while (world.now() < fromSeconds(sim_s)) {
    world.advanceTo(world.now() + fromSeconds(0.02));
    for (const SimCar& c : world.cars()) world.command(c.id(), {0.0, 0.0});
    world.takeOutputs();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return sim_s / wall;
}

int run(int argc, char** argv) {
  CommandLine cli("world_bench", "The simulator's cost: one laser scan, and the real-time factor of a busy world.");
  cli.addFlag("json", "print one JSON object");
  cli.addOption("cars", "N", "AVP cars", "20");
  cli.addOption("pedestrians", "N", "walkers", "50");
  cli.addOption("sim-seconds", "S", "simulated seconds per run", "30");
  cli.addOption("runs", "N", "runs of the real-time factor (median)", "3");
  cli.addOption("map", "FILE", "premises", AVP_DEFAULT_MAP);
  if (const auto exit_code = cli.parseForMain(argc, argv)) return *exit_code;
  (void)setupLogging("world_bench", "error");
  auto premises = loadPremisesFile(*cli.value("map"));
  if (!premises) {
    fmt::print(stderr, "{}\n", premises.error().format());
    return 2;
  }
  const int cars = static_cast<int>(cli.integer("cars").value_or(20));
  const int pedestrians = static_cast<int>(cli.integer("pedestrians").value_or(50));
  const double sim_s = cli.number("sim-seconds").value_or(30.0);
  const int runs = static_cast<int>(cli.integer("runs").value_or(3));
  const double scan = scanMicroseconds(*premises);
  std::vector<double> factors;
  for (int r = 0; r < runs; ++r) factors.push_back(realtimeFactor(*premises, cars, pedestrians, sim_s, r + 1));
  const double factor = bench::percentile(factors, 0.5);
  if (cli.flag("json")) {
    fmt::print(R"({{"scan_us": {:.1f}, "realtime_factor": {:.1f}, "cars": {}, "pedestrians": {}, "sim_s": {}, "runs": {}}})"
               "\n",
               scan, factor, cars, pedestrians, sim_s, runs);
  } else {
    fmt::print("one 361-beam scan: {:.1f} us (median over 40 poses)\n", scan);
    fmt::print("real-time factor with {} cars, {} pedestrians: {:.1f} (median of {} runs of {} s)\n", cars, pedestrians,
               factor, runs, sim_s);
  }
  return 0;
}

}  // namespace
}  // namespace avp::sim

int main(int argc, char** argv) { return avp::sim::run(argc, argv); }
