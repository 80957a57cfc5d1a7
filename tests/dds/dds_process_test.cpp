// DDS between real processes on loopback: each test on its own domain id
// (110..129; 130.. are the benchmark smoke tests), the peer process started
// and stopped by the test.
#include <atomic>
#include <csignal>
#include <mutex>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "eventually.hpp"
#include "avp/dds/conversion.hpp"
#include "avp/dds/reader.hpp"
#include "avp/dds/writer.hpp"
#include "avp/util/child_process.hpp"
#include "test_topics.hpp"

namespace avp::dds {
namespace {

using namespace std::chrono_literals;
using avp::test::eventually;

ChildProcess startPeer(const std::string& mode, int domain, const std::string& transport = "udp-loopback",
                             std::vector<std::string> extra = {}) {
  std::vector<std::string> argv{AVP_DDS_TEST_PEER, mode, "--domain", std::to_string(domain), "--transport", transport};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return ChildProcess(std::move(argv));
}

std::unique_ptr<Participant> makeParticipant(int domain, TransportProfile transport = TransportProfile::kUdpLoopback) {
  ParticipantOptions options;
  options.domain_id = domain;
  options.transport = transport;
  options.name = "test";
  auto participant = Participant::create(options);
  EXPECT_TRUE(participant.has_value()) << participant.error();
  return std::move(*participant);
}

class KeyedRoundTrip : public ::testing::TestWithParam<std::pair<int, TransportProfile>> {};

TEST_P(KeyedRoundTrip, EchoedByAnotherProcess) {
  const auto [domain, transport] = GetParam();
  auto peer = startPeer("echo", domain, std::string(toString(transport)));
  auto participant = makeParticipant(domain, transport);

  std::mutex mutex;
  std::map<std::string, CarStatus> received;
  RejectionCounters rejected;
  auto reader = Reader<avp_msg::CarStatus>::create(
      *participant, test::kCarStatusEcho,
      {.on_sample = validated<avp_msg::CarStatus>("echo", rejected, nullptr, [&](const CarStatus& s, const SampleMeta&) {
        std::lock_guard lock(mutex);
        received[s.car_id] = s;
      })});
  ASSERT_TRUE(reader.has_value()) << reader.error();
  auto writer = Writer<avp_msg::CarStatus>::create(*participant, topics::kCarStatus);
  ASSERT_TRUE(writer.has_value()) << writer.error();
  ASSERT_TRUE((*writer)->waitForReaders(1, 10s)) << "the echo process did not match";
  ASSERT_TRUE(eventually([&] { return (*reader)->matchedWriters() >= 1; }, 10s));

  // Discovery is not symmetric in time: the echo's writer may not know this
  // reader yet when the first samples come back, and VOLATILE samples written
  // before a match are gone. So each sample is resent until its echo arrives.
  const auto sendMissing = [&] {
    for (int car = 0; car < 3; ++car) {
      CarStatus s;
      s.stamp = 1000 + car;
      s.car_id = "car-" + std::to_string(car);
      {
        std::lock_guard lock(mutex);
        if (received.contains(s.car_id)) continue;
      }
      s.state = {s.stamp, {10.0 + car, 5.0, 0.25 * car, 1.5, -0.1}};
      s.mission = MissionState::kManoeuvring;
      s.place_id = "A0" + std::to_string(car);
      s.trajectory = {{2000, {10.5, 5.0, 0.0, 1.0, 0.0}}, {2100, {10.6, 5.0, 0.0, 0.9, 0.0}}};
      EXPECT_TRUE((*writer)->write(toIdl(s)));
    }
    std::lock_guard lock(mutex);
    return received.size() == 3;
  };
  ASSERT_TRUE(eventually([&] {
    const bool done = sendMissing();
    if (!done) std::this_thread::sleep_for(200ms);
    return done;
  }, 10s));
  std::lock_guard lock(mutex);
  for (int car = 0; car < 3; ++car) {
    const CarStatus& s = received.at("car-" + std::to_string(car));
    EXPECT_EQ(s.stamp, 1000 + car);
    EXPECT_DOUBLE_EQ(s.state.state.x, 10.0 + car);
    EXPECT_EQ(s.mission, MissionState::kManoeuvring);
    EXPECT_EQ(s.place_id, "A0" + std::to_string(car));
    ASSERT_EQ(s.trajectory.size(), 2u);
    EXPECT_DOUBLE_EQ(s.trajectory[1].state.speed, 0.9);
  }
  EXPECT_EQ(rejected.total(), 0u);
}

INSTANTIATE_TEST_SUITE_P(Transports, KeyedRoundTrip,
                         ::testing::Values(std::pair{110, TransportProfile::kUdpLoopback},
                                           std::pair{111, TransportProfile::kDefault}),
                         [](const auto& param_info) {
                           return param_info.param.second == TransportProfile::kDefault ? "Default" : "UdpLoopback";
                         });

TEST(TransientLocal, LateReaderGetsTheLastSampleOfEveryKey) {
  constexpr int kDomain = 112;
  constexpr int kKeys = 40;
  auto peer = startPeer("places", kDomain, "udp-loopback", {"--count", std::to_string(kKeys)});
  // Give the peer time to publish everything before this reader exists.
  std::this_thread::sleep_for(1500ms);
  auto participant = makeParticipant(kDomain);
  std::mutex mutex;
  std::map<std::string, PlaceStatus> last;
  int samples = 0;
  RejectionCounters rejected;
  auto reader = Reader<avp_msg::PlaceStatus>::create(
      *participant, topics::kPlaces,
      {.on_sample = validated<avp_msg::PlaceStatus>("places", rejected, nullptr, [&](const PlaceStatus& p, const SampleMeta&) {
        std::lock_guard lock(mutex);
        last[p.place_id] = p;
        ++samples;
      })});
  ASSERT_TRUE(reader.has_value());
  ASSERT_TRUE(eventually([&] { std::lock_guard lock(mutex); return last.size() == kKeys; }, 10s))
      << "got " << last.size() << " keys";
  std::this_thread::sleep_for(300ms);  // anything more would be a duplicate
  std::lock_guard lock(mutex);
  EXPECT_EQ(samples, kKeys) << "KEEP_LAST 1: one sample per key, the last one";
  for (const auto& [id, p] : last) EXPECT_EQ(p.state, PlaceState::kOccupied) << id;
}

TEST(Domains, DoNotSeeEachOther) {
  constexpr int kPublished = 113;
  constexpr int kOther = 114;
  auto peer = startPeer("places", kPublished, "udp-loopback", {"--count", "3"});
  auto other = makeParticipant(kOther);
  auto same = makeParticipant(kPublished);
  std::atomic<int> other_count{0}, same_count{0};
  auto other_reader = Reader<avp_msg::PlaceStatus>::create(
      *other, topics::kPlaces, {.on_sample = [&](const avp_msg::PlaceStatus&, const SampleMeta&) { ++other_count; }});
  auto same_reader = Reader<avp_msg::PlaceStatus>::create(
      *same, topics::kPlaces, {.on_sample = [&](const avp_msg::PlaceStatus&, const SampleMeta&) { ++same_count; }});
  ASSERT_TRUE(other_reader.has_value() && same_reader.has_value());
  ASSERT_TRUE(eventually([&] { return same_count.load() >= 3; }, 10s));
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(other_count.load(), 0);
  EXPECT_EQ((*other_reader)->matchedWriters(), 0);
}

TEST(CarStatusQos, StoppedWriterFiresDeadlineMissedAndLivelinessLost) {
  constexpr int kDomain = 115;
  auto peer = startPeer("heartbeat", kDomain, "udp-loopback", {"--rate", "20"});
  auto participant = makeParticipant(kDomain);
  std::atomic<int> samples{0}, deadline_missed{0}, liveliness_lost{0}, alive{0};
  auto reader = Reader<avp_msg::CarStatus>::create(
      *participant, topics::kCarStatus,
      {.on_sample = [&](const avp_msg::CarStatus&, const SampleMeta&) { ++samples; },
       .on_deadline_missed = [&](int) { ++deadline_missed; },
       .on_liveliness_changed =
           [&](const LivelinessChange& c) {
             alive = c.alive_writers;
             if (c.alive_change < 0 || c.not_alive_change > 0) ++liveliness_lost;
           }});
  ASSERT_TRUE(reader.has_value());
  ASSERT_TRUE(eventually([&] { return samples.load() >= 10; }, 10s)) << "no heartbeat";
  EXPECT_EQ(deadline_missed.load(), 0) << "20 Hz is well within the 500 ms deadline";
  EXPECT_EQ(alive.load(), 1);

  peer.signal(SIGSTOP);  // the writer stops: no samples, no liveliness assertions
  const auto stopped = std::chrono::steady_clock::now();
  EXPECT_TRUE(eventually([&] { return deadline_missed.load() > 0; }, 3s)) << "deadline listener did not fire";
  EXPECT_TRUE(eventually([&] { return liveliness_lost.load() > 0; }, 6s)) << "liveliness listener did not fire";
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - stopped).count();
  EXPECT_GE(waited, 0.5 * toSeconds(std::chrono::nanoseconds(kCarStatusLease).count()))
      << "liveliness was lost long before the lease ran out";
  EXPECT_EQ(alive.load(), 0);
  peer.signal(SIGCONT);
  EXPECT_TRUE(eventually([&] { return alive.load() == 1; }, 6s)) << "the writer did not come back";
}

TEST(Validation, MalformedSamplesAreRejectedAndGoodOnesStillArrive) {
  constexpr int kDomain = 116;
  auto participant = makeParticipant(kDomain);
  RejectionCounters rejected;
  std::atomic<int> good{0};
  std::atomic<std::int64_t> last_good_stamp{-1};
  auto reader = Reader<avp_msg::CarStatus>::create(
      *participant, topics::kCarStatus,
      {.on_sample = validated<avp_msg::CarStatus>("car_status", rejected, nullptr, [&](const CarStatus& s, const SampleMeta&) {
        ++good;
        last_good_stamp = s.stamp;
      })});
  ASSERT_TRUE(reader.has_value());
  auto peer = startPeer("malformed", kDomain);
  // Each cycle of five is NaN, oversized, wrong version, unknown enum, good.
  ASSERT_TRUE(eventually([&] { return good.load() >= 3; }, 15s)) << "good samples stopped arriving";
  EXPECT_GE(rejected.get(RejectReason::kNonFinite), 2u);
  EXPECT_GE(rejected.get(RejectReason::kOversized), 2u);
  EXPECT_GE(rejected.get(RejectReason::kUnknownVersion), 2u);
  EXPECT_GE(rejected.get(RejectReason::kUnknownEnum), 2u);
  EXPECT_EQ(last_good_stamp.load() % 5, 4) << "only the fifth of each cycle is good";
}

TEST(Shutdown, SigtermEndsAPeerCleanlyAndItsWriterGoesAtOnce) {
  constexpr int kDomain = 117;
  auto peer = startPeer("heartbeat", kDomain);
  auto participant = makeParticipant(kDomain);
  std::atomic<int> samples{0}, alive{0};
  auto reader = Reader<avp_msg::CarStatus>::create(
      *participant, topics::kCarStatus,
      {.on_sample = [&](const avp_msg::CarStatus&, const SampleMeta&) { ++samples; },
       .on_liveliness_changed = [&](const LivelinessChange& c) { alive = c.alive_writers; }});
  ASSERT_TRUE(reader.has_value());
  ASSERT_TRUE(eventually([&] { return samples.load() >= 3 && alive.load() == 1; }, 10s));
  const auto sent = std::chrono::steady_clock::now();
  peer.signal(SIGTERM);
  EXPECT_EQ(peer.wait(5s), 0) << "the peer did not exit with status 0 on SIGTERM";
  // A writer deleted on shutdown is gone at once, not after its 2 s lease.
  EXPECT_TRUE(eventually([&] { return alive.load() == 0 && (*reader)->matchedWriters() == 0; }, 1500ms));
  EXPECT_LT(std::chrono::steady_clock::now() - sent, kCarStatusLease);
}

TEST(DiscoveryServer, ClientsFindEachOtherThroughIt) {
  constexpr int kDomain = 118;
  const std::string port = "11918";  // this test's own server port
  ChildProcess server({"fast-discovery-server", "-i", "0", "-l", "127.0.0.1", "-p", port});
  auto peer = startPeer("places", kDomain, "udp-loopback", {"--count", "5", "--discovery-server", "127.0.0.1:" + port});
  ParticipantOptions options;
  options.domain_id = kDomain;
  options.transport = TransportProfile::kUdpLoopback;
  options.discovery_server = "127.0.0.1:" + port;
  auto participant = Participant::create(options);
  ASSERT_TRUE(participant.has_value()) << participant.error();
  std::mutex mutex;
  std::set<std::string> keys;
  auto reader = Reader<avp_msg::PlaceStatus>::create(
      **participant, topics::kPlaces, {.on_sample = [&](const avp_msg::PlaceStatus& p, const SampleMeta&) {
        std::lock_guard lock(mutex);
        keys.insert(p.place_id());
      }});
  ASSERT_TRUE(reader.has_value());
  EXPECT_TRUE(eventually([&] { std::lock_guard lock(mutex); return keys.size() == 5; }, 15s));
}

TEST(ParticipantOptions, FromFlagsAndEnvironment) {
  const auto parse = [](std::vector<const char*> args) {
    CommandLine cli("t", "test");
    addParticipantOptions(cli);
    args.insert(args.begin(), "t");
    EXPECT_TRUE(cli.parse(static_cast<int>(args.size()), args.data()).has_value());
    return participantOptionsFrom(cli, "t");
  };
  ::unsetenv("AVP_DOMAIN");
  ::unsetenv("AVP_TRANSPORT");
  ::unsetenv("AVP_PEERS");
  ::unsetenv("AVP_DISCOVERY_SERVER");
  EXPECT_EQ(parse({})->domain_id, 0);
  EXPECT_EQ(parse({})->transport, TransportProfile::kDefault);
  ::setenv("AVP_DOMAIN", "42", 1);
  EXPECT_EQ(parse({})->domain_id, 42);
  EXPECT_EQ(parse({"--domain", "7"})->domain_id, 7);  // the flag wins
  ::unsetenv("AVP_DOMAIN");
  const auto too_high = parse({"--domain", "233"});
  ASSERT_FALSE(too_high.has_value());
  EXPECT_NE(too_high.error().find("0..232"), std::string::npos);
  EXPECT_FALSE(parse({"--domain", "seven"}).has_value());
  EXPECT_EQ(parse({"--transport", "udp-lan"})->transport, TransportProfile::kUdpLan);
  EXPECT_FALSE(parse({"--transport", "carrier-pigeon"}).has_value());
  const auto peers = parse({"--peers", "10.0.0.2,10.0.0.3"});
  ASSERT_TRUE(peers.has_value());
  EXPECT_EQ(peers->initial_peers.size(), 2u);
  EXPECT_FALSE(parse({"--peers", "not-an-ip"}).has_value());
  EXPECT_FALSE(parse({"--discovery-server", "127.0.0.1"}).has_value());
}

}  // namespace
}  // namespace avp::dds
