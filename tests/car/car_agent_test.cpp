// The car agent's core (CarAgent) without DDS: its protocol, its faults, and
// one car's whole mission in-process against the simulated world, with the
// parking server's own libraries (ParkingService, CarParkTracking) standing
// in for the server process.
#include <gtest/gtest.h>

#include <set>

#include <fmt/format.h>

#include "avp/car/car_agent.hpp"
#include "avp/parking/car_park_tracking.hpp"
#include "avp/parking/parking_service.hpp"
#include "avp/premises/premises_loader.hpp"
#include "avp/sim/world.hpp"

namespace avp::car {
namespace {

const Premises& defaultMap() {
  static const Premises map = *loadPremisesFile(AVP_DEFAULT_MAP);
  return map;
}

Odometry odometry(const std::string& car, TimeNs stamp) {
  Odometry od;
  od.stamp = stamp;
  od.car_id = car;
  od.tick = static_cast<std::uint64_t>(stamp / fromSeconds(0.02));
  return od;
}

// The service's durability is not what these tests are about.
struct NullJournal final : parking::Journal {
  void append(const proto::JournalEntry&) override {}
  void sync() override {}
};

Diagnostics serverAlive() {
  Diagnostics d;
  d.process_id = "parking_server";
  return d;
}

// The agent has the premises, and its car is in the world at t = 0.
void putInTheWorld(CarAgent& agent) {
  agent.receive(defaultMap());
  agent.receive(odometry(agent.id(), 0));
}

TEST(CarAgent, RequestsAPlaceOnlyOnceItHasThePremisesAndItsCarIsInTheWorld) {
  CarAgent agent("car-1");
  EXPECT_TRUE(agent.step(0).requests.empty()) << "no premises yet";
  agent.receive(defaultMap());
  EXPECT_TRUE(agent.step(fromSeconds(0.02)).requests.empty()) << "the car is not in the world yet";
  agent.receive(odometry("car-2", fromSeconds(0.04)));
  EXPECT_TRUE(agent.step(fromSeconds(0.04)).requests.empty()) << "another car's odometry";
  EXPECT_FALSE(agent.inWorld());
  agent.receive(odometry("car-1", fromSeconds(0.06)));
  const CarAgentOutputs out = agent.step(fromSeconds(0.06), 3);
  EXPECT_TRUE(agent.inWorld());
  ASSERT_EQ(out.requests.size(), 1u);
  EXPECT_EQ(out.requests[0].car_id, "car-1");
  EXPECT_EQ(out.requests[0].kind, RequestKind::kPark);
  ASSERT_TRUE(out.command.has_value());
  EXPECT_EQ(out.command->tick, 3u) << "the command answers the tick";
  EXPECT_LE(out.command->control.acceleration, 0.0) << "with nowhere to go, it holds the car";
  ASSERT_EQ(out.statuses.size(), 1u);
  EXPECT_EQ(out.statuses[0].mission, MissionState::kRequesting);
}

TEST(CarAgent, TakesOnlyTheAssignmentsAddressedToItsCar) {
  CarAgent agent("car-1");
  putInTheWorld(agent);
  const std::uint64_t request = agent.step(0).requests.at(0).request_id;
  Assignment other;
  other.car_id = "car-2";
  other.request_id = request;
  other.place_id = "A01";
  other.itinerary.push_back({Pose2(10.0, 5.0, 0.0), 2.0});
  agent.receive(other);
  agent.step(fromSeconds(0.2));
  EXPECT_EQ(agent.missionState(), MissionState::kRequesting);
  Assignment mine = other;
  mine.car_id = "car-1";
  agent.receive(mine);
  agent.step(fromSeconds(0.4));
  EXPECT_EQ(agent.missionState(), MissionState::kAssigned);
}

// The car has asked for a place at t = 0 and been given one by the parking
// service: its mission is under way.
struct AssignedCar {
  NullJournal journal;
  parking::ParkingService service{defaultMap(), {}, journal};
  CarAgent agent{"car-1"};
  AssignedCar() {
    putInTheWorld(agent);
    agent.receive(serverAlive());
    for (const Assignment& a : service.onRequest(agent.step(0).requests.at(0), 0).assignments) agent.receive(a);
    agent.step(0);  // the server was last heard now
  }
  MissionState missionAt(double t) {
    agent.receive(odometry("car-1", fromSeconds(t)));
    agent.step(fromSeconds(t));
    return agent.missionState();
  }
};

TEST(CarAgent, StopsWhenTheServerFallsSilentAndGoesOnWhenItIsHeardAgain) {
  const CarAgentConfig config;
  AssignedCar car;
  EXPECT_EQ(car.missionAt(config.server_timeout_s - 0.5), MissionState::kAssigned);
  Diagnostics another_car;
  another_car.process_id = "car-7";
  car.agent.receive(another_car);
  EXPECT_EQ(car.missionAt(config.server_timeout_s + 0.5), MissionState::kStopped);
  car.agent.receive(serverAlive());
  EXPECT_EQ(car.missionAt(config.server_timeout_s + 1.0), MissionState::kAssigned);
}

TEST(CarAgent, StopsWhenItsLaserFallsSilent) {
  const CarAgentConfig config;
  AssignedCar car;
  car.agent.receive(LaserScan{.stamp = 0, .car_id = "car-1", .tick = 0, .mount = Pose2(1.5, 0.0, 0.0),
                              .angle_min = -1.0f, .angle_increment = 0.1f, .range_max = 30.0f,
                              .ranges = std::vector<float>(21, 30.0f)});
  EXPECT_EQ(car.missionAt(0.0), MissionState::kAssigned);  // the last scan came now
  EXPECT_EQ(car.missionAt(config.laser_timeout_s - 0.1), MissionState::kAssigned);
  car.agent.receive(serverAlive());
  EXPECT_EQ(car.missionAt(config.laser_timeout_s + 0.1), MissionState::kStopped);
}

// One car's mission, every process's library in one loop at the simulator's
// 20 ms ticks: the world's sensors go to the agent and to the server's
// tracking, the agent's requests and statuses to the service, the
// service's answers and the tracking's moving objects and fixes back to the
// agent a tick later (as over DDS), the agent's commands to the world.
TEST(CarAgent, ParksAndIsRetrievedAmongPedestriansWithoutACollisionInProcess) {
  const Premises& map = defaultMap();
  sim::WorldConfig wc;
  wc.seed = 3;
  wc.car_ids = {"car-1"};
  wc.first_arrival_s = 1.0;
  wc.retrieve_after_s = 5.0;
  wc.collect_after_s = 3.0;
  wc.occupied_places = 12;
  wc.pedestrians.count = 4;
  wc.pedestrians.yield_to_cars = true;
  sim::World world(map, wc);

  NullJournal journal;
  parking::ParkingService service(map, {}, journal);
  parking::MotionPatterns motion;
  parking::CarParkTracking tracking(map, motion);
  CarAgent agent("car-1");
  agent.receive(map);

  std::vector<CarAgent::Input> to_agent;
  std::set<MissionState> missions;
  const auto toAgent = [&](const parking::Effects& fx) {
    for (const Assignment& a : fx.assignments) to_agent.push_back(a);
    for (const CarCommand& c : fx.commands) to_agent.push_back(c);
  };
  const TimeNs tick = fromSeconds(0.02);
  std::optional<VehicleControl> control;
  for (std::uint64_t k = 1; world.now() < fromSeconds(480.0) && !world.allMissionsDone(); ++k) {
    if (control) world.command("car-1", *control);
    world.advanceTo(world.now() + tick);
    const TimeNs now = world.now();
    sim::WorldOutputs sensed = world.takeOutputs();
    for (CarAgent::Input& m : to_agent) agent.receive(std::move(m));
    to_agent.clear();
    for (Odometry& od : sensed.odometry) {
      od.stamp = now;
      od.tick = k;
      agent.receive(od);
    }
    for (LaserScan& s : sensed.scans) {
      s.stamp = now;
      s.tick = k;
      agent.receive(s);
    }
    for (Detections& d : sensed.detections) {
      d.stamp = d.measured = now;
      std::vector<Vec2> vehicles;
      for (const Detection& det : d.detections) {
        if (det.object_class == ObjectClass::kCar || det.object_class == ObjectClass::kAvpCar) {
          vehicles.push_back(det.position);
        }
      }
      if (!vehicles.empty()) toAgent(service.onVehicleDetections(vehicles, now));
      tracking.onDetections(d);
    }
    for (OperatorRequest& r : sensed.operator_requests) {
      r.stamp = now;
      toAgent(service.onOperator(r, now));
    }
    const parking::TrackingOutputs tracked = tracking.publish(now);
    if (tracked.moving) to_agent.push_back(*tracked.moving);
    for (const LocalisationFix& f : tracked.fixes) to_agent.push_back(f);

    const CarAgentOutputs out = agent.step(now, k);
    if (out.command) control = out.command->control;
    for (const ParkingRequest& r : out.requests) toAgent(service.onRequest(r, now));
    for (const CarStatus& s : out.statuses) {
      missions.insert(s.mission);
      tracking.onCarStatus(s);
      toAgent(service.onCarStatus(s, now));
    }
  }
  // Collected, the car sends no more odometry: the agent ends a second later.
  for (TimeNs t = world.now(); t < world.now() + fromSeconds(1.5); t += tick) agent.step(t);
  const auto timelines = world.timelines();
  ASSERT_EQ(timelines.size(), 1u);
  EXPECT_TRUE(timelines[0].parked_s.has_value()) << "not parked by " << toSeconds(world.now()) << " s";
  EXPECT_TRUE(timelines[0].retrieved_s.has_value()) << "not retrieved by " << toSeconds(world.now()) << " s";
  for (MissionState m : {MissionState::kRequesting, MissionState::kDriving, MissionState::kManoeuvring,
                         MissionState::kParked, MissionState::kAtPickup}) {
    EXPECT_TRUE(missions.contains(m)) << "never reported " << toString(m);
  }
  EXPECT_FALSE(missions.contains(MissionState::kFailed));
  EXPECT_TRUE(agent.handedOver()) << "the agent ends once its car is taken away";
  std::string collisions;
  for (const auto& c : world.collisionMonitor().collisions()) {
    collisions += fmt::format("[{:.2f} s: {} at {:.2f} m/s] ", toSeconds(c.onset), c.other_id, c.relative_speed);
  }
  EXPECT_TRUE(collisions.empty()) << collisions;
}

}  // namespace
}  // namespace avp::car
