#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "avp/premises/premises_loader.hpp"
#include "avp/sim/collision_monitor.hpp"
#include "avp/sim/pedestrians.hpp"
#include "avp/sim/world.hpp"

namespace avp::sim {
namespace {

const Premises& defaultMap() {
  static const Premises premises = *loadPremisesFile(std::string(AVP_MAPS_DIR) + "/default.textproto");
  return premises;
}

TEST(SimCar, FollowsItsCommandAsTheClosedForm) {
  VehicleParams params;
  SimCar car("car-1", params, {0, 0, 0, 0, 0}, fromSeconds(0.3));
  // a = 1 from rest for 1 s, commands renewed every 100 ms: x = a t^2 / 2.
  for (int i = 0; i < 100; ++i) {
    if (i % 10 == 0) car.command({1.0, 0.0}, fromSeconds(i * 0.01));
    car.step(fromSeconds(i * 0.01), 0.01);
  }
  EXPECT_NEAR(car.state().x, 0.5, 1e-9);
  EXPECT_NEAR(car.state().speed, 1.0, 1e-9);
}

TEST(SimCar, StaleCommandBrakesTheCarToAStop) {
  VehicleParams params;
  params.max_deceleration = 2.0;
  SimCar car("car-1", params, {0, 0, 0, 2.0, 0}, fromSeconds(0.3));
  car.command({0.0, 0.0}, 0);  // keep 2 m/s, then silence
  TimeNs t = 0;
  for (; t < fromSeconds(3.0); t += fromSeconds(0.01)) car.step(t, 0.01);
  // 2 m/s for the 0.3 s of the timeout (the step at exactly 0.3 s still obeys),
  // then braking: v^2 / 2a = 1 m.
  EXPECT_NEAR(car.state().x, 2.0 * 0.31 + 1.0, 1e-6);
  EXPECT_EQ(car.state().speed, 0.0);
  EXPECT_TRUE(car.watchdogBraking(t));
}

TEST(Pedestrians, ReachTheirGoalsWithoutPassingThroughObstacles) {
  WorldConfig config;
  config.seed = 3;
  config.pedestrians.count = 12;
  config.occupied_places = 30;
  config.infrastructure_sensors = false;
  World world(defaultMap(), config);
  for (int step = 0; step < 9000; ++step) {  // 90 s
    world.step();
    if (step % 5 != 0) continue;
    for (const SceneCircle& p : world.scene().circles) {
      for (const StaticShape& s : world.scene().statics) {
        ASSERT_GT(s.polygon.distanceTo(p.centre), 0.5 * config.pedestrians.radius)
            << p.id << " walks through " << s.id << " at t = " << toSeconds(world.now());
      }
    }
  }
  EXPECT_GE(world.pedestrians().arrived().size(), 10u);
  EXPECT_EQ(world.pedestrians().pedestrians().size(), 12u) << "walkers who arrive are replaced";
}

TEST(Pedestrians, NobodyAppearsNearACar) {
  // Two goals 20 m apart; a car stands 2 m from the first. Every walker that
  // starts after the first ones starts at the second goal, and the crowd
  // stays full.
  const Vec2 near_car(10.0, 12.0), far(30.0, 12.0);
  WalkPlanner planner(defaultMap(), {}, 0.25);
  PedestrianConfig config;
  config.count = 4;
  config.pause_rate_hz = 0.0;
  struct Starts {
    int near = 0, far = 0;
    std::size_t fewest = std::numeric_limits<std::size_t>::max();  // walkers at any step
  };
  // 60 s at 10 ms: where the walkers after the first ones start.
  const auto starts = [&](const std::vector<SceneBox>& cars) {
    PedestrianCrowd crowd(config, planner, {{"near", near_car}, {"far", far}}, 7);
    std::set<std::string> seen;
    for (const Pedestrian& p : crowd.pedestrians()) seen.insert(p.id);
    Starts out;
    for (int step = 0; step < 6000; ++step) {
      crowd.step(0.01, cars);
      for (const Pedestrian& p : crowd.pedestrians()) {
        if (seen.insert(p.id).second) ((p.position - near_car).norm() < 1.0 ? out.near : out.far) += 1;
      }
      out.fewest = std::min(out.fewest, crowd.pedestrians().size());
    }
    return out;
  };
  const Starts with_car = starts(
      {{"car", ShapeKind::kAvpCar, OrientedBox(Pose2(near_car + Vec2(0.0, 2.0 + 0.9), 0.0), 4.5, 1.8), Vec2::Zero()}});
  EXPECT_EQ(with_car.fewest, 4u);
  EXPECT_EQ(with_car.near, 0);
  EXPECT_GE(with_car.far, 4);
  // Without the car they start at either.
  EXPECT_GT(starts({}).near, 0);
}

// Three walkers without pauses between (20, 4) and (20, 16) for `seconds`,
// a car across their way at (20, 10) moving at `velocity`: the nearest any
// came to it, and how many got where they were going.
struct PastACar {
  double nearest = std::numeric_limits<double>::infinity();
  std::size_t arrived = 0;
  double radius = 0.0;  // the walkers'
};
PastACar walkPastACar(const Vec2& velocity, double seconds) {
  const Vec2 a(20.0, 4.0), b(20.0, 16.0);
  WalkPlanner planner(defaultMap(), {}, 0.25);
  PedestrianConfig config;
  config.count = 3;
  config.pause_rate_hz = 0.0;
  PedestrianCrowd crowd(config, planner, {{"a", a}, {"b", b}}, 11);
  const OrientedBox box(Pose2(20.0, 10.0, 0.0), 4.5, 1.8);
  const std::vector<SceneBox> cars{{"car", ShapeKind::kAvpCar, box, velocity}};
  PastACar out;
  out.radius = config.radius;
  for (int step = 0; step < static_cast<int>(std::lround(seconds / 0.01)); ++step) {
    crowd.step(0.01, cars);
    for (const Pedestrian& p : crowd.pedestrians()) out.nearest = std::min(out.nearest, distanceToBox(box, p.position));
  }
  out.arrived = crowd.arrived().size();
  return out;
}

TEST(Pedestrians, NobodyStepsIntoACarEvenACreepingOne) {
  // The walk from one goal to the other crosses a car creeping at 6 cm/s.
  const PastACar run = walkPastACar(Vec2(0.06, 0.0), 30.0);
  EXPECT_GE(run.nearest, run.radius + 0.1 - 1e-9) << "they wait beside it";
  EXPECT_LT(run.nearest, run.radius + 0.3) << "they did come up to it";
}

// A car stands across the walk from one goal to the other: the walkers wait
// a moment at its side, walk round it and get there, never nearer it than
// they may come. (They waited at its side until they gave up.)
TEST(Pedestrians, WalkRoundACarStandingInTheirWay) {
  const PastACar run = walkPastACar(Vec2::Zero(), 60.0);
  // 12 m each, 1.0-1.6 m/s, a few metres round the car: most of the 60 s is walking.
  EXPECT_GE(run.arrived, 6u);
  EXPECT_GE(run.nearest, run.radius + 0.1 - 1e-9);
  EXPECT_LT(run.nearest, run.radius + 0.3) << "they did come up to it";
}

TEST(Pedestrians, WalkBetweenParkedCarsToTheirDoors) {
  // With every place occupied the doors are only reachable through the gaps
  // between parked cars (0.7 m wide, 0.2 m once inflated by the walker's radius).
  const OrientedBox a(defaultMap().findPlace("B05")->pose, 4.5, 1.8);
  const Vec2 door = a.pose().transformPoint({0.3, 0.9 + 0.35});
  std::vector<OrientedBox> parked;
  for (const Place& p : defaultMap().places) parked.emplace_back(p.pose, 4.5, 1.8);
  WalkPlanner full(defaultMap(), parked, 0.25);
  const auto path = full.plan(defaultMap().exits[0].position, door);
  ASSERT_TRUE(path.has_value());
  EXPECT_LT((path->back() - door).norm(), 0.2);
  for (const Vec2& w : *path) EXPECT_TRUE(full.isFree(w));
}

TEST(CollisionMonitor, FlagsContactOnceNotANearMissAndMarksPassive) {
  CollisionMonitor monitor;
  Scene scene;
  const OrientedBox car(Pose2(0, 0, 0), 4.5, 1.8);
  scene.boxes.push_back({"car-1", ShapeKind::kAvpCar, car, Vec2(1.0, 0)});
  // A pedestrian 10 cm beyond the front bumper: no collision, distance 0.1.
  scene.circles.push_back({"ped-1", {2.25 + 0.1 + 0.25, 0}, 0.25, Vec2::Zero()});
  EXPECT_TRUE(monitor.check(0, scene).empty());
  EXPECT_NEAR(monitor.minPedestrianDistance().at({"car-1", "ped-1"}), 0.1, 1e-12);
  // Touching: one collision, and the same contact a step later is not a new one.
  scene.circles[0].centre.x() = 2.25 + 0.2;
  EXPECT_EQ(monitor.check(1, scene).size(), 1u);
  EXPECT_TRUE(monitor.check(2, scene).empty());
  EXPECT_EQ(monitor.collisions().size(), 1u);
  EXPECT_FALSE(monitor.collisions()[0].passive);
  EXPECT_NEAR(monitor.collisions()[0].relative_speed, 1.0, 1e-12);
  // Apart, then touching again: a second collision.
  scene.circles[0].centre.x() = 5.0;
  EXPECT_TRUE(monitor.check(3, scene).empty());
  scene.circles[0].centre.x() = 2.3;
  EXPECT_EQ(monitor.check(4, scene).size(), 1u);

  // A car at rest hit by a moving car: passive.
  CollisionMonitor passive;
  Scene hit;
  hit.boxes.push_back({"car-1", ShapeKind::kAvpCar, car, Vec2::Zero()});
  hit.boxes.push_back({"other", ShapeKind::kCar, OrientedBox(Pose2(4.4, 0, 0), 4.5, 1.8), Vec2(-2.0, 0)});
  const auto found = passive.check(0, hit);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_TRUE(found[0].passive);
  EXPECT_EQ(found[0].other_id, "other");
  EXPECT_NEAR(found[0].relative_speed, 2.0, 1e-12);
  // And a pillar 10 cm off the side does not count.
  CollisionMonitor pillar;
  Scene near;
  near.boxes.push_back({"car-1", ShapeKind::kAvpCar, car, Vec2::Zero()});
  near.statics.push_back({"pillar", ShapeKind::kObstacle, OrientedBox(Pose2(0, 0.9 + 0.1 + 0.25, 0), 0.5, 0.5).toPolygon()});
  EXPECT_TRUE(pillar.check(0, near).empty());
  near.statics[0].polygon = OrientedBox(Pose2(0, 0.9 + 0.2, 0), 0.5, 0.5).toPolygon();
  EXPECT_EQ(pillar.check(1, near).size(), 1u);
}

TEST(InfrastructureSensor, DetectionAndFalseAlarmRatesMatchTheConfiguration) {
  InfrastructureSensor s;
  s.id = "cam";
  s.pose = Pose2(10, 10, 0);
  s.coverage = Polygon({{0, 0}, {20, 0}, {20, 20}, {0, 20}});
  s.rate_hz = 10.0;
  s.position_sigma_m = 0.1;
  s.detection_probability = 0.8;
  s.false_alarm_rate_hz = 3.0;  // 0.3 per frame
  const InfrastructureSensorModel model(s);
  Scene scene;
  scene.circles.push_back({"ped", {5, 5}, 0.25, Vec2::Zero()});
  std::mt19937_64 rng(11);
  constexpr int kFrames = 20000;
  int detected = 0, alarms = 0;
  double error2 = 0.0;
  for (int f = 0; f < kFrames; ++f) {
    const Detections d = model.detect(scene, rng);
    for (const Detection& det : d.detections) {
      const double e = (det.position - Vec2(5, 5)).norm();
      // 1 m is 10 sigma: beyond it, a false alarm (which can also fall near
      // the pedestrian, with probability pi / 400 per alarm: ignored below).
      if (e < 1.0 && det.object_class == ObjectClass::kPedestrian) {
        ++detected;
        error2 += e * e;
      } else {
        ++alarms;
      }
    }
  }
  // Binomial: sd = sqrt(0.8 * 0.2 / 20000) = 0.0028; Poisson: sd = sqrt(0.3 / 20000) = 0.0039.
  EXPECT_NEAR(static_cast<double>(detected) / kFrames, 0.8, 0.012);
  EXPECT_NEAR(static_cast<double>(alarms) / kFrames, 0.3, 0.016);
  // 2-D Gaussian noise: E[e^2] = 2 sigma^2.
  EXPECT_NEAR(error2 / detected, 2 * 0.01, 0.002);
}

TEST(InfrastructureSensor, ACarInTheLineOfSightHidesAPedestrian) {
  InfrastructureSensor s;
  s.id = "cam";
  s.pose = Pose2(0, 0, 0);
  s.coverage = Polygon({{-1, -5}, {20, -5}, {20, 5}, {-1, 5}});
  s.detection_probability = 1.0;
  s.false_alarm_rate_hz = 0.0;
  const InfrastructureSensorModel model(s);
  Scene scene;
  scene.circles.push_back({"ped", {10, 0}, 0.25, Vec2::Zero()});
  scene.boxes.push_back({"car", ShapeKind::kCar, OrientedBox(Pose2(5, 0, 0), 4.5, 1.8), Vec2::Zero()});
  std::mt19937_64 rng(1);
  const Detections d = model.detect(scene, rng);
  ASSERT_EQ(d.detections.size(), 1u) << "the car is seen, the pedestrian behind it is not";
  EXPECT_EQ(d.detections[0].object_class, ObjectClass::kCar);
  scene.boxes[0].box = OrientedBox(Pose2(5, 3, 0), 4.5, 1.8);  // moved aside
  EXPECT_EQ(model.detect(scene, rng).detections.size(), 2u);
}

// A deterministic stand-in for a car agent: drive forward, then turn.
VehicleControl agent(const SimCar& car, TimeNs now) {
  return {car.state().speed < 1.5 ? 0.8 : 0.0, toSeconds(now) > 8.0 ? 0.2 : 0.0};
}

TEST(World, SameSeedSameAgentsSameGroundTruth) {
  WorldConfig config;
  config.seed = 9;
  config.car_ids = {"car-1", "car-2"};
  config.arrival_interval_s = 3.0;
  config.pedestrians.count = 8;
  const auto run = [&] {
    World world(defaultMap(), config);
    for (int tick = 0; tick < 600; ++tick) {  // 12 s in 20 ms ticks
      world.advanceTo(world.now() + fromSeconds(0.02));
      for (const SimCar& car : world.cars()) world.command(car.id(), agent(car, world.now()));
      world.takeOutputs();
    }
    return world.groundTruth(600);
  };
  const GroundTruth a = run();
  const GroundTruth b = run();
  ASSERT_EQ(a.objects.size(), b.objects.size());
  int cars = 0;
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(a.objects[i].id, b.objects[i].id);
    EXPECT_EQ(a.objects[i].pose.x(), b.objects[i].pose.x()) << a.objects[i].id;
    EXPECT_EQ(a.objects[i].pose.y(), b.objects[i].pose.y()) << a.objects[i].id;
    cars += a.objects[i].object_class == ObjectClass::kAvpCar;
  }
  EXPECT_EQ(cars, 2);
  // And a different seed gives a different world.
  config.seed = 10;
  World other(defaultMap(), config);
  other.advanceTo(fromSeconds(12.0));
  EXPECT_NE(other.groundTruth(0).objects.back().pose.x(), a.objects.back().pose.x());
}

TEST(World, CarsArriveOnScheduleAndProduceSensorData) {
  WorldConfig config;
  config.car_ids = {"car-1", "car-2"};
  config.first_arrival_s = 0.5;
  config.arrival_interval_s = 2.0;
  World world(defaultMap(), config);
  world.advanceTo(fromSeconds(0.4));
  EXPECT_TRUE(world.cars().empty());
  world.advanceTo(fromSeconds(1.0));
  ASSERT_EQ(world.cars().size(), 1u);
  EXPECT_TRUE(world.cars()[0].footprint().intersects(defaultMap().drop_off.area));
  WorldOutputs out = world.takeOutputs();
  EXPECT_EQ(out.arrivals, std::vector<std::string>{"car-1"});
  // 0.5 s at 10 Hz laser and 50 Hz odometry for car-1; 6 sensors at 10 Hz since 0.
  EXPECT_GE(out.scans.size(), 5u);
  EXPECT_LE(out.scans.size(), 7u);
  EXPECT_GE(out.odometry.size(), 25u);
  EXPECT_GE(out.detections.size(), 6u * 9);
  EXPECT_EQ(out.scans[0].ranges.size(), 361u);
  // The second car waits while the first stands in the zone.
  world.advanceTo(fromSeconds(4.0));
  EXPECT_EQ(world.cars().size(), 1u);
}

TEST(World, ACarWhoseAgentFellSilentHasEndedItsMissionUnfinished) {
  const auto world_with = [](std::vector<std::string> ids) {
    WorldConfig config;
    config.car_ids = std::move(ids);
    config.first_arrival_s = 0.5;
    config.arrival_interval_s = 1.0;
    config.pedestrians.count = 0;
    config.agent_lost_after = fromSeconds(5.0);
    return World(defaultMap(), config);
  };
  World world = world_with({"car-1"});
  world.advanceTo(fromSeconds(1.0));
  ASSERT_NE(world.car("car-1"), nullptr);
  world.advanceTo(fromSeconds(10.0));
  EXPECT_FALSE(world.agentLost("car-1")) << "never commanded: its agent may still be starting";
  EXPECT_FALSE(world.allMissionsEnded());
  world.command("car-1", {0.0, 0.0});
  world.advanceTo(fromSeconds(14.9));
  EXPECT_FALSE(world.agentLost("car-1"));
  world.advanceTo(fromSeconds(15.1));
  EXPECT_TRUE(world.agentLost("car-1"));
  EXPECT_TRUE(world.allMissionsEnded());
  EXPECT_FALSE(world.allMissionsDone());
  world.command("car-1", {0.0, 0.0});
  EXPECT_FALSE(world.agentLost("car-1")) << "it spoke again";

  // A car still to arrive (car-1 stands in the zone) keeps the run going.
  World two = world_with({"car-1", "car-2"});
  two.advanceTo(fromSeconds(1.0));
  two.command("car-1", {0.0, 0.0});
  two.advanceTo(fromSeconds(7.0));
  ASSERT_EQ(two.cars().size(), 1u);
  EXPECT_TRUE(two.agentLost("car-1"));
  EXPECT_FALSE(two.agentLost("car-2"));
  EXPECT_FALSE(two.allMissionsEnded());
}

TEST(World, ACarArrivesOnlyWhenNoCarStandsJustPastTheZone) {
  // A car standing `gap` m past the zone's far end, facing on.
  const auto arrivalWith = [](double gap) {
    WorldConfig config;
    config.car_ids = {"car-1"};
    config.first_arrival_s = 0.5;
    config.pedestrians.count = 0;
    World world(defaultMap(), config);
    const Zone& zone = defaultMap().drop_off;
    const VehicleParams& v = config.vehicle;
    const Pose2 middle = zone.area.pose() * Pose2(0.5 * zone.area.length() + gap + 0.5 * v.length, 0.0, 0.0);
    const Pose2 rear = v.rearAxleFor(middle);
    EXPECT_TRUE(world.spawnCar("ahead", {rear.x(), rear.y(), rear.heading(), 0.0, 0.0}));
    world.advanceTo(fromSeconds(2.0));
    return world.cars().size() == 2;
  };
  EXPECT_FALSE(arrivalWith(0.85)) << "the gap that held the car ahead for good";
  EXPECT_FALSE(arrivalWith(kArrivalHeadroom - 0.05));
  EXPECT_TRUE(arrivalWith(kArrivalHeadroom + 0.05));
}

// A01 is 5 x 2.5 m (y 0.3..5.3, facing -y); a 4.5 x 1.8 m car in it.
TEST(World, APlaceHoldsACarWhoseWholeBodyIsWithinItsLinesAndTheSlack) {
  WorldConfig config;
  config.car_ids = {};
  config.pedestrians.count = 0;
  const World world(defaultMap(), config);
  const Pose2 place = defaultMap().findPlace("A01")->pose;
  const auto body = [&](double out, double aside) {  // middle `out` m towards the aisle, `aside` m sideways
    return OrientedBox(place * Pose2(-out, aside, 0.0), 4.5, 1.8);
  };
  EXPECT_EQ(world.placeHolding(body(0.0, 0.0), 0.0), "A01");
  // Its rear bumper 0.25 m past the line (room 0.25 m at the far end): within 0.3, not 0.2.
  EXPECT_EQ(world.placeHolding(body(0.5, 0.0), 0.3), "A01");
  EXPECT_EQ(world.placeHolding(body(0.5, 0.0), 0.2), std::nullopt);
  // 0.4 m aside: a side 0.05 m past the line.
  EXPECT_EQ(world.placeHolding(body(0.0, 0.4), 0.06), "A01");
  EXPECT_EQ(world.placeHolding(body(0.0, 0.4), 0.04), std::nullopt);
  // Across two places: in neither.
  EXPECT_EQ(world.placeHolding(body(0.0, 1.25), 0.6), std::nullopt);
}

TEST(World, ScriptedActorsFollowTheirPathsAndCanBeQueriedAhead) {
  const auto scenario = loadScenarioText(R"(
      actor { id: "backing-out" kind: ACTOR_KIND_CAR
              waypoint { t_s: 0 x: 20 y: 14.3 heading_deg: 90 }
              waypoint { t_s: 4 x: 20 y: 9 heading_deg: 90 } }
      actor { id: "walker" waypoint { t_s: 1 x: 30 y: 8 } waypoint { t_s: 3 x: 30 y: 11 } }
      parked_place: "A03")",
                                         "inline", defaultMap());
  ASSERT_TRUE(scenario.has_value()) << scenario.error();
  WorldConfig config;
  config.occupied_places = 0;
  config.pedestrians.count = 0;
  World world(defaultMap(), config, *scenario);
  EXPECT_EQ(world.parkedCarIds(), std::vector<std::string>{"parked-A03"});
  const auto ahead = world.scriptedPoseAt("backing-out", fromSeconds(2.0));
  ASSERT_TRUE(ahead.has_value());
  EXPECT_NEAR(ahead->y(), (14.3 + 9) / 2, 1e-9);
  world.advanceTo(fromSeconds(2.0));
  const auto truth = world.groundTruth(0);
  const auto it = std::find_if(truth.objects.begin(), truth.objects.end(), [](const auto& o) { return o.id == "walker"; });
  ASSERT_NE(it, truth.objects.end());
  EXPECT_NEAR(it->pose.y(), 9.5, 1e-9);
  EXPECT_NEAR(it->velocity.y(), 1.5, 1e-9);
}

