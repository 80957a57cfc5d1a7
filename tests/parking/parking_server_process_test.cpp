// parking_server over DDS with test clients (not the car agent). Domains 150..169.
#include <atomic>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <thread>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "made.hpp"

#include "eventually.hpp"
#include "avp/dds/conversion.hpp"
#include "avp/dds/reader.hpp"
#include "avp/dds/writer.hpp"
#include "avp/util/child_process.hpp"
#include "avp/parking/motion_patterns.hpp"

namespace avp::parking {
namespace {

using namespace std::chrono_literals;
using avp::test::eventually;

using avp::test::made;

std::string stateDir(const std::string& name) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / fmt::format("parking_{}", name);
  std::filesystem::remove_all(dir);
  return dir.string();
}

// The test clients are not cars that drive: every request is answered at
// once (no traffic control; the service's tests cover it).
ChildProcess startServer(int domain, const std::string& state_dir, const std::string& map = "default.textproto") {
  return ChildProcess({AVP_PARKING_SERVER, "--domain", std::to_string(domain), "--transport", "udp-loopback",
                       "--state-dir", state_dir, "--map", std::string(AVP_MAPS_DIR) + "/" + map, "--log-level", "warn",
                       "--max-moving-cars", "0"});
}

// One participant speaking for several cars.
struct Client {
  explicit Client(int domain) {
    dds::ParticipantOptions o;
    o.domain_id = domain;
    o.transport = dds::TransportProfile::kUdpLoopback;
    o.name = "test_client";
    p = std::move(*dds::Participant::create(o));
    requests = made(dds::Writer<avp_msg::ParkingRequest>::create(*p, dds::topics::kRequest));
    status = made(dds::Writer<avp_msg::CarStatus>::create(*p, dds::topics::kCarStatus));
    assignments = made(dds::Reader<avp_msg::Assignment>::create(
        *p, dds::topics::kAssignment,
        {.on_sample = dds::validated<avp_msg::Assignment>("assignment", rejected, nullptr,
                                                          [this](const Assignment& a, const dds::SampleMeta&) {
                                                            std::lock_guard lock(mutex);
                                                            answers[a.car_id] = a;
                                                          })}));
    places = made(dds::Reader<avp_msg::PlaceStatus>::create(
        *p, dds::topics::kPlaces,
        {.on_sample = dds::validated<avp_msg::PlaceStatus>("places", rejected, nullptr,
                                                           [this](const PlaceStatus& s, const dds::SampleMeta&) {
                                                             std::lock_guard lock(mutex);
                                                             place_states[s.place_id] = s;
                                                           })}));
    premises = made(dds::Reader<avp_msg::Premises>::create(
        *p, dds::topics::kPremises,
        {.on_sample = dds::validated<avp_msg::Premises>("premises", rejected, nullptr,
                                                        [this](const Premises& m, const dds::SampleMeta&) {
                                                          std::lock_guard lock(mutex);
                                                          premises_places = m.places.size();
                                                        })}));
    diagnostics = made(dds::Reader<avp_msg::Diagnostics>::create(
        *p, dds::topics::kDiagnostics,
        {.on_sample = dds::validated<avp_msg::Diagnostics>("diagnostics", rejected, nullptr,
                                                           [this](const Diagnostics& d, const dds::SampleMeta&) {
                                                             std::lock_guard lock(mutex);
                                                             last_diagnostics = d;
                                                           })}));
  }

  void request(const std::string& car, std::uint64_t id) {
    requests->write(dds::toIdl(ParkingRequest{1, car, id, RequestKind::kPark, VehicleParams{}}));
  }
  std::optional<Assignment> answer(const std::string& car) {
    std::lock_guard lock(mutex);
    const auto it = answers.find(car);
    return it == answers.end() ? std::nullopt : std::optional<Assignment>(it->second);
  }
  // Requests until answered (a request written before discovery completes is lost).
  bool requestUntilAnswered(const std::vector<std::string>& cars, std::uint64_t id, std::chrono::seconds timeout) {
    return eventually([&] {
      bool all = true;
      for (const auto& car : cars) {
        const auto a = answer(car);
        if (!a || a->request_id != id) {
          request(car, id);
          all = false;
        }
      }
      if (!all) std::this_thread::sleep_for(200ms);
      return all;
    }, timeout);
  }
  std::uint64_t counter(const std::string& name) {
    std::lock_guard lock(mutex);
    if (!last_diagnostics) return 0;
    const auto it = last_diagnostics->counters.find(name);
    return it == last_diagnostics->counters.end() ? 0 : it->second;
  }

