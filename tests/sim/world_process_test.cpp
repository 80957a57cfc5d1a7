// avp_world over DDS: this test is the car agent. Domain ids 140..149.
#include <atomic>
#include <csignal>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>

#include "made.hpp"

#include "avp/dds/conversion.hpp"
#include "avp/dds/reader.hpp"
#include "avp/dds/writer.hpp"
#include "avp/sim/recorder.hpp"
#include "avp/util/child_process.hpp"

namespace avp::sim {
namespace {

using namespace std::chrono_literals;

std::unique_ptr<dds::Participant> participant(int domain) {
  dds::ParticipantOptions options;
  options.domain_id = domain;
  options.transport = dds::TransportProfile::kUdpLoopback;
  options.name = "test_agent";
  auto p = dds::Participant::create(options);
  EXPECT_TRUE(p.has_value());
  return std::move(*p);
}

using avp::test::made;

// The test's car agent: on every tick, throttle at 0.5 m/s^2 (steering a
// little after 3 s), then the acknowledgement; it also counts what it sees.
struct TestAgent {
  explicit TestAgent(int domain) : p(participant(domain)) {
    commands = made(dds::Writer<avp_msg::VehicleCommand>::create(*p, dds::topics::kSimVehicleCommand));
    acks = made(dds::Writer<avp_msg::TickAck>::create(*p, dds::topics::kSimTickAck));
    clock = made(dds::Reader<avp_msg::ClockTick>::create(
        *p, dds::topics::kSimClock,
        {.on_sample = dds::validated<avp_msg::ClockTick>("clock", rejected, nullptr, [this](const ClockTick& t, const dds::SampleMeta&) {
          ++ticks;
          const double steer = toSeconds(t.sim_time) > 3.0 ? 0.1 : 0.0;
          commands->write(dds::toIdl(VehicleCommand{t.sim_time, "car-1", t.tick, {0.5, steer}}));
          acks->write(dds::toIdl(TickAck{t.sim_time, "test-agent", t.tick}));
        })}));
    laser = made(dds::Reader<avp_msg::LaserScan>::create(
        *p, dds::topics::kSimLaserScan,
        {.on_sample = dds::validated<avp_msg::LaserScan>("scan", rejected, nullptr, [this](const LaserScan& s, const dds::SampleMeta&) {
          if (s.car_id != "car-1") return;
          ++scans;
          for (float r : s.ranges) beams += r < s.range_max;
        })}));
    truth = made(dds::Reader<avp_msg::GroundTruth>::create(
        *p, dds::topics::kSimGroundTruth,
        {.on_sample = dds::validated<avp_msg::GroundTruth>("truth", rejected, nullptr, [this](const GroundTruth& g, const dds::SampleMeta&) {
          for (const auto& o : g.objects) {
            if (o.id == "car-1") {
              std::lock_guard lock(mutex);
              car_x.push_back(o.pose.x());
            }
          }
        })}));
  }

