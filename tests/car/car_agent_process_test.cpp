// The car agent as a process, with the simulator and the parking server as
// processes, over loopback DDS in lockstep; this test watches (car status,
// collisions, diagnostics, ground truth) and, where a test needs it, speaks
// as the operator or as a faulty fix source. Domain ids 170..179.
#include <atomic>
#include <filesystem>
#include <mutex>
#include <set>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "made.hpp"

#include "eventually.hpp"
#include "time_scale.hpp"
#include "avp/dds/conversion.hpp"
#include "avp/dds/reader.hpp"
#include "avp/dds/writer.hpp"
#include "avp/util/child_process.hpp"

namespace avp::car {
namespace {

using namespace std::chrono_literals;
using avp::test::eventually;

using avp::test::made;
using avp::test::scaled;

// The three processes of one run.
struct Processes {
  Processes(int domain, const std::string& name, std::vector<std::string> world_args) {
    const std::string d = std::to_string(domain);
    const auto dir = std::filesystem::path(::testing::TempDir()) / fmt::format("car_agent_{}", name);
    std::filesystem::remove_all(dir);
    server.emplace(std::vector<std::string>{AVP_PARKING_SERVER, "--domain", d, "--transport", "udp-loopback", "--clock",
                                            "lockstep", "--state-dir", (dir / "state").string(), "--log-level", "warn"});
    // The car's log (info) tells what it did when a test fails.
    car.emplace(std::vector<std::string>{AVP_CAR_AGENT, "--domain", d, "--transport", "udp-loopback", "--id", "car-1",
                                         "--log-level", "info"});
    std::vector<std::string> world_argv{AVP_WORLD,      "--domain", d, "--transport", "udp-loopback", "--expect", "2",
                                   "--cars",       "1",        "--first-arrival", "6", "--progress", "1000",
                                   "--log-level",  "warn"};
    world_argv.insert(world_argv.end(), world_args.begin(), world_args.end());
    world.emplace(world_argv);
  }
  std::optional<ChildProcess> server, car, world;
};

// What the test sees of a run.
struct Observer {
  explicit Observer(int domain) {
    dds::ParticipantOptions o;
    o.domain_id = domain;
    o.transport = dds::TransportProfile::kUdpLoopback;
    o.name = "test_observer";
    p = std::move(*dds::Participant::create(o));
    status = made(dds::Reader<avp_msg::CarStatus>::create(
        *p, dds::topics::kCarStatus,
        {.on_sample = dds::validated<avp_msg::CarStatus>("status", rejected, nullptr,
                                                         [this](const CarStatus& s, const dds::SampleMeta&) {
                                                           std::lock_guard lock(mutex);
                                                           missions.insert(s.mission);
                                                           last_status = s;
                                                         })}));
    collisions = made(dds::Reader<avp_msg::CollisionEvent>::create(
        *p, dds::topics::kSimCollision,
        {.on_sample = dds::validated<avp_msg::CollisionEvent>("collision", rejected, nullptr,
                                                              [this](const CollisionEvent& c, const dds::SampleMeta&) {
                                                                std::lock_guard lock(mutex);
                                                                collision_events.push_back(c);
                                                              })}));
    diagnostics = made(dds::Reader<avp_msg::Diagnostics>::create(
        *p, dds::topics::kDiagnostics,
        {.on_sample = dds::validated<avp_msg::Diagnostics>("diagnostics", rejected, nullptr,
                                                           [this](const Diagnostics& d, const dds::SampleMeta&) {
                                                             if (d.process_id != "car-1") return;
                                                             std::lock_guard lock(mutex);
                                                             if (!d.detail.empty()) details.insert(d.detail);
                                                             car_diagnostics = d;
                                                           })}));
    truth = made(dds::Reader<avp_msg::GroundTruth>::create(
        *p, dds::topics::kSimGroundTruth,
        {.on_sample = dds::validated<avp_msg::GroundTruth>("truth", rejected, nullptr,
                                                           [this](const GroundTruth& g, const dds::SampleMeta&) {
                                                             for (const TruthObject& t : g.objects) {
                                                               if (t.id != "car-1") continue;
                                                               std::lock_guard lock(mutex);
                                                               car_truth = t;
                                                               truth_stamp = g.stamp;
                                                               if (on_truth) on_truth(t, g.stamp);
                                                             }
                                                           })}));
  }