  std::unique_ptr<dds::Participant> p;
  RejectionCounters rejected;
  std::mutex mutex;
  std::map<std::string, Assignment> answers;
  std::map<std::string, PlaceStatus> place_states;
  std::size_t premises_places = 0;
  std::optional<Diagnostics> last_diagnostics;
  std::unique_ptr<dds::Writer<avp_msg::ParkingRequest>> requests;
  std::unique_ptr<dds::Writer<avp_msg::CarStatus>> status;
  std::unique_ptr<dds::Reader<avp_msg::Assignment>> assignments;
  std::unique_ptr<dds::Reader<avp_msg::PlaceStatus>> places;
  std::unique_ptr<dds::Reader<avp_msg::Premises>> premises;
  std::unique_ptr<dds::Reader<avp_msg::Diagnostics>> diagnostics;
};

std::vector<std::string> carIds(int first, int count) {
  std::vector<std::string> ids;
  for (int i = first; i < first + count; ++i) ids.push_back(fmt::format("car-{:02d}", i));
  return ids;
}

TEST(ParkingServerProcess, ThirtyCarsAtOnceGetThirtyDistinctPlaces) {
  constexpr int kDomain = 150;
  auto server = startServer(kDomain, stateDir("thirty"));
  std::vector<std::unique_ptr<Client>> clients;
  for (int c = 0; c < 3; ++c) clients.push_back(std::make_unique<Client>(kDomain));
  std::vector<std::thread> threads;
  std::atomic<int> answered{0};
  for (int c = 0; c < 3; ++c) {
    threads.emplace_back([&, c] { answered += clients[c]->requestUntilAnswered(carIds(c * 10, 10), 1, 20s); });
  }
  for (auto& t : threads) t.join();
  ASSERT_EQ(answered.load(), 3);
  std::set<std::string> places;
  for (int c = 0; c < 3; ++c) {
    for (const auto& car : carIds(c * 10, 10)) {
      const auto a = clients[c]->answer(car);
      ASSERT_TRUE(a.has_value());
      EXPECT_EQ(a->kind, AssignmentKind::kPlace) << car;
      places.insert(a->place_id);
    }
  }
  EXPECT_EQ(places.size(), 30u) << "no place given twice";
}

TEST(ParkingServerProcess, BeyondCapacityIsFullAndALateCarSeesMapAndPlaces) {
  constexpr int kDomain = 151;
  auto server = startServer(kDomain, stateDir("full"), "small.textproto");
  Client client(kDomain);
  const auto cars = carIds(1, 6);
  ASSERT_TRUE(client.requestUntilAnswered(cars, 1, 20s));
  int given = 0, full = 0;
  for (const auto& car : cars) {
    const auto a = client.answer(car);
    given += a->kind == AssignmentKind::kPlace;
    full += a->kind == AssignmentKind::kRefusal && a->refusal_reason == RefusalReason::kFull;
  }
  EXPECT_EQ(given, 4);
  EXPECT_EQ(full, 2);
  // A car that joins now gets the premises and every place's state (TRANSIENT_LOCAL).
  Client late(kDomain);
  EXPECT_TRUE(eventually([&] {
    std::lock_guard lock(late.mutex);
    return late.premises_places == 4 && late.place_states.size() == 4;
  }, 10s));
  std::lock_guard lock(late.mutex);
  for (const auto& [id, s] : late.place_states) EXPECT_EQ(s.state, PlaceState::kReserved) << id;
}

TEST(ParkingServerProcess, BadInputIsRejectedAndCountedAndOthersAreStillServed) {
  constexpr int kDomain = 152;
  auto server = startServer(kDomain, stateDir("bad"));
  Client client(kDomain);
  ASSERT_TRUE(client.requestUntilAnswered({"car-ok"}, 1, 20s));
  CarStatus s;
  s.car_id = "car-ok";
  s.state.state = {10, 8, 0, 0, 0};
  auto nan = dds::toIdl(s);
  nan.state().x(std::nan(""));
  auto unknown_place = dds::toIdl(s);
  unknown_place.place_id("Z99");
  auto huge = dds::toIdl(s);
  huge.trajectory().resize(avp_msg::MAX_TRAJECTORY_STATES + 100);
  auto bad_request = dds::toIdl(ParkingRequest{1, "car-x", 1, RequestKind::kPark, VehicleParams{}});
  bad_request.header().protocol_version(99);
  auto outside = dds::toIdl(s);
  outside.state().x(1000.0);
  EXPECT_TRUE(eventually([&] {
    client.status->write(nan);
    client.status->write(unknown_place);
    client.status->write(huge);
    client.status->write(outside);
    client.requests->write(bad_request);
    std::this_thread::sleep_for(200ms);
    return client.counter("rejected.non_finite") > 0 && client.counter("rejected.unknown_id") > 0 &&
           client.counter("rejected.oversized") > 0 && client.counter("rejected.unknown_version") > 0 &&
           client.counter("rejected.out_of_map") > 0;
  }, 15s)) << "the server's diagnostics did not count every kind of bad input";
  // And it still serves the others.
  ASSERT_TRUE(client.requestUntilAnswered({"car-after"}, 1, 10s));
  EXPECT_EQ(client.answer("car-after")->kind, AssignmentKind::kPlace);
  // The bad request names a car without an answer: it is told why.
  ASSERT_TRUE(eventually([&] { return client.answer("car-x").has_value(); }, 5s));
  EXPECT_EQ(client.answer("car-x")->refusal_reason, RefusalReason::kInvalidRequest);
  EXPECT_NE(client.answer("car-x")->refusal_text.find("unknown_version"), std::string::npos);
  // A bad request in the name of a car that has an answer does not replace it.
  const Assignment before = *client.answer("car-ok");
  auto forged = dds::toIdl(ParkingRequest{1, "car-ok", 7, RequestKind::kPark, VehicleParams{}});
  forged.vehicle().width(std::nan(""));
  client.requests->write(forged);
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(client.answer("car-ok")->revision, before.revision);
  EXPECT_EQ(client.answer("car-ok")->place_id, before.place_id);
}

TEST(ParkingServerProcess, ACarWhoseStatusStopsIsMarkedUnresponsive) {
  constexpr int kDomain = 153;
  auto server = startServer(kDomain, stateDir("silent"));
  Client client(kDomain);
  ASSERT_TRUE(client.requestUntilAnswered({"car-1"}, 1, 20s));
  CarStatus s;
  s.car_id = "car-1";
  s.state.state = {5, 8.55, 0, 0, 0};
  s.mission = MissionState::kDriving;
  for (int i = 0; i < 10; ++i) {
    client.status->write(dds::toIdl(s));
    std::this_thread::sleep_for(100ms);
  }
  // Silence: after the 2 s lease the server says so in its diagnostics.
  EXPECT_TRUE(eventually([&] {
    std::lock_guard lock(client.mutex);
    return client.last_diagnostics && client.last_diagnostics->health == Health::kDegraded &&
           client.last_diagnostics->counters.contains("cars_unresponsive");
  }, 10s));
  EXPECT_GT(client.counter("deadline_missed.car_status"), 0u);
  // Its place stays held, and the places topic says its holder is silent.
  std::lock_guard lock(client.mutex);
  const PlaceStatus& place = client.place_states.at(client.answers.at("car-1").place_id);
  EXPECT_EQ(place.state, PlaceState::kReserved);
  EXPECT_TRUE(place.car_unresponsive);
}

TEST(ParkingServerProcess, TracksAWalkerFromTheInfrastructureDetections) {
  constexpr int kDomain = 157;
  auto server = startServer(kDomain, stateDir("tracking"));
  Client client(kDomain);
  auto detections = made(dds::Writer<avp_msg::Detections>::create(*client.p, dds::topics::kSimDetections));
  std::mutex mutex;
  std::optional<MovingObjects> last;
  auto moving = made(dds::Reader<avp_msg::MovingObjects>::create(
      *client.p, dds::topics::kMovingObjects,
      {.on_sample = dds::validated<avp_msg::MovingObjects>("moving_objects", client.rejected, nullptr,
                                                           [&](const MovingObjects& m, const dds::SampleMeta&) {
                                                             std::lock_guard lock(mutex);
                                                             last = m;
                                                           })}));
  ASSERT_TRUE(client.requestUntilAnswered({"car-1"}, 1, 20s)) << "the server is up";
  // A walker at (1.0, 0.5) m/s in aisle 1, seen by the west camera at 10 Hz,
  // and a false alarm once, elsewhere in its view.
  const Vec2 start(12, 6), v(1.0, 0.5);
  for (int k = 0; k < 40; ++k) {
    const TimeNs t = k * 100'000'000LL;
    Detections d{t, "cam-aisle-1-west", 0, t, {{ObjectClass::kPedestrian, start + toSeconds(t) * v, 0.01 * Eigen::Matrix2d::Identity()}}};
    if (k == 10) d.detections.push_back({ObjectClass::kPedestrian, {30, 12}, 0.01 * Eigen::Matrix2d::Identity()});
    detections->write(dds::toIdl(d));
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_TRUE(eventually([&] {
    std::lock_guard lock(mutex);
    return last && !last->objects.empty();
  }, 10s));
  std::lock_guard lock(mutex);
  ASSERT_EQ(last->objects.size(), 1u) << "one confirmed track: the false alarm never is";
  const MovingObject& o = last->objects.front();
  EXPECT_EQ(o.object_class, ObjectClass::kPedestrian);
  EXPECT_LT((o.velocity - v).norm(), 0.3);
  EXPECT_LT((o.pose.translation() - (start + 3.9 * v)).norm(), 0.5);
  ASSERT_EQ(o.prediction.size(), 10u);
  EXPECT_LT((o.prediction.back().position - (o.pose.translation() + 5.0 * o.velocity)).norm(), 1e-6);
  EXPECT_GT(o.prediction.back().spread, o.prediction.front().spread) << "the spread grows";
}

// A walker east from (12, 6) at 1.2 m/s for 4 m, then north 6 m.
FinishedTrajectory turningWalk(std::uint32_t id, double lateral) {
  FinishedTrajectory f{id, ObjectClass::kPedestrian, TrajectoryEnd::kStopped, {}};
  double t = 0.0;
  for (double s = 0.0; s <= 10.0; s += 0.12, t += 0.1) {
    f.points.push_back({fromSeconds(t), s <= 4.0 ? Vec2(12.0 + s, 6.0 + lateral) : Vec2(16.0 + lateral, 6.0 + (s - 4.0))});
  }
  return f;
}

struct MovingObjectsListener {
  MovingObjectsListener(Client& client)
      : reader(made(dds::Reader<avp_msg::MovingObjects>::create(
            *client.p, dds::topics::kMovingObjects,
            {.on_sample = dds::validated<avp_msg::MovingObjects>("moving_objects", client.rejected, nullptr,
                                                                 [this](const MovingObjects& m, const dds::SampleMeta&) {
                                                                   std::lock_guard lock(mutex);
                                                                   last = m;
                                                                 })}))) {}
  std::optional<MovingObjects> latest() {
    std::lock_guard lock(mutex);
    return last;
  }
  std::mutex mutex;
  std::optional<MovingObjects> last;
  std::unique_ptr<dds::Reader<avp_msg::MovingObjects>> reader;
};

// A pedestrian seen by the west camera of aisle 1 at 10 Hz from `from`, at
// `v`, for `walk_s`, then standing for `stand_s`; stamps from `t0`.
void sendWalker(dds::Writer<avp_msg::Detections>& writer, const Vec2& from, const Vec2& v, double walk_s, double stand_s,
                TimeNs t0 = 0) {
  for (int k = 0; k * 0.1 <= walk_s + stand_s + 1e-9; ++k) {
    const double t = 0.1 * k;
    const TimeNs stamp = t0 + fromSeconds(t);
    const Vec2 p = from + std::min(t, walk_s) * v;
    writer.write(dds::toIdl(Detections{stamp, "cam-aisle-1-west", 0, stamp,
                                       {{ObjectClass::kPedestrian, p, 0.01 * Eigen::Matrix2d::Identity()}}}));
    std::this_thread::sleep_for(30ms);
  }
}

TEST(ParkingServerProcess, LoadsItsLearntMotionPatternsAndPredictsAlongThem) {
  constexpr int kDomain = 158;
  const auto dir = stateDir("motion_load");
  std::filesystem::create_directories(dir);
  MotionPatterns learnt;
  for (std::uint32_t k = 0; k < 40; ++k) learnt.learn(turningWalk(k, 0.05 * (static_cast<double>(k % 9) - 4.0)));
  ASSERT_TRUE(learnt.save(std::filesystem::path(dir) / "motion_patterns.pb"));
  auto server = startServer(kDomain, dir);
  Client client(kDomain);
  MovingObjectsListener moving(client);
  auto detections = made(dds::Writer<avp_msg::Detections>::create(*client.p, dds::topics::kSimDetections));
  ASSERT_TRUE(client.requestUntilAnswered({"car-1"}, 1, 20s)) << "the server is up";
  sendWalker(*detections, {12, 6}, {1.2, 0}, 2.0, 0.0);  // to 1.6 m before the corner
  ASSERT_TRUE(eventually([&] {
    const auto m = moving.latest();
    return m && m->objects.size() == 1 && !m->objects.front().goals.empty();
  }, 10s)) << "the loaded model gives the walker goals";
  const MovingObject o = moving.latest()->objects.front();
  EXPECT_TRUE(o.goals.front().first.starts_with("pedestrian-goal-")) << o.goals.front().first;
  EXPECT_GT(o.goals.front().second, 0.8);
  ASSERT_EQ(o.prediction.size(), 10u);
  // Round the learnt corner (constant velocity would be near (21, 6)).
  const Vec2 last = o.prediction.back().position;
  EXPECT_NEAR(last.x(), 16.0, 0.8) << last.transpose();
  EXPECT_GT(last.y(), 8.5) << last.transpose();
  EXPECT_TRUE(eventually([&] { return client.counter("motion.learnt_pedestrian_trajectories") == 40; }, 5s));
}

TEST(ParkingServerProcess, LearnsAFinishedWalkAndSavesItAndSetsAnUnreadableModelAside) {
  constexpr int kDomain = 159;
  const auto dir = stateDir("motion_learn");
  std::filesystem::create_directories(dir);
  const auto file = std::filesystem::path(dir) / "motion_patterns.pb";
  std::ofstream(file) << "not a model";
  auto server = startServer(kDomain, dir);
  Client client(kDomain);
  auto detections = made(dds::Writer<avp_msg::Detections>::create(*client.p, dds::topics::kSimDetections));
  ASSERT_TRUE(client.requestUntilAnswered({"car-1"}, 1, 20s)) << "an unreadable model does not stop the server";
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(dir) / "motion_patterns.pb.unreadable"));
  // Walks 3 s, then stands: after 5 s standing its trajectory has ended.
  sendWalker(*detections, {12, 6}, {1.0, 0.5}, 3.0, 6.5);
  ASSERT_TRUE(eventually([&] { return client.counter("motion.learnt_pedestrian_trajectories") == 1; }, 10s));
  server.signal(SIGTERM);
  ASSERT_EQ(server.wait(20s), 0);
  MotionPatterns saved;
  ASSERT_TRUE(saved.load(file)) << "saved at shutdown";
  EXPECT_EQ(saved.model(ObjectClass::kPedestrian)->learnt(), 1u);
  EXPECT_EQ(saved.model(ObjectClass::kCar)->learnt(), 0u);
}

