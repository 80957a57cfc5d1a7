// avp_dds_test_peer: the other process of the DDS integration tests.
//   echo       answers every CarStatus on avp/car_status with the same sample on test/car_status_echo
//   places     publishes --count PlaceStatus keys twice each (the last with state OCCUPIED), then idles
//   heartbeat  publishes a CarStatus at --rate Hz until stopped
//   malformed  publishes bad CarStatus samples (NaN, oversized, wrong version, unknown enum), then good ones
// It runs until SIGTERM / SIGINT.
#include <cmath>
#include <cstdio>
#include <thread>

#include <fmt/format.h>

#include "avp/dds/conversion.hpp"
#include "avp/dds/reader.hpp"
#include "avp/dds/shutdown.hpp"
#include "avp/dds/writer.hpp"
#include "avp/util/logging.hpp"
#include "test_topics.hpp"

using namespace avp;
using namespace avp::dds;
using namespace std::chrono_literals;

namespace {

avp_msg::CarStatus goodStatus(const std::string& car, std::int64_t seq) {
  CarStatus s;
  s.stamp = seq;
  s.car_id = car;
  s.state.state = {1.0 + 0.01 * static_cast<double>(seq), 2.0, 0.5, 1.0, 0.0};
  s.mission = MissionState::kDriving;
  return toIdl(s);
}

template <typename T>
T unwrap(std::expected<T, std::string> value) {
  if (!value) {
    fmt::print(stderr, "avp_dds_test_peer: {}\n", value.error());
    std::exit(1);
  }
  return std::move(*value);
}

}  // namespace

int main(int argc, char** argv) {
  CommandLine cli("avp_dds_test_peer", "The other process of the DDS integration tests.");
  cli.addPositional("MODE", "echo, places, heartbeat or malformed");
  cli.addOption("count", "N", "places: number of keys", "10");
  cli.addOption("rate", "HZ", "heartbeat: samples per second", "20");
  addParticipantOptions(cli);
  if (const auto exit_code = cli.parseForMain(argc, argv)) return *exit_code;
  (void)setupLogging("avp_dds_test_peer");
  ShutdownSignal::install();
  auto participant = unwrap(Participant::create(unwrap(participantOptionsFrom(cli, "test_peer"))));
  const std::string mode = *cli.positional("MODE");

  if (mode == "echo") {
    auto echo = unwrap(Writer<avp_msg::CarStatus>::create(*participant, test::kCarStatusEcho));
    auto* out = echo.get();
    auto in = unwrap(Reader<avp_msg::CarStatus>::create(
        *participant, topics::kCarStatus, {.on_sample = [out](const avp_msg::CarStatus& s, const SampleMeta&) { out->write(s); }}));
    while (!ShutdownSignal::waitFor(1s)) {
    }
  } else if (mode == "places") {
    auto writer = unwrap(Writer<avp_msg::PlaceStatus>::create(*participant, topics::kPlaces));
    const long long count = unwrap(cli.integer("count"));
    for (int round = 0; round < 2; ++round) {
      for (long long i = 0; i < count; ++i) {
        PlaceStatus p{round, fmt::format("P{:03d}", i), round == 0 ? PlaceState::kReserved : PlaceState::kOccupied,
                      fmt::format("car-{}", i)};
        writer->write(toIdl(p));
      }
    }
    std::puts("published");
    std::fflush(stdout);
    while (!ShutdownSignal::waitFor(1s)) {
    }
  } else if (mode == "heartbeat") {
    auto writer = unwrap(Writer<avp_msg::CarStatus>::create(*participant, topics::kCarStatus));
    const double rate = unwrap(cli.number("rate"));
    for (std::int64_t seq = 0; !ShutdownSignal::waitFor(std::chrono::nanoseconds(static_cast<long>(1e9 / rate))); ++seq) {
      writer->write(goodStatus("car-1", seq));
    }
  } else if (mode == "malformed") {
    auto writer = unwrap(Writer<avp_msg::CarStatus>::create(*participant, topics::kCarStatus));
    writer->waitForReaders(1, 10s);
    for (std::int64_t seq = 0; !ShutdownSignal::waitFor(200ms); ++seq) {
      // One bad sample of each kind, then a good one, in turn.
      avp_msg::CarStatus s = goodStatus("car-1", seq);
      switch (seq % 5) {
        case 0: s.state().x(std::nan("")); break;
        case 1: s.trajectory().resize(avp_msg::MAX_TRAJECTORY_STATES + 1); break;
        case 2: s.header().protocol_version(avp_msg::AVP_PROTOCOL_VERSION + 1); break;
        case 3: s.mission(static_cast<avp_msg::MissionState>(99)); break;
        default: break;  // good
      }
      writer->write(s);
    }
  } else {
    fmt::print(stderr, "unknown mode '{}'\n", mode);
    return 64;
  }
  return 0;
}
