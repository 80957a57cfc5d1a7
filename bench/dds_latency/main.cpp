// dds_latency: round-trip time of a CarStatus between two processes, through
// the project's common/dds layer and through plain Fast DDS with the same QoS,
// interleaved block by block so that both see the same machine; then again
// with 50 keyed cars publishing their status at 10 Hz in the background.
//
//   dds_latency --json                 both transports, 1000 round trips in 10 blocks per path
//   dds_latency --transport udp-loopback --round-trips 5000
//
// The same binary is started again as the echo process (--role echo) and as
// the background load (--role load).
#include <algorithm>
#include <cstdio>
#include <map>
#include <thread>

#include <fmt/format.h>

#include "percentile.hpp"
#include "avp/dds/conversion.hpp"
#include "avp/dds/reader.hpp"
#include "avp/dds/shutdown.hpp"
#include "avp/dds/writer.hpp"
#include "avp/util/child_process.hpp"
#include "avp/util/logging.hpp"
#include "plain_path.hpp"
#include "wrapped_path.hpp"

// Inside namespace avp, `dds::` means avp::dds (a using-directive would make
// it ambiguous with Fast DDS's global ::dds).
namespace avp::bench {

using namespace std::chrono_literals;

namespace {

struct Options {
  std::vector<dds::TransportProfile> transports;
  int domain = 200;
  int round_trips = 1000;
  int blocks = 10;
  int warmup = 200;
  int load_cars = 50;
  double load_rate_hz = 10.0;
  bool json = false;
};

struct PathResult {
  std::vector<double> all;
  std::vector<double> block_p50;
  int lost = 0;
};

struct Comparison {
  PathResult wrapped;
  PathResult plain;
  double ratioP50() const {
    std::vector<double> ratios;
    for (std::size_t b = 0; b < wrapped.block_p50.size(); ++b) ratios.push_back(wrapped.block_p50[b] / plain.block_p50[b]);
    return percentile(ratios, 0.5);
  }
};

// Sends pings until one comes back (discovery is asynchronous), then `count` more.
bool warmUp(PingPath& path, std::int64_t& seq, int count) {
  const auto deadline = std::chrono::steady_clock::now() + 15s;
  while (!path.roundTrip(seq++)) {
    if (std::chrono::steady_clock::now() > deadline) return false;
  }
  for (int i = 0; i < count; ++i) path.roundTrip(seq++);
  return true;
}

Comparison measure(PingPath& wrapped, PingPath& plain, std::int64_t& seq, const Options& o) {
  Comparison c;
  const int per_block = std::max(1, o.round_trips / o.blocks);
  for (int b = 0; b < o.blocks; ++b) {
    // Alternate which path goes first, so that neither always follows the other.
    std::pair<PingPath*, PathResult*> order[2] = {{&wrapped, &c.wrapped}, {&plain, &c.plain}};
    if (b % 2 == 1) std::swap(order[0], order[1]);
    for (auto [path, result] : order) {
      std::vector<double> block;
      for (int i = 0; i < per_block; ++i) {
        if (auto rtt = path->roundTrip(seq++)) {
          block.push_back(*rtt);
        } else {
          ++result->lost;
        }
      }
      result->block_p50.push_back(percentile(block, 0.5));
      result->all.insert(result->all.end(), block.begin(), block.end());
    }
  }
  return c;
}

std::string json(const PathResult& r) {
  return fmt::format(R"({{"rtt_p50_us": {:.1f}, "rtt_p99_us": {:.1f}, "round_trips": {}, "lost": {}}})",
                     percentile(r.all, 0.5), percentile(r.all, 0.99), r.all.size(), r.lost);
}

std::string json(const Comparison& c) {
  return fmt::format(R"({{"wrapper": {}, "plain": {}, "ratio_p50": {:.3f}}})", json(c.wrapped), json(c.plain),
                     c.ratioP50());
}

std::string text(const std::string& title, const Comparison& c) {
  return fmt::format("{:<34} wrapper p50 {:7.1f} us  p99 {:7.1f} us | plain p50 {:7.1f} us  p99 {:7.1f} us | ratio {:.3f}\n",
                     title, percentile(c.wrapped.all, 0.5), percentile(c.wrapped.all, 0.99), percentile(c.plain.all, 0.5),
                     percentile(c.plain.all, 0.99), c.ratioP50());
}

std::unique_ptr<dds::Participant> participant(int domain, dds::TransportProfile transport, const char* name) {
  dds::ParticipantOptions options;
  options.domain_id = domain;
  options.transport = transport;
  options.name = name;
  auto p = dds::Participant::create(options);
  if (!p) throw std::runtime_error(p.error());
  return std::move(*p);
}

// The echo process: answers both kinds of ping, and listens to avp/car_status
// like a parking server would (so that the background load reaches it).
int runEcho(int domain, dds::TransportProfile transport) {
  auto ours = participant(domain, transport, "bench_echo");
  auto wrapped = startWrappedEcho(*ours);
  auto plain = startPlainEcho(domain, transport);
  RejectionCounters rejected;
  auto status = dds::Reader<avp_msg::CarStatus>::create(
      *ours, dds::topics::kCarStatus,
      {.on_sample = dds::validated<avp_msg::CarStatus>("car_status", rejected, nullptr,
                                                       [](const CarStatus&, const dds::SampleMeta&) {})});
  while (!dds::ShutdownSignal::waitFor(1s)) {
  }
  return 0;
}

// The background: `cars` keyed CarStatus instances at `rate` Hz each.
int runLoad(int domain, dds::TransportProfile transport, int cars, double rate) {
  auto ours = participant(domain, transport, "bench_load");
  auto writer = dds::Writer<avp_msg::CarStatus>::create(*ours, dds::topics::kCarStatus);
  if (!writer) throw std::runtime_error(writer.error());
  std::vector<avp_msg::CarStatus> samples;
  for (int i = 0; i < cars; ++i) {
    CarStatus s;
    s.car_id = fmt::format("load-car-{:02d}", i);
    s.state.state = {5.0 + i, 8.0, 0.0, 1.0, 0.0};
    s.trajectory.assign(20, s.state);  // a realistic payload: a 2 s partial motion at 10 Hz
    samples.push_back(dds::toIdl(s));
  }
  const auto period = std::chrono::nanoseconds(static_cast<long>(1e9 / rate));
  auto next = std::chrono::steady_clock::now();
  while (!dds::ShutdownSignal::requested()) {
    // Spread the cars over the period, as independent cars would be.
    for (int i = 0; i < cars && !dds::ShutdownSignal::requested(); ++i) {
      (*writer)->write(samples[i]);
      next += period / cars;
      std::this_thread::sleep_until(next);
    }
  }
  return 0;
}

int runDriver(const Options& o, const std::string& self) {
  std::string text_out;
  std::string json_out = fmt::format(R"({{"round_trips": {}, "blocks": {}, "warmup": {}, "load": {{"cars": {}, "rate_hz": {}}}, "transports": {{)",
                                     o.round_trips, o.blocks, o.warmup, o.load_cars, o.load_rate_hz);
  int domain = o.domain;
  for (std::size_t t = 0; t < o.transports.size(); ++t, ++domain) {
    const auto transport = o.transports[t];
    const std::string name(dds::toString(transport));
    ChildProcess echo({self, "--role", "echo", "--domain", std::to_string(domain), "--transport", name});
    auto ours = participant(domain, transport, "bench_driver");
    auto wrapped = makeWrappedPinger(*ours);
    auto plain = makePlainPinger(domain, transport);
    std::int64_t seq = 0;
    if (!warmUp(*wrapped, seq, o.warmup) || !warmUp(*plain, seq, o.warmup)) {
      fmt::print(stderr, "dds_latency: no answer from the echo process over {}\n", name);
      return 1;
    }
    const Comparison idle = measure(*wrapped, *plain, seq, o);

    // The same with the load running; this process listens to it too.
    std::mutex mutex;
    std::set<std::string> load_keys;
    RejectionCounters rejected;
    auto status = dds::Reader<avp_msg::CarStatus>::create(
        *ours, dds::topics::kCarStatus,
        {.on_sample = dds::validated<avp_msg::CarStatus>("car_status", rejected, nullptr,
                                                         [&](const CarStatus& s, const dds::SampleMeta&) {
                                                           std::lock_guard lock(mutex);
                                                           load_keys.insert(s.car_id);
                                                         })});
    ChildProcess load({self, "--role", "load", "--domain", std::to_string(domain), "--transport", name, "--load-cars",
                       std::to_string(o.load_cars), "--load-rate", fmt::format("{}", o.load_rate_hz)});
    const auto deadline = std::chrono::steady_clock::now() + 15s;
    while (std::chrono::steady_clock::now() < deadline) {
      {
        std::lock_guard lock(mutex);
        if (static_cast<int>(load_keys.size()) >= o.load_cars) break;
      }
      std::this_thread::sleep_for(20ms);
    }
    warmUp(*wrapped, seq, o.warmup / 4);
    warmUp(*plain, seq, o.warmup / 4);
    const Comparison loaded = measure(*wrapped, *plain, seq, o);
    std::size_t keys_seen;
    {
      std::lock_guard lock(mutex);
      keys_seen = load_keys.size();
    }

    text_out += text(name, idle);
    text_out += text(fmt::format("{} + {} cars at {} Hz", name, keys_seen, o.load_rate_hz), loaded);
    json_out += fmt::format(R"({}"{}": {{"idle": {}, "under_load": {}, "load_cars_seen": {}}})", t == 0 ? "" : ", ",
                            name, json(idle), json(loaded), keys_seen);
  }
  json_out += "}}";
  fmt::print("{}\n", o.json ? json_out : text_out);
  return 0;
}

}  // namespace

int run(int argc, char** argv) {
  CommandLine cli("dds_latency", "Round trips of a CarStatus: common/dds wrappers against plain Fast DDS.");
  cli.addFlag("json", "print one JSON object instead of a table");
  cli.addOption("transport", "PROFILE", "default, udp-loopback or both", "both");
  cli.addOption("domain", "ID", "first DDS domain id (one per transport)", "200");
  cli.addOption("round-trips", "N", "measured round trips per path", "1000");
  cli.addOption("blocks", "N", "interleaved blocks", "10");
  cli.addOption("warmup", "N", "round trips before measuring", "200");
  cli.addOption("load-cars", "N", "keyed cars of the background load", "50");
  cli.addOption("load-rate", "HZ", "status rate of each background car", "10");
  cli.addOption("role", "ROLE", "internal: driver, echo or load", "driver");
  if (const auto exit_code = cli.parseForMain(argc, argv)) return *exit_code;
  (void)setupLogging("dds_latency", "warn");
  dds::ShutdownSignal::install();
  Options o;
  const auto get = [](auto value) {
    if (!value) throw std::invalid_argument(value.error());
    return *value;
  };
  try {
    o.domain = static_cast<int>(get(cli.integer("domain")));
    o.round_trips = static_cast<int>(get(cli.integer("round-trips")));
    o.blocks = static_cast<int>(get(cli.integer("blocks")));
    o.warmup = static_cast<int>(get(cli.integer("warmup")));
    o.load_cars = static_cast<int>(get(cli.integer("load-cars")));
    o.load_rate_hz = get(cli.number("load-rate"));
    o.json = cli.flag("json");
    const std::string transport = *cli.value("transport");
    if (transport == "both") {
      o.transports = {dds::TransportProfile::kDefault, dds::TransportProfile::kUdpLoopback};
    } else {
      o.transports = {get(dds::parseTransportProfile(transport))};
    }
    const std::string role = *cli.value("role");
    if (role == "echo") return runEcho(o.domain, o.transports.front());
    if (role == "load") return runLoad(o.domain, o.transports.front(), o.load_cars, o.load_rate_hz);
    if (o.blocks < 1 || o.round_trips < o.blocks) throw std::invalid_argument("--round-trips must be >= --blocks >= 1");
    return runDriver(o, "/proc/self/exe");
  } catch (const std::exception& e) {
    fmt::print(stderr, "dds_latency: {}\n", e.what());
    return 1;
  }
}

}  // namespace avp::bench

int main(int argc, char** argv) { return avp::bench::run(argc, argv); }