TEST(ParkingServerProcess, KilledMidStreamAndRestartedItKeepsEveryAcknowledgedAssignment) {
  constexpr int kDomain = 154;
  const std::string dir = stateDir("kill");
  std::map<std::string, Assignment> acknowledged;
  {
    auto server = startServer(kDomain, dir);
    Client client(kDomain);
    ASSERT_TRUE(client.requestUntilAnswered(carIds(0, 5), 1, 20s));
    // A stream of requests, and SIGKILL in the middle of it.
    for (const auto& car : carIds(5, 20)) client.request(car, 1);
    std::this_thread::sleep_for(30ms);
    server.signal(SIGKILL);
    server.wait(5s);
    std::this_thread::sleep_for(200ms);
    std::lock_guard lock(client.mutex);
    acknowledged = client.answers;
  }
  ASSERT_GE(acknowledged.size(), 5u);
  auto server = startServer(kDomain, dir);
  Client after(kDomain);
  // The restarted server republishes its state: every answer seen before the kill is there, unchanged,
  // and so is its place's holder. Assignments and places are two topics: wait for both.
  const auto republished = [&] {
    for (const auto& [car, a] : acknowledged)
      if (!after.answers.contains(car) || !after.place_states.contains(a.place_id)) return false;
    return true;
  };
  EXPECT_TRUE(eventually([&] {
    std::lock_guard lock(after.mutex);
    return republished();
  }, 15s));
  std::lock_guard lock(after.mutex);
  for (const auto& [car, a] : acknowledged) {
    ASSERT_TRUE(after.answers.contains(car)) << car << " was acknowledged before the kill but is gone";
    EXPECT_EQ(after.answers.at(car).place_id, a.place_id) << car;
    EXPECT_EQ(after.answers.at(car).revision, a.revision) << car;
    ASSERT_TRUE(after.place_states.contains(a.place_id)) << a.place_id << " not republished";
    EXPECT_EQ(after.place_states.at(a.place_id).car_id, car);
  }
}

