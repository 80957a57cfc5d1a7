#include <random>
#include <set>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "avp/parking/parking_service.hpp"
#include "avp/premises/premises_loader.hpp"

namespace avp::parking {
namespace {

// Most properties here are of one car's requests, or of several cars' at
// once: without the traffic control (max_moving_cars 0), which has tests of
// its own.
ServerConfig withoutTrafficControl() {
  ServerConfig config;
  config.max_moving_cars = 0;
  return config;
}

const Premises& loadMap(const std::string& name) {
  static std::map<std::string, Premises> maps;
  auto it = maps.find(name);
  if (it == maps.end()) it = maps.emplace(name, *loadPremisesFile(std::string(AVP_MAPS_DIR) + "/" + name)).first;
  return it->second;
}

class MemoryJournal final : public Journal {
 public:
  void append(const proto::JournalEntry& e) override { pending.push_back(e); }
  void sync() override {
    durable.insert(durable.end(), pending.begin(), pending.end());
    pending.clear();
  }
  std::vector<proto::JournalEntry> pending, durable;
};

ParkingRequest request(const std::string& car, std::uint64_t id, RequestKind kind = RequestKind::kPark) {
  return {1, car, id, kind, VehicleParams{}};
}

// Where the lane graph meets the place (its approach node).
Vec2 approachOf(const Premises& premises, const std::string& place_id) {
  const auto& g = premises.lane_graph;
  return g.nodes()[*g.nodeIndex(premises.findPlace(place_id)->approach_node)].position;
}

CarStatus parkedAt(const Premises& premises, const std::string& car, const std::string& place_id) {
  CarStatus s;
  s.car_id = car;
  const Pose2 pose = premises.findPlace(place_id)->pose;
  s.state.state = {pose.x(), pose.y(), pose.heading(), 0.0, 0.0};
  s.mission = MissionState::kParked;
  s.place_id = place_id;
  return s;
}

// `car` manoeuvring at 0.5 m/s, its middle 3 m east of `place`'s approach node.
CarStatus manoeuvringNear(const Premises& premises, const std::string& car, const std::string& place) {
  const Vec2 approach = approachOf(premises, place);
  CarStatus s;
  s.car_id = car;
  s.mission = MissionState::kManoeuvring;
  const Pose2 rear(approach.x() + 3.0 - VehicleParams{}.centreAhead(), approach.y(), 0.0);
  s.state.state = {rear.x(), rear.y(), rear.heading(), 0.5, 0.0};
  return s;
}

TEST(ParkingService, AssignsTheNearestFittingPlaceWithARouteAndRetriesGetTheSameAnswer) {
  const Premises& map = loadMap("default.textproto");
  MemoryJournal journal;
  ParkingService service(map, withoutTrafficControl(), journal);
  const Effects first = service.onRequest(request("car-1", 1), 10);
  ASSERT_EQ(first.assignments.size(), 1u);
  const Assignment& a = first.assignments[0];
  EXPECT_EQ(a.kind, AssignmentKind::kPlace);
  EXPECT_EQ(a.revision, 1u);
  EXPECT_FALSE(a.itinerary.empty());
  // Its itinerary starts at the drop-off node and ends at the place's approach node.
  const auto& g = map.lane_graph;
  EXPECT_LT((a.itinerary.front().pose.translation() - g.nodes()[*g.nodeIndex("dropoff")].position).norm(), 1e-9);
  const Place* place = map.findPlace(a.place_id);
  ASSERT_NE(place, nullptr);
  EXPECT_LT((a.itinerary.back().pose.translation() - approachOf(map, a.place_id)).norm(), 1e-9);
  ASSERT_EQ(first.places.size(), 1u);
  EXPECT_EQ(first.places[0].state, PlaceState::kReserved);
  // Aisle 1 is entered first: the nearest place is on it, in the first column.
  EXPECT_EQ(place->approach_node, "a1_01");
  journal.sync();
  const std::size_t entries = journal.durable.size();
  const Effects retry = service.onRequest(request("car-1", 1), 20);
  ASSERT_EQ(retry.assignments.size(), 1u);
  EXPECT_EQ(retry.assignments[0].place_id, a.place_id);
  EXPECT_EQ(retry.assignments[0].revision, a.revision);
  EXPECT_TRUE(journal.pending.empty()) << "a retry changes nothing";
  EXPECT_EQ(journal.durable.size(), entries);
  // A new request from a car that holds a place: that place again.
  const Effects again = service.onRequest(request("car-1", 2), 30);
  EXPECT_EQ(again.assignments.at(0).place_id, a.place_id);
  EXPECT_EQ(again.assignments.at(0).request_id, 2u);
}

TEST(ParkingService, SuccessiveArrivalsParkApartUntilTheFirstHasParked) {
  const Premises& map = loadMap("default.textproto");
  const auto places = [&](ServerConfig config, bool park_first) {
    MemoryJournal journal;
    ParkingService service(map, config, journal);
    std::vector<std::string> ids;
    for (int k = 1; k <= 3; ++k) {
      const std::string car = fmt::format("car-{}", k);
      const Effects fx = service.onRequest(request(car, 1), 10 * k);
      EXPECT_EQ(fx.assignments.size(), 1u);
      ids.push_back(fx.assignments.at(0).place_id);
      if (park_first) service.onCarStatus(parkedAt(map, car, ids.back()), 10 * k + 5);
    }
    return ids;
  };
  const auto centre = [&](const std::string& id) { return approachOf(map, id); };
  ServerConfig spaced = withoutTrafficControl();  // 30 s per reserved place within 8 m
  const auto apart = places(spaced, false);
  for (std::size_t a = 0; a < apart.size(); ++a) {
    for (std::size_t b = a + 1; b < apart.size(); ++b) {
      EXPECT_GT((centre(apart[a]) - centre(apart[b])).norm(), spaced.spacing.radius_m) << apart[a] << " " << apart[b];
    }
  }
  // Without the penalty the three nearest places go, side by side or face to face.
  ServerConfig unspaced = withoutTrafficControl();
  unspaced.spacing.penalty_s = 0.0;
  const auto packed = places(unspaced, false);
  EXPECT_LT((centre(packed[0]) - centre(packed[1])).norm(), spaced.spacing.radius_m);
  // Once a car has parked its neighbours are no longer held back.
  EXPECT_EQ(places(spaced, true), packed);
}

TEST(PlaceAllocator, PlacesSideBySideAreTheNextOnesInTheRow) {
  const Premises& map = loadMap("default.textproto");
  const auto beside = [&](const char* a, const char* b) { return sideBySide(*map.findPlace(a), *map.findPlace(b)); };
  EXPECT_TRUE(beside("A05", "A06"));
  EXPECT_TRUE(beside("A05", "A04"));
  EXPECT_TRUE(beside("A06", "A05"));
  EXPECT_FALSE(beside("A05", "A07")) << "two along";
  EXPECT_FALSE(beside("A05", "B05")) << "across the aisle";
  EXPECT_FALSE(beside("A01", "B01")) << "face to face, one approach node";
  EXPECT_FALSE(beside("A05", "A05"));
}

// A01 and B01 share an approach node, so cost the same from the drop-off
// (the tie goes to A01); with A02 taken, A01's forward swing sweeps A02's car.
TEST(ParkingService, APlaceBesideATakenOneCostsMore) {
  const Premises& map = loadMap("default.textproto");
  const auto given = [&](double penalty_s) {
    MemoryJournal journal;
    ServerConfig config = withoutTrafficControl();
    config.spacing.neighbour_penalty_s = penalty_s;
    ParkingService service(map, config, journal);
    service.onOperator({1, "desk", 1, OperatorAction::kPlaceOutOfService, "A02", "", ""}, 1);
    return service.onRequest(request("car-1", 1), 2).assignments.at(0).place_id;
  };
  EXPECT_EQ(given(0.0), "A01");
  EXPECT_EQ(given(20.0), "B01");
}

TEST(ParkingService, APlaceJustLeftIsNotGivenWhileItsCarIsStillInFrontOfIt) {
  const Premises& map = loadMap("default.textproto");
  const auto secondPlace = [&](bool gone) {
    MemoryJournal journal;
    ParkingService service(map, withoutTrafficControl(), journal);
    const std::string first = service.onRequest(request("car-1", 1), 1).assignments.at(0).place_id;
    service.onCarStatus(parkedAt(map, "car-1", first), 2);
    service.onOperator({3, "desk", 1, OperatorAction::kSummon, "", "car-1", ""}, 3);
    // Out of its place, in the aisle in front of it (or at the pick-up).
    CarStatus leaving = parkedAt(map, "car-1", first);
    const Vec2 aisle = approachOf(map, first);
    const VehicleParams params;
    const Pose2 rear = params.rearAxleFor(Pose2(aisle, 0.0));
    leaving.state.state = {rear.x(), rear.y(), 0.0, 0.5, 0.0};
    leaving.mission = gone ? MissionState::kAtPickup : MissionState::kDriving;
    service.onCarStatus(leaving, 4);
    EXPECT_EQ(service.state().place(first)->state, PlaceState::kFree);
    return std::pair(first, service.onRequest(request("car-2", 1), 5).assignments.at(0).place_id);
  };
  const auto [left, given] = secondPlace(false);
  EXPECT_NE(given, left);
  const Vec2 a = map.findPlace(left)->pose.translation(), b = map.findPlace(given)->pose.translation();
  EXPECT_GT((a - b).norm(), ServerConfig{}.spacing.radius_m) << left << " and " << given;
  // Once that car is at the pick-up, its place is the nearest again.
  const auto [left_again, given_again] = secondPlace(true);
  EXPECT_EQ(given_again, left_again);
}

TEST(ParkingService, FullCarParkIsRefusedWithFull) {
  const Premises& map = loadMap("small.textproto");
  MemoryJournal journal;
  ParkingService service(map, withoutTrafficControl(), journal);
  std::set<std::string> places;
  for (int i = 1; i <= 4; ++i) {
    const Effects fx = service.onRequest(request(fmt::format("car-{}", i), 1), i);
    ASSERT_EQ(fx.assignments.at(0).kind, AssignmentKind::kPlace);
    places.insert(fx.assignments[0].place_id);
  }
  EXPECT_EQ(places.size(), 4u);
  const Effects fifth = service.onRequest(request("car-5", 1), 5);
  EXPECT_EQ(fifth.assignments.at(0).kind, AssignmentKind::kRefusal);
  EXPECT_EQ(fifth.assignments[0].refusal_reason, RefusalReason::kFull);
}

TEST(ParkingService, TooLargeAVehicleIsUnsuitableNotFull) {
  const Premises& map = loadMap("small.textproto");
  MemoryJournal journal;
  ParkingService service(map, withoutTrafficControl(), journal);
  ParkingRequest van = request("van", 1);
  van.vehicle.width = 2.3;  // needs 2.7 m, the places are 2.5 m
  const Effects fx = service.onRequest(van, 1);
  EXPECT_EQ(fx.assignments.at(0).refusal_reason, RefusalReason::kVehicleUnsuitable);
}

TEST(ParkingService, RetrievalFreesThePlaceOnceTheCarHasLeft) {
  const Premises& map = loadMap("small.textproto");
  MemoryJournal journal;
  ParkingService service(map, withoutTrafficControl(), journal);
  const std::string place = service.onRequest(request("car-1", 1), 1).assignments.at(0).place_id;
  service.onCarStatus(parkedAt(map, "car-1", place), 2);
  EXPECT_EQ(service.state().place(place)->state, PlaceState::kOccupied);
  const Effects summon = service.onOperator({3, "desk", 1, OperatorAction::kSummon, "", "car-1", ""}, 3);
  ASSERT_EQ(summon.assignments.size(), 1u);
  EXPECT_EQ(summon.assignments[0].kind, AssignmentKind::kRetrieval);
  EXPECT_EQ(summon.assignments[0].revision, 2u);
  const auto& g = map.lane_graph;
  EXPECT_LT((summon.assignments[0].itinerary.back().pose.translation() - g.nodes()[*g.nodeIndex("pick")].position).norm(),
            1e-9);
  ASSERT_EQ(summon.commands.size(), 1u);
  EXPECT_EQ(summon.commands[0].kind, CommandKind::kRetrieve);
  // Still in the place: still occupied.
  CarStatus leaving = parkedAt(map, "car-1", place);
  leaving.mission = MissionState::kDriving;
  service.onCarStatus(leaving, 4);
  EXPECT_EQ(service.state().place(place)->state, PlaceState::kOccupied);
  leaving.state.state.y += 6.0;  // in the aisle
  const Effects left = service.onCarStatus(leaving, 5);
  EXPECT_EQ(service.state().place(place)->state, PlaceState::kFree);
  ASSERT_EQ(left.places.size(), 1u);
  // At the pick-up zone, then silent: its driver has taken it away, and
  // nobody is unresponsive.
  leaving.mission = MissionState::kAtPickup;
  service.onCarStatus(leaving, 6);
  EXPECT_TRUE(service.onCarSilent("car-1", 9).empty());
  EXPECT_FALSE(service.unresponsive("car-1"));
  EXPECT_EQ(service.counters().at("cars_departed"), 1u);
  EXPECT_FALSE(service.counters().contains("cars_unresponsive"));
  service.onCarSilent("car-1", 10);
  EXPECT_EQ(service.counters().at("cars_departed"), 1u) << "counted once";
}

TEST(ParkingService, ASummonWaitsWhileAnotherCarManoeuvresNearTheCarsPlace) {
  const Premises& map = loadMap("default.textproto");
  const auto run = [&](bool second_parks) {
    MemoryJournal journal;
    ParkingService service(map, withoutTrafficControl(), journal);
    const std::string place = service.onRequest(request("car-1", 1), 1).assignments.at(0).place_id;
    service.onCarStatus(parkedAt(map, "car-1", place), 2);
    const std::string other = service.onRequest(request("car-2", 1), 3).assignments.at(0).place_id;
    const CarStatus manoeuvring = manoeuvringNear(map, "car-2", place);
    service.onCarStatus(manoeuvring, fromSeconds(4));
    const Effects summon = service.onOperator({5, "desk", 1, OperatorAction::kSummon, "", "car-1", ""}, fromSeconds(5));
    EXPECT_TRUE(summon.assignments.empty()) << "held while car-2 manoeuvres";
    EXPECT_TRUE(summon.commands.empty());
    EXPECT_EQ(service.counters().at("summons_held"), 1u);
    EXPECT_TRUE(service.onCarStatus(manoeuvring, fromSeconds(30)).assignments.empty()) << "still manoeuvring";
    const Effects next = second_parks ? service.onCarStatus(parkedAt(map, "car-2", other), fromSeconds(40))
                                      : service.onCarStatus(manoeuvring, fromSeconds(96));  // 91 s after the summon
    return next;
  };
  const Effects after_parking = run(true);
  ASSERT_EQ(after_parking.assignments.size(), 1u);
  EXPECT_EQ(after_parking.assignments[0].car_id, "car-1");
  EXPECT_EQ(after_parking.assignments[0].kind, AssignmentKind::kRetrieval);
  const Effects overdue = run(false);
  ASSERT_EQ(overdue.assignments.size(), 1u) << "sent after 90 s whatever happens";
  EXPECT_EQ(overdue.assignments[0].kind, AssignmentKind::kRetrieval);
}

// The car that manoeuvred near it has fallen silent (killed, it stands on
// its command timeout): nothing to wait for.
TEST(ParkingService, ASummonDoesNotWaitForASilentCarNearItsPlace) {
  const Premises& map = loadMap("default.textproto");
  MemoryJournal journal;
  ParkingService service(map, withoutTrafficControl(), journal);
  const std::string place = service.onRequest(request("car-1", 1), 1).assignments.at(0).place_id;
  service.onCarStatus(parkedAt(map, "car-1", place), 2);
  service.onRequest(request("car-2", 1), 3);
  service.onCarStatus(manoeuvringNear(map, "car-2", place), fromSeconds(4));
  service.onCarSilent("car-2", fromSeconds(7));
  ASSERT_TRUE(service.unresponsive("car-2"));
  const Effects summon = service.onOperator({8, "desk", 1, OperatorAction::kSummon, "", "car-1", ""}, fromSeconds(8));
  ASSERT_EQ(summon.assignments.size(), 1u);
  EXPECT_EQ(summon.assignments[0].kind, AssignmentKind::kRetrieval);
}

CarStatus withMission(CarStatus s, MissionState m) {
  s.mission = m;
  return s;
}

// The driver asks for the car back before it has parked (the demo's world
// judged a car standing in the wrong place, waiting for a walker, parked).
// Sent out then, its place was freed as soon as its middle was seen outside
// it, while it still drove in.
TEST(ParkingService, ASummonOfACarStillParkingWaitsUntilItHasParked) {
  const Premises& map = loadMap("default.textproto");
  MemoryJournal journal;
  ParkingService service(map, withoutTrafficControl(), journal);
  const std::string place = service.onRequest(request("car-1", 1), fromSeconds(1)).assignments.at(0).place_id;
  CarStatus manoeuvring = withMission(parkedAt(map, "car-1", place), MissionState::kManoeuvring);
  manoeuvring.place_id.clear();
  manoeuvring.state.state.x += 2.5;  // beside its place, in the next one
  service.onCarStatus(manoeuvring, fromSeconds(2));
  const Effects summon = service.onOperator({3, "desk", 1, OperatorAction::kSummon, "", "car-1", ""}, fromSeconds(3));
  EXPECT_TRUE(summon.assignments.empty());
  EXPECT_TRUE(summon.commands.empty());
  EXPECT_EQ(service.counters().at("summons_held"), 1u);
  // Long past every hold's limit (90 s, 180 s), still manoeuvring, still stopped: still held.
  for (const MissionState m : {MissionState::kManoeuvring, MissionState::kStopped}) {
    const Effects later = service.onCarStatus(withMission(manoeuvring, m), fromSeconds(400));
    EXPECT_TRUE(later.assignments.empty()) << toString(m);
    EXPECT_EQ(service.state().place(place)->state, PlaceState::kReserved) << toString(m);
    EXPECT_EQ(service.state().place(place)->car_id, "car-1");
  }
  const Effects parked = service.onCarStatus(parkedAt(map, "car-1", place), fromSeconds(410));
  ASSERT_EQ(parked.assignments.size(), 1u);
  EXPECT_EQ(parked.assignments[0].kind, AssignmentKind::kRetrieval);
  ASSERT_EQ(parked.commands.size(), 1u);
  EXPECT_EQ(parked.commands[0].kind, CommandKind::kRetrieve);
  EXPECT_EQ(service.state().place(place)->state, PlaceState::kOccupied);
}

TEST(ParkingService, WithOneCarMovingAtATimeTheNextDriveWaitsForTheFirstToPark) {
  const Premises& map = loadMap("default.textproto");
  MemoryJournal journal;
  ServerConfig config = withoutTrafficControl();
  config.max_moving_cars = 1;
  ParkingService service(map, config, journal);
  const Effects first = service.onRequest(request("car-1", 1), fromSeconds(1));
  ASSERT_EQ(first.assignments.size(), 1u);
  const std::string place_1 = first.assignments[0].place_id;
  // car-2 arrives while car-1 drives: no answer yet, and a retry gets none either.
  EXPECT_TRUE(service.onRequest(request("car-2", 1), fromSeconds(2)).assignments.empty());
  EXPECT_EQ(service.counters().at("park_requests_held"), 1u);
  EXPECT_TRUE(service.onRequest(request("car-2", 1), fromSeconds(3)).assignments.empty());
  CarStatus driving = withMission(parkedAt(map, "car-1", place_1), MissionState::kDriving);
  driving.state.state.y += 6.0;
  EXPECT_TRUE(service.onCarStatus(driving, fromSeconds(10)).assignments.empty());
  // car-1 parks: car-2 gets its place, in the effects of that status.
  const Effects parked = service.onCarStatus(parkedAt(map, "car-1", place_1), fromSeconds(20));
  ASSERT_EQ(parked.assignments.size(), 1u);
  EXPECT_EQ(parked.assignments[0].car_id, "car-2");
  EXPECT_EQ(parked.assignments[0].request_id, 1u);
  EXPECT_EQ(parked.assignments[0].kind, AssignmentKind::kPlace);
  const std::string place_2 = parked.assignments[0].place_id;
  EXPECT_NE(place_2, place_1);
  // car-1's summon waits for car-2 (its assignment counts before its first status).
  EXPECT_TRUE(service.onOperator({21, "desk", 1, OperatorAction::kSummon, "", "car-1", ""}, fromSeconds(21))
                  .assignments.empty());
  EXPECT_EQ(service.counters().at("summons_held"), 1u);
  // A status car-1 sent before: still parked, nothing changes.
  EXPECT_TRUE(service.onCarStatus(parkedAt(map, "car-1", place_1), fromSeconds(22)).assignments.empty());
  const Effects released = service.onCarStatus(parkedAt(map, "car-2", place_2), fromSeconds(40));
  ASSERT_EQ(released.assignments.size(), 1u);
  EXPECT_EQ(released.assignments[0].car_id, "car-1");
  EXPECT_EQ(released.assignments[0].kind, AssignmentKind::kRetrieval);
  ASSERT_EQ(released.commands.size(), 1u);
  EXPECT_EQ(released.commands[0].kind, CommandKind::kRetrieve);
  // Summoned again (the driver asks twice) while on its way: nothing new.
  EXPECT_TRUE(service.onOperator({41, "desk", 2, OperatorAction::kSummon, "", "car-1", ""}, fromSeconds(41)).empty());
  EXPECT_EQ(service.counters().at("summons_repeated"), 1u);
  // car-2's summon waits for car-1 until car-1 is at the pick-up zone.
  EXPECT_TRUE(service.onOperator({42, "desk", 3, OperatorAction::kSummon, "", "car-2", ""}, fromSeconds(42))
                  .assignments.empty());
  CarStatus at_pickup = parkedAt(map, "car-1", place_1);
  at_pickup.state.state.y += 12.0;
  at_pickup.mission = MissionState::kAtPickup;
  at_pickup.place_id.clear();
  const Effects done = service.onCarStatus(at_pickup, fromSeconds(80));
  ASSERT_EQ(done.assignments.size(), 1u);
  EXPECT_EQ(done.assignments[0].car_id, "car-2");
  EXPECT_EQ(done.assignments[0].kind, AssignmentKind::kRetrieval);
}

TEST(ParkingService, AHeldDriveGoesWhenTheDriverFallsSilentOrWhenItHasWaitedTooLong) {
  const Premises& map = loadMap("default.textproto");
  for (const bool silent : {true, false}) {
    MemoryJournal journal;
    ServerConfig config = withoutTrafficControl();
    config.max_moving_cars = 1;
    ParkingService service(map, config, journal);
    const std::string place_1 = service.onRequest(request("car-1", 1), fromSeconds(1)).assignments.at(0).place_id;
    CarStatus driving = withMission(parkedAt(map, "car-1", place_1), MissionState::kDriving);
    service.onCarStatus(driving, fromSeconds(2));
    EXPECT_TRUE(service.onRequest(request("car-2", 1), fromSeconds(3)).assignments.empty());
    const Effects next = silent ? service.onCarSilent("car-1", fromSeconds(10))
                                : service.onCarStatus(driving, fromSeconds(3 + config.drive_hold_max_s));
    ASSERT_EQ(next.assignments.size(), 1u) << (silent ? "car-1 silent" : "held too long");
    EXPECT_EQ(next.assignments[0].car_id, "car-2");
    EXPECT_EQ(service.counters().contains("drives_held_too_long"), !silent);
  }
}

// With one car moving at a time, a summon held 180 s for the traffic goes
// then, but not into the aisle where another car manoeuvres near its place:
// that wait has its own 90 s, from when the manoeuvre was first seen.
TEST(ParkingService, ASummonHeldTooLongStillWaitsForAManoeuvreNearItsPlace) {
  const Premises& map = loadMap("default.textproto");
  for (const bool second_parks : {true, false}) {
    MemoryJournal journal;
    ServerConfig config = withoutTrafficControl();
    config.max_moving_cars = 1;
    ParkingService service(map, config, journal);
    const std::string place_1 = service.onRequest(request("car-1", 1), fromSeconds(1)).assignments.at(0).place_id;
    service.onCarStatus(parkedAt(map, "car-1", place_1), fromSeconds(2));
    const std::string place_2 = service.onRequest(request("car-2", 1), fromSeconds(3)).assignments.at(0).place_id;
    CarStatus driving = withMission(parkedAt(map, "car-2", place_2), MissionState::kDriving);
    driving.place_id.clear();
    driving.state.state.y += 6.0;
    service.onCarStatus(driving, fromSeconds(4));
    EXPECT_TRUE(service.onOperator({5, "desk", 1, OperatorAction::kSummon, "", "car-1", ""}, fromSeconds(5))
                    .assignments.empty());
    // From 170 s on car-2 manoeuvres near car-1's place: past the 180 s, held still.
    const CarStatus manoeuvring = manoeuvringNear(map, "car-2", place_1);
    EXPECT_TRUE(service.onCarStatus(manoeuvring, fromSeconds(170)).assignments.empty());
    EXPECT_TRUE(service.onCarStatus(manoeuvring, fromSeconds(186)).assignments.empty()) << "180 s of traffic control";
    EXPECT_TRUE(service.onCarStatus(manoeuvring, fromSeconds(255)).assignments.empty()) << "85 s of the manoeuvre";
    const Effects next = second_parks ? service.onCarStatus(parkedAt(map, "car-2", place_2), fromSeconds(256))
                                      : service.onCarStatus(manoeuvring, fromSeconds(261));
    ASSERT_EQ(next.assignments.size(), 1u) << (second_parks ? "car-2 parked" : "91 s of the manoeuvre");
    EXPECT_EQ(next.assignments[0].car_id, "car-1");
    EXPECT_EQ(next.assignments[0].kind, AssignmentKind::kRetrieval);
    EXPECT_EQ(service.counters().contains("drives_held_too_long"), !second_parks);
  }
}

TEST(ParkingService, WithoutALimitOnMovingCarsEveryRequestIsAnsweredAtOnce) {
  const Premises& map = loadMap("default.textproto");
  MemoryJournal journal;
  ParkingService service(map, withoutTrafficControl(), journal);
  for (int i = 1; i <= 5; ++i) {
    EXPECT_EQ(service.onRequest(request(fmt::format("car-{}", i), 1), fromSeconds(i)).assignments.size(), 1u);
  }
  EXPECT_FALSE(service.counters().contains("park_requests_held"));
}

TEST(ParkingService, OperationStopAndResumeCommandEveryCar) {
  const Premises& map = loadMap("small.textproto");
  MemoryJournal journal;
  ParkingService service(map, withoutTrafficControl(), journal);
  const Effects stop = service.onOperator({1, "desk", 1, OperatorAction::kOperationStop, "", "", "fire alarm"}, 1);
  ASSERT_EQ(stop.commands.size(), 1u);
  EXPECT_EQ(stop.commands[0].car_id, kAllCars);
  EXPECT_EQ(stop.commands[0].kind, CommandKind::kStop);
  EXPECT_EQ(service.onRequest(request("car-1", 1), 2).assignments.at(0).refusal_reason, RefusalReason::kOperationStopped);
  const Effects resume = service.onOperator({3, "desk", 2, OperatorAction::kOperationResume, "", "", ""}, 3);
  EXPECT_EQ(resume.commands.at(0).kind, CommandKind::kRun);
  EXPECT_EQ(service.onRequest(request("car-1", 2), 4).assignments.at(0).kind, AssignmentKind::kPlace);
}

TEST(ParkingService, AnUnknownVehicleInAReservedPlaceMovesTheCarElsewhere) {
  const Premises& map = loadMap("small.textproto");
  MemoryJournal journal;
  ServerConfig config = withoutTrafficControl();
  config.standing_vehicle_s = 5.0;
  ParkingService service(map, config, journal);
  const std::string place = service.onRequest(request("car-1", 1), 0).assignments.at(0).place_id;
  const Vec2 spot = map.findPlace(place)->pose.translation();
  Effects fx;
  for (int t = 0; t <= 6; ++t) fx.merge(service.onVehicleDetections({spot}, fromSeconds(t)));
  EXPECT_EQ(service.state().place(place)->state, PlaceState::kOccupied);
  EXPECT_EQ(service.state().place(place)->car_id, kUnknownVehicle);
  ASSERT_EQ(fx.assignments.size(), 1u);
  EXPECT_NE(fx.assignments[0].place_id, place);
  EXPECT_EQ(fx.assignments[0].revision, 2u) << "a replacement assignment";
  EXPECT_EQ(service.state().place(fx.assignments[0].place_id)->car_id, "car-1");
}

TEST(ParkingService, SilentCarsAreFlaggedOnTheirPlaceAndInvalidRequestsRefusedOnlyWithoutAnAnswer) {
  const Premises& map = loadMap("small.textproto");
  MemoryJournal journal;
  ParkingService service(map, withoutTrafficControl(), journal);
  service.onRequest(request("car-1", 1), 1);
  const Effects silent = service.onCarSilent("car-1", 2);
  ASSERT_EQ(silent.places.size(), 1u);
  EXPECT_TRUE(silent.places[0].car_unresponsive);
  EXPECT_EQ(silent.places[0].state, PlaceState::kReserved);
  EXPECT_TRUE(service.onCarSilent("car-1", 3).empty()) << "said once";
  EXPECT_FALSE(service.onCarBack("car-1", 4).places.at(0).car_unresponsive);
  // car-1 has an answer: a forged bad request in its name changes nothing.
  EXPECT_TRUE(service.onInvalidRequest("car-1", 9, "bad", 5).empty());
  const Effects refused = service.onInvalidRequest("car-2", 1, "non_finite: ...", 6);
  ASSERT_EQ(refused.assignments.size(), 1u);
  EXPECT_EQ(refused.assignments[0].refusal_reason, RefusalReason::kInvalidRequest);
  // Its next, valid, request is served.
  EXPECT_EQ(service.onRequest(request("car-2", 2), 7).assignments.at(0).kind, AssignmentKind::kPlace);
}

TEST(ParkingService, ACarInTheWrongPlaceTakesItAndTheCarItWasForGetsAnother) {
  const Premises& map = loadMap("small.textproto");
  MemoryJournal journal;
  ParkingService service(map, withoutTrafficControl(), journal);
  const std::string a = service.onRequest(request("car-a", 1), 1).assignments.at(0).place_id;
  const std::string b = service.onRequest(request("car-b", 1), 2).assignments.at(0).place_id;
  ASSERT_NE(a, b);
  // car-a parks in car-b's place.
  const Effects fx = service.onCarStatus(parkedAt(map, "car-a", b), 3);
  EXPECT_EQ(service.state().place(b)->state, PlaceState::kOccupied);
  EXPECT_EQ(service.state().place(b)->car_id, "car-a");
  EXPECT_EQ(service.counters().at("wrong_place"), 1u);
  ASSERT_EQ(fx.assignments.size(), 1u) << "car-b is moved";
  EXPECT_EQ(fx.assignments[0].car_id, "car-b");
  EXPECT_NE(fx.assignments[0].place_id, b);
  EXPECT_EQ(service.state().place(fx.assignments[0].place_id)->car_id, "car-b");
}

TEST(ParkingService, IllegalTransitionsAreRejected) {
  const Premises& map = loadMap("small.textproto");
  MemoryJournal journal;
  ParkingService service(map, withoutTrafficControl(), journal);
  service.onRequest(request("car-1", 1), 1);
  const std::string place = *service.state().placeOf("car-1");
  // Out of service while reserved: refused, nothing written.
  journal.sync();
  const auto before = journal.durable.size();
  service.onOperator({2, "desk", 1, OperatorAction::kPlaceOutOfService, place, "", ""}, 2);
  journal.sync();
  EXPECT_EQ(journal.durable.size(), before);
  EXPECT_EQ(service.counters().at("illegal_transition"), 1u);
  EXPECT_FALSE(service.state().transition(place, PlaceEvent::kOccupy, "car-2").has_value());
}

// Thousands of random steps: requests, retries, stale retries, parking
// reports, summons and departures, operator actions, restarts from the
// journal. Invariants: no place is held by two cars, no car holds two places,
// every new request is answered once, a retry gets the same answer, and a
// restart restores the same state.
TEST(ParkingService, RandomStepsKeepTheInvariants) {
  const Premises& map = loadMap("default.textproto");
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    std::mt19937_64 rng(seed);
    MemoryJournal journal;
    auto service = std::make_unique<ParkingService>(map, withoutTrafficControl(), journal);
    std::map<std::string, std::uint64_t> next_id;
    std::map<std::string, Assignment> answers;  // last answer per car
    const auto pick = [&](int n) { return static_cast<int>(rng() % n); };
    TimeNs t = 0;
    for (int step = 0; step < 3000; ++step) {
      t += fromSeconds(0.1);
      const std::string car = fmt::format("car-{}", pick(80));
      const int action = pick(100);
      Effects fx;
      if (action < 40) {
        const std::uint64_t id = ++next_id[car];
        fx = service->onRequest(request(car, id), t);
        ASSERT_EQ(fx.assignments.size(), 1u) << "every new request is answered once";
        EXPECT_EQ(fx.assignments[0].request_id, id);
        answers[car] = fx.assignments[0];
      } else if (action < 50 && answers.contains(car)) {
        fx = service->onRequest(request(car, answers[car].request_id), t);
        ASSERT_EQ(fx.assignments.size(), 1u);
        EXPECT_EQ(fx.assignments[0].place_id, answers[car].place_id);
        EXPECT_EQ(fx.assignments[0].revision, answers[car].revision);
        EXPECT_EQ(fx.assignments[0].kind, answers[car].kind);
      } else if (action < 53 && next_id[car] > 1) {
        fx = service->onRequest(request(car, next_id[car] - 1), t);
        EXPECT_TRUE(fx.assignments.empty()) << "a stale retry gets no new answer";
      } else if (action < 70) {
        if (const auto held = service->state().placeOf(car)) fx = service->onCarStatus(parkedAt(map, car, *held), t);
      } else if (action < 78) {
        fx = service->onOperator({t, "desk", 1, OperatorAction::kSummon, "", car, ""}, t);
      } else if (action < 86) {
        if (const auto held = service->state().placeOf(car)) {
          CarStatus s = parkedAt(map, car, *held);
          s.mission = MissionState::kDriving;
          s.state.state.y += 6.0;
          fx = service->onCarStatus(s, t);
        }
      } else if (action < 91) {
        const std::string place = map.places[pick(static_cast<int>(map.places.size()))].id;
        fx = service->onOperator({t, "desk", 1, pick(2) ? OperatorAction::kPlaceOutOfService
                                                        : OperatorAction::kPlaceInService,
                                  place, "", ""},
                                 t);
      } else if (action < 93) {
        fx = service->onOperator({t, "desk", 1, pick(2) ? OperatorAction::kOperationStop
                                                        : OperatorAction::kOperationResume,
                                  "", "", ""},
                                 t);
      } else if (action < 96) {
        // Restart: a new service from what the journal made durable.
        journal.sync();
        const auto places_before = service->state().places();
        RestoredState restored;
        restored.entries = journal.durable;
        service = std::make_unique<ParkingService>(map, withoutTrafficControl(), journal, restored);
        ASSERT_EQ(service->state().places().size(), places_before.size());
        for (const auto& [id, hold] : places_before) {
          ASSERT_EQ(service->state().place(id)->state, hold.state) << id;
          ASSERT_EQ(service->state().place(id)->car_id, hold.car_id) << id;
        }
      }
      for (const Assignment& a : fx.assignments) answers[a.car_id] = a;
      journal.sync();
      // Invariants.
      std::map<std::string, int> held_by;
      for (const auto& [id, hold] : service->state().places()) {
        if ((hold.state == PlaceState::kReserved || hold.state == PlaceState::kOccupied) &&
            hold.car_id != kUnknownVehicle) {
          ASSERT_EQ(++held_by[hold.car_id], 1) << hold.car_id << " holds two places at step " << step;
        }
      }
    }
  }
}

}  // namespace
}  // namespace avp::parking