  // What the callbacks touch outlives the readers (destroyed first, in
  // reverse order of declaration), and the participant outlives them all.
  RejectionCounters rejected;
  std::atomic<int> ticks{0}, scans{0}, beams{0};
  std::mutex mutex;
  std::vector<double> car_x;
  std::unique_ptr<dds::Participant> p;
  std::unique_ptr<dds::Writer<avp_msg::VehicleCommand>> commands;
  std::unique_ptr<dds::Writer<avp_msg::TickAck>> acks;
  std::unique_ptr<dds::Reader<avp_msg::ClockTick>> clock;
  std::unique_ptr<dds::Reader<avp_msg::LaserScan>> laser;
  std::unique_ptr<dds::Reader<avp_msg::GroundTruth>> truth;
};

std::vector<std::string> worldArgs(int domain, const std::string& recording, const std::string& seed = "1") {
  return {AVP_WORLD, "--domain", std::to_string(domain), "--transport", "udp-loopback", "--cars", "1",
          "--first-arrival", "0.1", "--pedestrians", "3", "--occupied-places", "5", "--expect", "1",
          "--duration", "6", "--progress", "2", "--seed", seed, "--record", recording};
}

TEST(AvpWorld, PublishesScansForASpawnedCarAndMovesItByItsCommands) {
  constexpr int kDomain = 140;
  const std::string recording = ::testing::TempDir() + "/world_process_test.rec";
  TestAgent agent(kDomain);
  // The same topic outside the ground-truth partition must see nothing: no
  // server or car reader (which never join it) can read the truth.
  dds::TopicSpec no_partition = dds::topics::kSimGroundTruth;
  no_partition.qos.partition = {};
  std::atomic<int> leaked{0};
  auto outsider = made(dds::Reader<avp_msg::GroundTruth>::create(
      *agent.p, no_partition, {.on_sample = [&](const avp_msg::GroundTruth&, const dds::SampleMeta&) { ++leaked; }}));

  ChildProcess world(worldArgs(kDomain, recording));
  EXPECT_EQ(world.wait(60s), 0) << "avp_world did not finish its 6 simulated seconds";
  std::this_thread::sleep_for(300ms);
  EXPECT_GE(agent.ticks.load(), 290) << "6 s in 20 ms ticks";
  EXPECT_GE(agent.scans.load(), 50) << "10 Hz laser for about 5.9 s";
  EXPECT_GT(agent.beams.load(), 0) << "the walls are within 30 m";
  EXPECT_EQ(agent.rejected.total(), 0u);
  EXPECT_EQ(leaked.load(), 0);
  EXPECT_EQ(outsider->matchedWriters(), 0);
  std::lock_guard lock(agent.mutex);
  ASSERT_GE(agent.car_x.size(), 50u);
  // From rest at 0.5 m/s^2 for about 5.9 s (one tick of delay), x - x0 is at
  // most a t^2 / 2 = 8.7 m, a little less once it steers after 3 s.
  const double travelled = agent.car_x.back() - agent.car_x.front();
  EXPECT_NEAR(travelled, 0.25 * 5.9 * 5.9, 0.6);

  // The recording holds the same run.
  const auto frames = readRecording(recording);
  ASSERT_TRUE(frames.has_value()) << frames.error();
  int truth_frames = 0, scan_frames = 0;
  for (const auto& f : *frames) {
    truth_frames += f.has_ground_truth();
    scan_frames += f.has_laser_scan();
  }
  EXPECT_GE(truth_frames, 59);
  EXPECT_GE(scan_frames, 50);
}

TEST(AvpWorld, LockstepRunsWithTheSameSeedAndAgentAreIdentical) {
  std::vector<std::vector<std::string>> truths;
  for (int run = 0; run < 2; ++run) {
    const int domain = 142 + run;
    const std::string recording = ::testing::TempDir() + "/lockstep_" + std::to_string(run) + ".rec";
    TestAgent agent(domain);
    ChildProcess world(worldArgs(domain, recording, "4"));
    ASSERT_EQ(world.wait(60s), 0);
    const auto frames = readRecording(recording);
    ASSERT_TRUE(frames.has_value());
    std::vector<std::string> serialized;
    for (const auto& f : *frames) {
      if (f.has_ground_truth()) serialized.push_back(f.SerializeAsString());
    }
    truths.push_back(std::move(serialized));
  }
  ASSERT_GE(truths[0].size(), 59u);
  ASSERT_EQ(truths[0].size(), truths[1].size());
  for (std::size_t i = 0; i < truths[0].size(); ++i) ASSERT_EQ(truths[0][i], truths[1][i]) << "frame " << i;
}

TEST(AvpWorld, EndsCleanlyOnSigtermWithASummary) {
  ChildProcess world({AVP_WORLD, "--domain", "144", "--transport", "udp-loopback", "--clock", "real", "--speed", "4"});
  std::this_thread::sleep_for(1s);
  world.signal(SIGTERM);
  EXPECT_EQ(world.wait(10s), 0);
}

TEST(AvpWorld, RejectsABadMapWithExitCode2) {
  ChildProcess world({AVP_WORLD, "--domain", "141", "--map", AVP_BAD_MAP, "--duration", "1"});
  EXPECT_EQ(world.wait(20s), 2);
}

}  // namespace
}  // namespace avp::sim