TEST(ParkingServerProcess, HasNoReaderOnTheGroundTruth) {
  // Through discovery: a ground-truth writer here is matched by this test's
  // own partition reader, and by no reader of the parking server.
  constexpr int kDomain = 156;
  auto server = startServer(kDomain, stateDir("truth"));
  Client client(kDomain);
  ASSERT_TRUE(client.requestUntilAnswered({"car-1"}, 1, 20s)) << "the server is up and discovered";
  auto truth_writer = made(dds::Writer<avp_msg::GroundTruth>::create(*client.p, dds::topics::kSimGroundTruth));
  auto truth_reader = made(dds::Reader<avp_msg::GroundTruth>::create(
      *client.p, dds::topics::kSimGroundTruth, {.on_sample = [](const avp_msg::GroundTruth&, const dds::SampleMeta&) {}}));
  // The server's readers of the same participant set (sim/detections) match a writer of ours, so discovery has run.
  auto detections = made(dds::Writer<avp_msg::Detections>::create(*client.p, dds::topics::kSimDetections));
  ASSERT_TRUE(detections->waitForReaders(1, 10s));
  ASSERT_TRUE(truth_writer->waitForReaders(1, 10s));
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(truth_writer->matchedReaders(), 1) << "only the test's own partition reader";
}

TEST(ParkingServerProcess, ACorruptJournalStopsTheStartWithAClearMessage) {
  const std::string dir = stateDir("corrupt");
  std::filesystem::create_directories(dir);
  {
    std::ofstream out(std::filesystem::path(dir) / "journal.log", std::ios::binary);
    const char garbage[] = "\x10\x00\x00\x00\x01\x02\x03\x04this is not a journal record at all";
    out.write(garbage, sizeof garbage - 1);
  }
  auto server = startServer(155, dir);
  EXPECT_EQ(server.wait(10s), 3);
}

}  // namespace
}  // namespace avp::parking
