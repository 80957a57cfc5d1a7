// DDS between real processes on loopback: each test on its own domain id
// (110..129), the peer process started and stopped by the test.
#include <atomic>
#include <csignal>
#include <mutex>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "avp/dds/conversion.hpp"
#include "avp/dds/reader.hpp"
#include "avp/dds/writer.hpp"
#include "child_process.hpp"
#include "test_topics.hpp"

namespace avp::dds {
namespace {

using namespace std::chrono_literals;

test::ChildProcess startPeer(const std::string& mode, int domain, const std::string& transport = "udp-loopback",
                             std::vector<std::string> extra = {}) {
  std::vector<std::string> argv{AVP_DDS_TEST_PEER, mode, "--domain", std::to_string(domain), "--transport", transport};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return test::ChildProcess(std::move(argv));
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

template <typename Predicate>
bool eventually(Predicate predicate, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!predicate()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(10ms);
  }
  return true;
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

}  // namespace
}  // namespace avp::dds