  // Set under the mutex: the truth's reader calls it on its own thread.
  void onTruth(std::function<void(const TruthObject&, TimeNs)> f) {
    std::lock_guard lock(mutex);
    on_truth = std::move(f);
  }
  bool saw(MissionState m) {
    std::lock_guard lock(mutex);
    return missions.contains(m);
  }
  std::size_t collisionCount() {
    std::lock_guard lock(mutex);
    return collision_events.size();
  }
  std::string describeCollisions() {
    std::lock_guard lock(mutex);
    std::string out;
    for (const CollisionEvent& c : collision_events) {
      out += fmt::format("[{:.2f} s: {} {} at {:.2f} m/s{}] ", toSeconds(c.stamp), c.other_kind, c.other_id,
                         c.relative_speed, c.passive ? ", passive" : "");
    }
    return out;
  }

  std::unique_ptr<dds::Participant> p;
  RejectionCounters rejected;
  std::mutex mutex;
  std::set<MissionState> missions;
  std::optional<CarStatus> last_status;
  std::vector<CollisionEvent> collision_events;
  std::set<std::string> details;
  std::optional<Diagnostics> car_diagnostics;
  std::optional<TruthObject> car_truth;
  TimeNs truth_stamp = 0;
  std::function<void(const TruthObject&, TimeNs)> on_truth;  // called under the mutex
  std::unique_ptr<dds::Reader<avp_msg::CarStatus>> status;
  std::unique_ptr<dds::Reader<avp_msg::CollisionEvent>> collisions;
  std::unique_ptr<dds::Reader<avp_msg::Diagnostics>> diagnostics;
  std::unique_ptr<dds::Reader<avp_msg::GroundTruth>> truth;
};

TEST(CarAgentProcess, ParksAndIsRetrievedAmongPedestriansWithoutACollision) {
  constexpr int kDomain = 170;
  Observer watch(kDomain);
  Processes run(kDomain, "mission",
          {"--pedestrians", "4", "--pedestrians-yield", "--occupied-places", "12", "--retrieve-after", "5", "--seed",
           "3", "--duration", "480", "--until-done"});
  // The world ends once the car has been collected at the pick-up zone (a
  // parking takes 15 to 120 simulated seconds: runs are not bit-reproducible).
  EXPECT_EQ(run.world->wait(scaled(280s)), 0);
  EXPECT_TRUE(watch.saw(MissionState::kRequesting));
  EXPECT_TRUE(watch.saw(MissionState::kDriving));
  EXPECT_TRUE(watch.saw(MissionState::kManoeuvring));
  EXPECT_TRUE(watch.saw(MissionState::kParked));
  EXPECT_TRUE(watch.saw(MissionState::kAtPickup));
  EXPECT_FALSE(watch.saw(MissionState::kFailed));
  EXPECT_EQ(watch.collisionCount(), 0u) << watch.describeCollisions();
}

// A second fix source, 1.5 m off: the ground truth's car, moved, as if a
// camera had been knocked out of calibration; now and then it sends garbage.
TEST(CarAgentProcess, BiasedFixesAreFlaggedUnreliableAndTheCarStillParks) {
  constexpr int kDomain = 171;
  Observer watch(kDomain);
  auto fixes = made(dds::Writer<avp_msg::LocalisationFix>::create(*watch.p, dds::topics::kLocalisationFix));
  TimeNs last_fix = 0;
  int sent = 0;
  watch.onTruth([&](const TruthObject& car, TimeNs stamp) {
    if (stamp - last_fix < fromSeconds(0.2)) return;
    last_fix = stamp;
    LocalisationFix f;
    f.stamp = stamp;
    f.car_id = "car-1";
    f.measured = stamp;
    f.pose = Pose2(car.footprint.pose().x() + 1.5, car.footprint.pose().y(), 0.0);
    f.covariance = Eigen::Vector3d(0.05 * 0.05, 0.05 * 0.05, 1e4).asDiagonal();
    f.source = "knocked-camera";
    fixes->write(dds::toIdl(f));
    // And now and then a broken one: counted, never a crash.
    if (++sent % 25 == 0) {
      f.pose = Pose2(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0);
      fixes->write(dds::toIdl(f));
    }
  });
  // 300 simulated s: the first swing into A01 often ends in A02, and the
  // retry (out to the manoeuvre's start and in again) takes a minute; in 1
  // of 12 runs of 150 s the car had not parked yet.
  Processes run(kDomain, "biased", {"--pedestrians", "0", "--occupied-places", "8", "--seed", "5", "--duration", "300"});
  EXPECT_EQ(run.world->wait(scaled(240s)), 0);
  watch.onTruth(nullptr);
  EXPECT_TRUE(watch.saw(MissionState::kParked));
  EXPECT_EQ(watch.collisionCount(), 0u) << watch.describeCollisions();
  std::lock_guard lock(watch.mutex);
  const bool reported = std::any_of(watch.details.begin(), watch.details.end(), [](const std::string& d) {
    return d.find("localisation input 'knocked-camera' unreliable") != std::string::npos;
  });
  EXPECT_TRUE(reported);
  ASSERT_TRUE(watch.car_diagnostics);
  EXPECT_GT(watch.car_diagnostics->counters["fixes.fused"], 0u);  // the car park's own fixes still count
  std::uint64_t rejected = 0;
  for (const auto& [name, n] : watch.car_diagnostics->counters) {
    if (name.starts_with("rejected.")) rejected += n;
  }
  EXPECT_GT(rejected, 0u);
}

TEST(CarAgentProcess, AStopStopsTheCarWithinItsBrakingDistanceAndRunResumes) {
  constexpr int kDomain = 172;
  Observer watch(kDomain);
  auto operator_writer = made(dds::Writer<avp_msg::OperatorRequest>::create(*watch.p, dds::topics::kOperator));
  Processes run(kDomain, "stop", {"--pedestrians", "0", "--occupied-places", "8", "--seed", "7", "--duration", "200"});
  // Driving, and fast enough for the braking distance to mean something.
  ASSERT_TRUE(eventually(
      [&] {
        std::lock_guard lock(watch.mutex);
        return watch.car_truth && watch.car_truth->velocity.norm() > 1.2;
      },
      scaled(120s)));
  double speed = 0.0;
  Vec2 at = Vec2::Zero();
  {
    std::lock_guard lock(watch.mutex);
    speed = watch.car_truth->velocity.norm();
    at = watch.car_truth->pose.translation();
  }
  OperatorRequest stop;
  stop.operator_id = "test";
  stop.request_id = 1;
  stop.action = OperatorAction::kOperationStop;
  stop.reason = "test stop";
  operator_writer->write(dds::toIdl(stop));
  ASSERT_TRUE(eventually(
      [&] {
        std::lock_guard lock(watch.mutex);
        return watch.last_status && watch.last_status->mission == MissionState::kStopped &&
               watch.car_truth->velocity.norm() < 0.05;
      },
      scaled(60s)));
  double travelled = 0.0;
  {
    std::lock_guard lock(watch.mutex);
    travelled = (watch.car_truth->pose.translation() - at).norm();
    EXPECT_EQ(watch.last_status->reason, "test stop");
  }
  // v^2 / (2 |a_min|) at 2 m/s^2, plus what the car covers while the stop
  // travels (operator -> server -> car, a few ticks) and ground truth's 0.1 s.
  const double braking = speed * speed / (2.0 * 2.0);
  EXPECT_LT(travelled, braking + 0.4 * speed + 0.2) << "at " << speed << " m/s";
  // It stays stopped.
  std::this_thread::sleep_for(2s);
  {
    std::lock_guard lock(watch.mutex);
    EXPECT_LT(watch.car_truth->velocity.norm(), 0.05);
  }
  OperatorRequest resume = stop;
  resume.request_id = 2;
  resume.action = OperatorAction::kOperationResume;
  operator_writer->write(dds::toIdl(resume));
  EXPECT_TRUE(eventually([&] { return watch.saw(MissionState::kParked); }, scaled(150s)));
  EXPECT_EQ(watch.collisionCount(), 0u) << watch.describeCollisions();
}

}  // namespace
}  // namespace avp::car
