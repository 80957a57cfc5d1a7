// parking_bench --json: the parking server's cost.
//   requests_per_s_default_map   allocation + routing in-process, the default map
//   requests_per_s_2000_places   the same on a generated 2,000-place multi-aisle car park
//   assign_p50_us / assign_p99_us  over DDS: 50 car ids on 5 participants requesting at once,
//                                  request written -> assignment received, journal synced in between
//   fsync_p99_us, state_fs        the server's journal syncs, and the state directory's filesystem
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <thread>

#include <fmt/format.h>

#include "percentile.hpp"
#include "avp/util/expected.hpp"
#include "avp/dds/conversion.hpp"
#include "avp/dds/reader.hpp"
#include "avp/dds/writer.hpp"
#include "avp/parking/parking_service.hpp"
#include "avp/premises/premises_loader.hpp"
#include "avp/util/child_process.hpp"
#include "avp/util/command_line.hpp"
#include "avp/util/logging.hpp"

namespace avp::parking {
namespace {

using bench::percentile;

using namespace std::chrono_literals;

class NullJournal final : public Journal {
 public:
  void append(const proto::JournalEntry&) override {}
  void sync() override {}
};

// `aisles` two-way aisles of `columns` places on each side, joined at both ends.
Premises gridCarPark(int aisles, int columns) {
  Premises p;
  p.id = "grid";
  const double pitch = 2.5, aisle_gap = 16.5;
  const double width = 20 + pitch * columns;
  p.bounds = Eigen::AlignedBox2d(Vec2(0, 0), Vec2(width, aisle_gap * aisles + 10));
  std::vector<LaneGraph::Node> nodes;
  std::vector<LaneGraph::Edge> edges;
  const auto node = [&](std::string id, Vec2 at) {
    nodes.push_back({std::move(id), at});
    return nodes.size() - 1;
  };
  const auto twoWay = [&](std::size_t a, std::size_t b) {
    const double l = (nodes[a].position - nodes[b].position).norm();
    edges.push_back({a, b, 2.0, 6.0, l});
    edges.push_back({b, a, 2.0, 6.0, l});
  };
  std::size_t previous_west = 0, previous_east = 0;
  for (int a = 0; a < aisles; ++a) {
    const double y = 8.0 + aisle_gap * a;
    const std::size_t west = node(fmt::format("w{}", a), {5.0, y});
    std::size_t last = west;
    for (int c = 0; c < columns; ++c) {
      const double x = 10.0 + pitch * (c + 0.5);
      const std::size_t n = node(fmt::format("a{}_{}", a, c), {x, y});
      twoWay(last, n);
      last = n;
      for (int side : {-1, 1}) {
        p.places.push_back({fmt::format("P{}_{}_{}", a, c, side > 0 ? "n" : "s"), Pose2(x, y + side * 5.75, side * 1.5708),
                            5.0, 2.5, PlaceKind::kStandard, nodes[n].id, false});
      }
    }
    const std::size_t east = node(fmt::format("e{}", a), {width - 5.0, y});
    twoWay(last, east);
    if (a > 0) {
      twoWay(previous_west, west);
      twoWay(previous_east, east);
    }
    previous_west = west;
    previous_east = east;
  }
  const std::size_t drop = node("drop", {1.0, 8.0});
  twoWay(drop, 0);
  p.lane_graph = LaneGraph(std::move(nodes), std::move(edges), {});
  p.drop_off = {"drop", OrientedBox(Pose2(1.0, 8.0, 0), 2.0, 2.0), "drop"};
  p.pick_up = {"pick", OrientedBox(Pose2(1.0, 8.0, 0), 2.0, 2.0), "drop"};
  return p;
}

double requestsPerSecond(const Premises& premises, int minimum) {
  NullJournal journal;
  int done = 0;
  const auto start = std::chrono::steady_clock::now();
  while (done < minimum) {
    // Every request answered at once (no traffic control): allocation and routing are what is measured.
    ServerConfig config;
    config.max_moving_cars = 0;
    ParkingService service(premises, config, journal);
    for (std::size_t i = 0; i < premises.places.size(); ++i, ++done) {
      service.onRequest({1, fmt::format("car-{}", i), 1, RequestKind::kPark, VehicleParams{}}, 1);
    }
  }
  return done / std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

struct DdsFigures {
  double p50 = 0, p99 = 0, fsync_p99 = 0;
  std::size_t samples = 0;
};


// One participant with its ten cars.
struct Fleet {
  Fleet(int domain, int index, dds::TransportProfile transport) {
    dds::ParticipantOptions o;
    o.domain_id = domain;
    o.transport = transport;
    o.name = fmt::format("bench_fleet_{}", index);
    p = valueOrThrow(dds::Participant::create(o));
    writer = valueOrThrow(dds::Writer<avp_msg::ParkingRequest>::create(*p, dds::topics::kRequest));
    // Every fleet receives every car's answer (no content filter: docs/decisions/0007-no-dds-content-filters.md).
    reader = valueOrThrow(dds::Reader<avp_msg::Assignment>::create(
        *p, dds::topics::kAssignment, {.on_sample = [this](const avp_msg::Assignment& a, const dds::SampleMeta&) {
          const auto now = std::chrono::steady_clock::now();
          std::lock_guard lock(mutex);
          answered[a.car_id()] = {a.request_id(), now};
        }}));
    for (int c = 0; c < 10; ++c) cars.push_back(fmt::format("fleet{}-car{}", index, c));
  }
  std::optional<std::chrono::steady_clock::time_point> answeredAt(const std::string& car, std::uint64_t id) {
    std::lock_guard lock(mutex);
    const auto it = answered.find(car);
    if (it == answered.end() || it->second.first != id) return std::nullopt;
    return it->second.second;
  }
  void request(const std::string& car, std::uint64_t id) {
    writer->write(dds::toIdl(ParkingRequest{1, car, id, RequestKind::kPark, VehicleParams{}}));
  }

  std::unique_ptr<dds::Participant> p;
  std::unique_ptr<dds::Writer<avp_msg::ParkingRequest>> writer;
  std::unique_ptr<dds::Reader<avp_msg::Assignment>> reader;
  std::vector<std::string> cars;
  std::mutex mutex;
  std::map<std::string, std::pair<std::uint64_t, std::chrono::steady_clock::time_point>> answered;
};

DdsFigures overDds(const std::string& state_dir, int domain, int rounds, dds::TransportProfile transport) {
  std::filesystem::remove_all(state_dir);
  ChildProcess server({AVP_PARKING_SERVER, "--domain", std::to_string(domain), "--transport", std::string(dds::toString(transport)),
                       "--state-dir", state_dir, "--log-level", "error"});
  std::vector<std::unique_ptr<Fleet>> fleets;
  for (int f = 0; f < 5; ++f) fleets.push_back(std::make_unique<Fleet>(domain, f, transport));
  // Warm up until every fleet is answered (discovery), request id 1.
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  for (auto& fleet : fleets) {
    while (std::chrono::steady_clock::now() < deadline) {
      bool all = true;
      for (const auto& car : fleet->cars) {
        if (!fleet->answeredAt(car, 1)) {
          fleet->request(car, 1);
          all = false;
        }
      }
      if (all) break;
      std::this_thread::sleep_for(200ms);
    }
  }
  // Diagnostics for the server's sync figures.
  std::mutex mutex;
  double fsync_p99 = 0;
  auto diagnostics = dds::Reader<avp_msg::Diagnostics>::create(
      *fleets[0]->p, dds::topics::kDiagnostics, {.on_sample = [&](const avp_msg::Diagnostics& d, const dds::SampleMeta&) {
        for (const auto& c : d.counters()) {
          if (c.name() == "journal.sync_p99_us") {
            std::lock_guard lock(mutex);
            fsync_p99 = static_cast<double>(c.value());
          }
        }
      }});
  DdsFigures figures;
  std::vector<double> latencies;
  for (int round = 0; round < rounds; ++round) {
    const std::uint64_t id = 2 + round;
    std::vector<std::thread> threads;
    std::vector<std::vector<double>> per_fleet(fleets.size());
    for (std::size_t f = 0; f < fleets.size(); ++f) {
      threads.emplace_back([&, f] {
        std::map<std::string, std::chrono::steady_clock::time_point> sent;
        for (const auto& car : fleets[f]->cars) {
          sent[car] = std::chrono::steady_clock::now();
          fleets[f]->request(car, id);
        }
        const auto until = std::chrono::steady_clock::now() + 5s;
        for (const auto& car : fleets[f]->cars) {
          while (std::chrono::steady_clock::now() < until) {
            if (const auto at = fleets[f]->answeredAt(car, id)) {
              per_fleet[f].push_back(std::chrono::duration<double, std::micro>(*at - sent[car]).count());
              break;
            }
            std::this_thread::sleep_for(50us);
          }
        }
      });
    }
    for (auto& t : threads) t.join();
    for (const auto& v : per_fleet) latencies.insert(latencies.end(), v.begin(), v.end());
    std::this_thread::sleep_for(20ms);
  }
  std::this_thread::sleep_for(1200ms);  // one more diagnostics period
  figures.p50 = percentile(latencies, 0.5);
  figures.p99 = percentile(latencies, 0.99);
  figures.samples = latencies.size();
  std::lock_guard lock(mutex);
  figures.fsync_p99 = fsync_p99;
  return figures;
}

int runBench(int argc, char** argv) {
  CommandLine cli("parking_bench", "The parking server's cost: allocation + routing in-process, and assignments over DDS.");
  cli.addFlag("json", "print one JSON object");
  cli.addOption("state-dir", "DIR", "where the benchmarked server keeps its journal (not tmpfs)", "parking-bench-state");
  cli.addOption("rounds", "N", "rounds of 50 simultaneous requests over DDS", "20");
  cli.addOption("domain", "ID", "DDS domain id", "201");
  cli.addFlag("no-dds", "only the in-process figures");
  if (const auto exit_code = cli.parseForMain(argc, argv)) return *exit_code;
  (void)setupLogging("parking_bench", "error");
  const auto premises = loadPremisesFile(AVP_DEFAULT_MAP);
  if (!premises) return 2;
  const Premises grid = gridCarPark(20, 50);
  const double default_rps = requestsPerSecond(*premises, 6000);
  const double grid_rps = requestsPerSecond(grid, 2000);
  std::string json = fmt::format(R"({{"requests_per_s_default_map": {:.0f}, "requests_per_s_2000_places": {:.0f}, "grid_places": {})",
                                 default_rps, grid_rps, grid.places.size());
  std::string text = fmt::format("in-process: {:.0f} requests/s (default map), {:.0f} requests/s ({} places)\n",
                                 default_rps, grid_rps, grid.places.size());
  if (!cli.flag("no-dds")) {
    const std::string dir = *cli.value("state-dir");
    std::filesystem::create_directories(dir);
    const std::string fs = filesystemType(dir);
    if (fs == "tmpfs") {
      fmt::print(stderr, "parking_bench: {} is on tmpfs, where fsync costs nothing; give --state-dir on a real disk\n", dir);
      return 2;
    }
    const int domain = static_cast<int>(cli.integer("domain").value_or(201));
    const int rounds = static_cast<int>(cli.integer("rounds").value_or(20));
    // The default transport (shared memory between the processes of a host),
    // then UDP on loopback as between hosts.
    const DdsFigures d = overDds(dir, domain, rounds, dds::TransportProfile::kDefault);
    const DdsFigures u = overDds(dir, domain + 1, rounds, dds::TransportProfile::kUdpLoopback);
    json += fmt::format(R"(, "assign_p50_us": {:.0f}, "assign_p99_us": {:.0f}, "fsync_p99_us": {:.0f}, "state_fs": "{}", "samples": {}, )"
                        R"("udp_loopback": {{"assign_p50_us": {:.0f}, "assign_p99_us": {:.0f}, "fsync_p99_us": {:.0f}}})",
                        d.p50, d.p99, d.fsync_p99, fs, d.samples, u.p50, u.p99, u.fsync_p99);
    text += fmt::format("over DDS, default transport (50 cars at once, {} samples): assign p50 {:.0f} us, p99 {:.0f} us; "
                        "fsync p99 {:.0f} us on {}\n", d.samples, d.p50, d.p99, d.fsync_p99, fs);
    text += fmt::format("over DDS, udp-loopback: assign p50 {:.0f} us, p99 {:.0f} us; fsync p99 {:.0f} us\n", u.p50, u.p99,
                        u.fsync_p99);
  }
  fmt::print("{}", cli.flag("json") ? json + "}\n" : text);
  return 0;
}

int run(int argc, char** argv) {
  try {
    return runBench(argc, argv);
  } catch (const std::exception& e) {
    fmt::print(stderr, "parking_bench: {}\n", e.what());
    return 1;
  }
}

}  // namespace
}  // namespace avp::parking

int main(int argc, char** argv) { return avp::parking::run(argc, argv); }