TEST(Scenario, SimulatorReadmeExampleLoads) {
  std::ifstream in(AVP_SIMULATOR_README);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string readme = ss.str();
  const auto intro = readme.find("**Scenario files**");
  ASSERT_NE(intro, std::string::npos);
  const auto begin = readme.find("```\n", intro);
  const auto end = readme.find("```", begin + 4);
  ASSERT_NE(end, std::string::npos);
  const auto scenario = loadScenarioText(readme.substr(begin + 4, end - begin - 4), "simulator/README.md", defaultMap());
  ASSERT_TRUE(scenario.has_value()) << scenario.error();
  EXPECT_EQ(scenario->actors.size(), 2u);
  EXPECT_EQ(scenario->parked_places, std::vector<std::string>{"A03"});
}

TEST(Scenario, ErrorsNameTheLine) {
  const auto bad = loadScenarioText("actor { id: \"a\"\n  waypoint { t_s: 2 x: 1 y: 1 }\n  waypoint { t_s: 1 x: 2 y: 1 } }\n"
                                    "parked_place: \"Z9\"\n",
                                    "bad.textproto", defaultMap());
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().find("bad.textproto:3: error: actor 'a' waypoint #2: times must increase strictly"),
            std::string::npos)
      << bad.error();
  EXPECT_NE(bad.error().find("bad.textproto:4: error: parked_place 'Z9'"), std::string::npos) << bad.error();
  const auto outside = loadScenarioText("actor { id: \"b\" waypoint { t_s: 0 x: 500 y: 1 } }", "o", defaultMap());
  ASSERT_FALSE(outside.has_value());
  EXPECT_NE(outside.error().find("outside the premises"), std::string::npos);
}

