// The demo's judge and its reports: retrieved cars leaving the world, places
// given twice, the summary's JSON and the picture.
#include <regex>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "avp/premises/premises_loader.hpp"
#include "avp/sim/demo_referee.hpp"
#include "avp/sim/run_picture.hpp"
#include "avp/sim/run_summary.hpp"
#include "avp/sim/world.hpp"

namespace avp::sim {
namespace {

const Premises& defaultMap() {
  static const Premises premises = *loadPremisesFile(std::string(AVP_MAPS_DIR) + "/default.textproto");
  return premises;
}

// A strip 40 m x 20 m: one place, and the pick-up zone 8 m straight ahead of it.
Premises placeBeforePickup() {
  Premises p;
  p.id = "strip";
  p.bounds = Eigen::AlignedBox2d(Vec2(0, 0), Vec2(40, 20));
  p.places.push_back({"P1", Pose2(8, 5, 0), 5.0, 2.5, PlaceKind::kStandard, "", false});
  p.pick_up = {"pick-up", OrientedBox(Pose2(16, 5, 0), 6, 3), ""};
  p.drop_off = {"drop-off", OrientedBox(Pose2(30, 15, 0), 6, 3), ""};
  return p;
}

TEST(World, ARetrievedCarAtRestInThePickupZoneIsDrivenAwayAndCounted) {
  const Premises premises = placeBeforePickup();
  WorldConfig config;
  config.occupied_places = 0;
  config.pedestrians.count = 0;
  config.infrastructure_sensors = false;
  config.retrieve_after_s = 0.5;
  config.collect_after_s = 1.0;
  World world(premises, config);
  ASSERT_TRUE(world.spawnCar("car-1", [&] {
    const Pose2 axle = config.vehicle.rearAxleFor(premises.places[0].pose);
    return VehicleState{axle.x(), axle.y(), axle.heading(), 0.0, 0.0};
  }()));
  // Parked after 2 s at rest, summoned 0.5 s later.
  while (world.now() < fromSeconds(3.0)) world.step();
  ASSERT_EQ(world.parkedPlace("car-1"), std::optional<std::string>("P1"));
  ASSERT_EQ(world.summary().retrievals_requested, 1);
  EXPECT_FALSE(world.missionDone("car-1"));
  // Drive 8 m forward: accelerate to the middle of the way, brake as hard.
  std::vector<std::string> departures;
  TimeNs stopped_at = 0;
  while (world.now() < fromSeconds(20.0) && world.car("car-1") != nullptr) {
    const SimCar& car = *world.car("car-1");
    const double middle_x = car.footprint().pose().x();
    const double a = middle_x < 12.0 ? 1.0 : car.state().speed > 0.01 ? -1.0 : 0.0;
    world.command("car-1", {a, 0.0});
    world.step();
    const SimCar* c = world.car("car-1");
    if (c != nullptr && std::abs(c->state().speed) < CollisionMonitor::kRestSpeed && middle_x > 12.0 && stopped_at == 0) {
      stopped_at = world.now();
    }
    const WorldOutputs out = world.takeOutputs();
    departures.insert(departures.end(), out.departures.begin(), out.departures.end());
  }
  ASSERT_EQ(departures, std::vector<std::string>{"car-1"});
  EXPECT_TRUE(world.cars().empty());
  EXPECT_TRUE(world.missionDone("car-1"));
  EXPECT_EQ(world.summary().cars_retrieved, 1);
  EXPECT_EQ(world.summary().cars_arrived, 1);  // collected, still counted
  const auto timelines = world.timelines();
  ASSERT_EQ(timelines.size(), 1u);
  ASSERT_TRUE(timelines[0].retrieved_s && timelines[0].parked_s && timelines[0].summoned_s);
  EXPECT_EQ(timelines[0].place, std::optional<std::string>("P1"));
  EXPECT_NEAR(*timelines[0].parked_s, 2.0, 0.02);
  EXPECT_NEAR(*timelines[0].summoned_s, 2.5, 0.02);
  // Collected collect_after_s after it came to rest in the zone (the step it stopped in counts).
  EXPECT_NEAR(*timelines[0].retrieved_s, toSeconds(stopped_at) + 1.0, 0.02);
}

// A car that stands 2.5 s in one place and then parks in the next one (as a
// car mid-manoeuvre stops in a neighbour's place for a walker) is reported
// parked in the second, from when it counted as parked there.
TEST(World, ACarIsReportedParkedWhereItStoodParkedLongest) {
  Premises premises = placeBeforePickup();
  premises.pick_up = {"pick-up", OrientedBox(Pose2(30, 15, 0), 6, 3), ""};
  premises.drop_off = {"drop-off", OrientedBox(Pose2(30, 5, 0), 6, 3), ""};
  premises.places.push_back({"P2", Pose2(16, 5, 0), 5.0, 2.5, PlaceKind::kStandard, "", false});
  WorldConfig config;
  config.occupied_places = 0;
  config.pedestrians.count = 0;
  config.infrastructure_sensors = false;
  World world(premises, config);
  const Pose2 axle = config.vehicle.rearAxleFor(premises.places[0].pose);
  ASSERT_TRUE(world.spawnCar("car-1", VehicleState{axle.x(), axle.y(), axle.heading(), 0.0, 0.0}));
  while (world.now() < fromSeconds(4.5)) world.step();  // parked in P1 from 2 s on
  ASSERT_EQ(world.parkedPlace("car-1"), std::optional<std::string>("P1"));
  // 8 m forward into P2, then 10 s at rest there.
  TimeNs stopped_at = 0;
  while (world.now() < fromSeconds(30.0)) {
    const SimCar& car = *world.car("car-1");
    const double middle_x = car.footprint().pose().x();
    const double a = middle_x < 12.0 ? 1.0 : car.state().speed > 0.01 ? -1.0 : 0.0;
    world.command("car-1", {a, 0.0});
    world.step();
    if (std::abs(world.car("car-1")->state().speed) < CollisionMonitor::kRestSpeed && middle_x > 12.0 &&
        stopped_at == 0) {
      stopped_at = world.now();
    }
    (void)world.takeOutputs();
  }
  ASSERT_EQ(world.parkedPlace("car-1"), std::optional<std::string>("P2"));
  const auto timelines = world.timelines();
  ASSERT_EQ(timelines.size(), 1u);
  EXPECT_EQ(timelines[0].place, std::optional<std::string>("P2"));
  ASSERT_TRUE(timelines[0].parked_s);
  EXPECT_NEAR(*timelines[0].parked_s, toSeconds(stopped_at) + config.parked_confirm_s, 0.05);
}

Assignment placeFor(const std::string& car, const std::string& place, std::uint32_t revision = 1) {
  Assignment a;
  a.car_id = car;
  a.kind = AssignmentKind::kPlace;
  a.place_id = place;
  a.revision = revision;
  return a;
}

std::string freePlace(const World& world, int skip) {
  for (const Place& p : world.premises().places) {
    const auto& taken = world.occupiedPlaceIds();
    if (std::find(taken.begin(), taken.end(), p.id) == taken.end() && skip-- == 0) return p.id;
  }
  return {};
}

TEST(DemoReferee, CountsAPlaceGivenWhileAnotherCarOrAParkedCarHoldsIt) {
  WorldConfig config;
  config.seed = 4;
  config.pedestrians.count = 0;
  config.infrastructure_sensors = false;
  const World world(defaultMap(), config);
  ASSERT_FALSE(world.occupiedPlaceIds().empty());
  const std::string a = freePlace(world, 0), b = freePlace(world, 1);
  DemoReferee referee(defaultMap());

  referee.assignment(placeFor("car-1", a), world);
  referee.assignment(placeFor("car-1", a, 2), world);  // the same holder again: fine
  EXPECT_EQ(referee.doubleAssignments(), 0);
  referee.assignment(placeFor("car-2", a), world);
  EXPECT_EQ(referee.doubleAssignments(), 1);
  referee.assignment(placeFor("car-3", world.occupiedPlaceIds().front()), world);
  EXPECT_EQ(referee.doubleAssignments(), 2);
  ASSERT_EQ(referee.doubleAssignmentDetails().size(), 2u);
  EXPECT_NE(referee.doubleAssignmentDetails()[0].find("while car-1 holds it"), std::string::npos);
  EXPECT_NE(referee.doubleAssignmentDetails()[1].find("parked car"), std::string::npos);

  // car-2 now holds a; a replacement moves it to b and frees a.
  referee.assignment(placeFor("car-2", b), world);
  referee.assignment(placeFor("car-4", a), world);
  EXPECT_EQ(referee.doubleAssignments(), 2);
  // car-4 is retrieved from a: a stays held until the car is out of it
  // (here it is not in the world at all, so the next observation frees it).
  Assignment retrieval = placeFor("car-4", a);
  retrieval.kind = AssignmentKind::kRetrieval;
  referee.assignment(retrieval, world);
  referee.assignment(placeFor("car-5", a), world);
  EXPECT_EQ(referee.doubleAssignments(), 3);
  retrieval.car_id = "car-5";
  referee.assignment(retrieval, world);
  referee.observe(world);
  referee.assignment(placeFor("car-6", a), world);
  EXPECT_EQ(referee.doubleAssignments(), 3);
}

TEST(DemoReferee, SumsTheLatestRejectionCountersOfEveryProcessAndRemembersFailures) {
  DemoReferee referee(defaultMap());
  referee.diagnostics({0, "parking_server", Health::kOk, "", {{"rejected.non_finite", 3}, {"requests", 50}}});
  referee.diagnostics({0, "car_agent/car-1", Health::kOk, "", {{"rejected.out_of_map", 1}}});
  referee.diagnostics({0, "parking_server", Health::kOk, "", {{"rejected.non_finite", 4}}});  // replaces its 3
  EXPECT_EQ(referee.rejectedMessages(), 5u);
  CarStatus failed;
  failed.car_id = "car-2";
  failed.mission = MissionState::kFailed;
  referee.carStatus(failed);
  EXPECT_EQ(referee.mission("car-2"), MissionState::kFailed);
  EXPECT_TRUE(referee.failedCars().contains("car-2"));
  EXPECT_FALSE(referee.mission("car-9").has_value());
}

TEST(DemoReferee, TimesEachPhaseOfAVisit) {
  // car-9 is not in the world: once summoned, the next observation has it out of its place.
  WorldConfig config;
  config.pedestrians.count = 0;
  config.infrastructure_sensors = false;
  World world(defaultMap(), config);
  DemoReferee referee(defaultMap());
  const std::string a = freePlace(world, 0);
  const auto status = [&](MissionState m, double t) {
    CarStatus s;
    s.car_id = "car-9";
    s.mission = m;
    s.stamp = fromSeconds(t);
    referee.carStatus(s);
  };
  status(MissionState::kManoeuvring, 1.0);  // before any assignment: no phase starts
  referee.assignment(placeFor("car-9", a), world);  // at t = 0
  status(MissionState::kDriving, 3.0);
  status(MissionState::kManoeuvring, 12.5);
  status(MissionState::kDriving, 14.0);
  status(MissionState::kManoeuvring, 15.0);  // a second manoeuvre: the phase began at the first
  status(MissionState::kParked, 40.0);
  EXPECT_DOUBLE_EQ(*referee.phases("car-9").to_place_s, 12.5);
  EXPECT_DOUBLE_EQ(*referee.phases("car-9").into_place_s, 27.5);
  EXPECT_FALSE(referee.phases("car-9").out_of_place_s);
  while (world.now() < fromSeconds(2.0)) world.step();
  Assignment retrieval = placeFor("car-9", a);
  retrieval.kind = AssignmentKind::kRetrieval;
  referee.assignment(retrieval, world);  // at t = 2
  while (world.now() < fromSeconds(5.0)) world.step();
  referee.observe(world);  // out at t = 5
  status(MissionState::kAtPickup, 30.0);
  const CarPhases p = referee.phases("car-9");
  EXPECT_NEAR(*p.out_of_place_s, 3.0, 0.02);
  EXPECT_NEAR(*p.to_pickup_s, 25.0, 0.02);
  EXPECT_FALSE(referee.phases("car-1").to_place_s);
}

TEST(RunSummary, JsonHasEveryFieldAndFailsWhenACarDidNotComplete) {
  WorldConfig config;
  config.car_ids = {"car-1", "car-2"};
  config.pedestrians.count = 0;
  config.infrastructure_sensors = false;
  config.first_arrival_s = 0.5;
  config.arrival_interval_s = 100.0;
  World world(defaultMap(), config);
  while (world.now() < fromSeconds(1.0)) world.step();
  const DemoReferee referee(defaultMap());
  RunSummary s = summariseRun(world, referee, 2, 12.5);
  s.picture = "/tmp/run.svg";
  EXPECT_EQ(s.cars, 2);
  EXPECT_EQ(s.arrived, 1);
  EXPECT_EQ(s.failed_cars, (std::vector<std::string>{"car-1", "car-2"}));
  EXPECT_FALSE(s.success());
  const std::string json = toJson(s);
  for (const char* key : {"cars", "parked", "retrieved", "collisions", "double_assignments", "rejected_messages",
                          "min_pedestrian_distance_m", "wall_s", "sim_s", "cars_per_hour", "per_car", "picture"}) {
    EXPECT_NE(json.find(fmt::format("\"{}\": ", key)), std::string::npos) << key << " missing in " << json;
  }
  EXPECT_NE(json.find("\"success\": false"), std::string::npos);
  EXPECT_NE(json.find("\"rejected_messages\": 2,"), std::string::npos);
  EXPECT_NE(json.find("\"min_pedestrian_distance_m\": null"), std::string::npos);  // nobody walked
  EXPECT_NE(json.find("\"failed_cars\": [\"car-1\", \"car-2\"]"), std::string::npos);
  EXPECT_NE(json.find("\"recording\": null"), std::string::npos);
  EXPECT_NE(json.find("\"picture\": \"/tmp/run.svg\""), std::string::npos);
  EXPECT_NE(json.find("{\"car_id\": \"car-1\", \"arrived_s\": 0.500, \"parked_s\": null"), std::string::npos) << json;
  EXPECT_NE(json.find("\"to_place_s\": null, \"into_place_s\": null, \"out_of_place_s\": null, \"to_pickup_s\": null"),
            std::string::npos) << json;
  // Balanced braces and brackets: one object.
  EXPECT_EQ(std::count(json.begin(), json.end(), '{'), std::count(json.begin(), json.end(), '}'));
  EXPECT_EQ(std::count(json.begin(), json.end(), '['), std::count(json.begin(), json.end(), ']'));
  EXPECT_EQ(json.front(), '{');
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(RunPicture, DrawsEveryPlacePathAndCollision) {
  const Premises& premises = defaultMap();
  RunPictureContent content;
  content.car_paths["car-1"].points = {{5, 8}, {10, 9}, {20, 10}};
  content.car_paths["car-2"].points = {{5, 8}, {6, 12}};
  content.pedestrian_paths["ped-1"].points = {{1, 1}, {2, 2}};
  Collision c;
  c.position = Vec2(10, 10);
  content.collisions = {c};
  content.occupied_places[premises.places[0].id] = "car-1";
  content.occupied_places[premises.places[1].id] = "parked-" + premises.places[1].id;
  content.title = "a <test> & more";
  const std::string svg = renderRunPicture(premises, content);
  EXPECT_EQ(svg.rfind("<svg ", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(svg.find("a &lt;test&gt; &amp; more"), std::string::npos);
  EXPECT_EQ(count(svg, "fill=\"#9ad19a\""), 1u);  // the place an AVP car holds
  EXPECT_EQ(count(svg, "fill=\"#b0b0b0\""), 1u);  // the place a parked car holds
  EXPECT_EQ(count(svg, "stroke=\"#e00000\""), 2u);  // one cross: two strokes
  EXPECT_EQ(count(svg, "stroke-width=\"3\""), 2u);  // two car paths
  // The map's y axis points up, the picture's down: a higher point is drawn above.
  const std::regex first_point("<polyline points=\"([0-9.]+),([0-9.]+) ([0-9.]+),([0-9.]+) [^\"]*\" fill=\"none\" "
                               "stroke=\"#0072B2\" stroke-width=\"3\"");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, first_point));
  EXPECT_GT(std::stod(m[2]), std::stod(m[4]));  // (5, 8) is below (10, 9)
  EXPECT_LT(std::stod(m[1]), std::stod(m[3]));
}

}  // namespace
}  // namespace avp::sim