TEST(Scenario, TheEgoTaskIsReadAndChecked) {
  const auto good = loadScenarioText("ego { x: 12 y: 7 heading_deg: 90 speed: 1 goal_place: \"A05\" time_limit_s: 30 }",
                                     "good", defaultMap());
  ASSERT_TRUE(good.has_value()) << good.error();
  ASSERT_TRUE(good->ego.has_value());
  EXPECT_NEAR(good->ego->start.heading, std::numbers::pi / 2, 1e-12);
  EXPECT_EQ(good->ego->goal_place, "A05");
  EXPECT_DOUBLE_EQ(good->ego->time_limit_s, 30.0);
  const auto no_goal = loadScenarioText("ego { x: 12 y: 7 heading_deg: 0 }", "g", defaultMap());
  ASSERT_FALSE(no_goal.has_value());
  EXPECT_NE(no_goal.error().find("needs goal_place, or goal_x and goal_y"), std::string::npos) << no_goal.error();
  const auto bad_place = loadScenarioText("ego { x: 12 y: 7 heading_deg: 0 goal_place: \"Q1\" }", "p", defaultMap());
  ASSERT_FALSE(bad_place.has_value());
  EXPECT_NE(bad_place.error().find("p:1: error: ego: goal_place 'Q1'"), std::string::npos) << bad_place.error();
  const auto nan = loadScenarioText("ego { x: nan y: 7 heading_deg: 0 goal_x: 1 goal_y: 1 }", "n", defaultMap());
  ASSERT_FALSE(nan.has_value());
}

TEST(Scenario, EveryShippedPlannerScenarioLoads) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(AVP_SCENARIO_DIR)) {
    if (entry.path().extension() != ".textproto") continue;
    ++files;
    const auto s = loadScenarioFile(entry.path(), defaultMap());
    ASSERT_TRUE(s.has_value()) << s.error();
    EXPECT_TRUE(s->ego.has_value()) << entry.path();
  }
  EXPECT_GE(files, 200);
}

}  // namespace
}  // namespace avp::sim
