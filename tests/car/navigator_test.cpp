// The Navigator in closed loop with the simulator (no DDS): into a place of
// the default map from the aisle, and out of it in reverse to a point down
// the aisle, judged by the simulator (its collision monitor, its notion of
// parked).
#include <gtest/gtest.h>

#include <functional>
#include <random>
#include <sstream>

#include "avp/car/future_sources.hpp"
#include "avp/car/car_agent.hpp"
#include "avp/car/navigator.hpp"
#include "avp/car/zone_stop.hpp"
#include "avp/parking/route_planner.hpp"
#include "avp/premises/premises_loader.hpp"
#include "avp/sim/world.hpp"

namespace avp::car {
namespace {

sim::Scenario withParked(std::vector<std::string> places) {
  sim::Scenario s;
  s.parked_places = std::move(places);
  return s;
}

struct Loop {
  Premises premises = *loadPremisesFile(AVP_DEFAULT_MAP);
  sim::WorldConfig config = [] {
    sim::WorldConfig c;
    c.pedestrians.count = 0;
    c.occupied_places = 0;
    c.infrastructure_sensors = false;
    return c;
  }();
  sim::World world;
  VehicleModel model{config.vehicle};
  std::unique_ptr<FutureModel> future;
  std::unique_ptr<Navigator> navigator;
  double min_speed = 0.0;
  std::vector<NavPhase> phases;
  std::function<void(const sim::SimCar&)> watch;  // after every physics step
  std::function<bool()> there;                     // arrived also when this holds

  // `parked`: places with a parked car in them (the world's, known to the car exactly).
  // `nodes`: the planner's tree nodes per cycle.
  explicit Loop(const VehicleState& start, NavigatorConfig nc = {}, std::vector<std::string> parked = {},
                long nodes = 150)
      : world(premises, config, withParked(std::move(parked))) {
    world.spawnCar("ego", start);
    // What the car agent keeps out of: the map's solids and the parked cars.
    std::vector<Polygon> statics;
    for (const sim::StaticShape& s : world.scene().statics) statics.push_back(s.polygon);
    future = std::make_unique<FutureModel>(StaticObstacleField(premises.bounds, statics, 0.025),
                                           carCover(config.vehicle, 0.04));
    future->setSpeedMargin(0.08);
    PmpConfig pc;
    pc.max_nodes = nodes;
    pc.max_wall_s = 0.0;
    pc.horizon_s = 8.0;
    navigator = std::make_unique<Navigator>(model, *future, pc, nc);
  }

  // Until the navigator has arrived, or the time limit.
  bool run(double limit_s) {
    while (toSeconds(world.now()) < limit_s) {
      const double now = toSeconds(world.now());
      navigator->cycle(world.car("ego")->state(), now);
      if (phases.empty() || phases.back() != navigator->phase()) phases.push_back(navigator->phase());
      if (navigator->phase() == NavPhase::kArrived || (there && there())) return true;
      if (std::getenv("NAV_TRACE") && std::fmod(now + 1e-6, 1.0) < 0.1) {
        const VehicleState e = world.car("ego")->state();
        std::fprintf(stderr, "t %.1f (%.2f %.2f %.2f %.2f) phase %d following %d\n", now, e.x, e.y, e.heading, e.speed,
                     static_cast<int>(navigator->phase()), navigator->driver().followingPath());
      }
      for (int k = 0; k < 2; ++k) {
        world.command("ego", navigator->command(world.car("ego")->state(), toSeconds(world.now())));
        world.advanceTo(world.now() + fromSeconds(0.05));
        min_speed = std::min(min_speed, world.car("ego")->state().speed);
        if (watch) watch(*world.car("ego"));
      }
      (void)world.takeOutputs();
    }
    return false;
  }
};

// The simulator's judgement after a parking: at rest in `place` long
// enough, and no collision on the way.
void expectParkedIn(Loop& loop, const std::string& place) {
  loop.world.advanceTo(loop.world.now() + fromSeconds(3.0));
  EXPECT_EQ(loop.world.parkedPlace("ego").value_or("none"), place);
  EXPECT_TRUE(loop.world.collisionMonitor().collisions().empty());
}

// A run toward the place that `loop`'s navigator was sent to: whether the
// car arrived, the farthest it went from the place's goal, and where it
// ended with the last remedy it tried (for a failure's message).
struct ParkingRun {
  bool arrived = false;
  double farthest_m = 0.0;
  std::string story;
};
ParkingRun runIntoThePlace(Loop& loop, double limit_s) {
  ParkingRun r;
  const Vec2 goal = loop.navigator->finalGoal().pose.translation();
  loop.watch = [&](const sim::SimCar& car) {
    r.farthest_m = std::max(r.farthest_m, (car.state().pose().translation() - goal).norm());
  };
  r.arrived = loop.run(limit_s);
  loop.watch = nullptr;
  const VehicleState end = loop.world.car("ego")->state();
  const Navigator::Remedy& remedy = loop.navigator->lastRemedy();
  std::ostringstream story;
  story << "at " << end.x << ", " << end.y << ", " << end.heading << "; last remedy " << remedy.what << " at "
        << remedy.t << ": " << remedy.check.free << " of " << remedy.check.samples << " free, stopped by "
        << static_cast<int>(remedy.check.stopped_by);
  r.story = story.str();
  return r;
}

TEST(Navigator, ParksForwardIntoAPlaceFromTheAisle) {
  Loop loop(VehicleState{20.0, 7.0, 0.0, 0.0, 0.0});
  const Place& place = *loop.premises.findPlace("A10");
  loop.navigator->toPlace({Pose2(20.0, 7.0, 0.0)}, place);
  const bool arrived = loop.run(90.0);
  const VehicleState end = loop.world.car("ego")->state();
  ASSERT_TRUE(arrived) << "at " << end.x << ", " << end.y << ", " << end.heading << " goal "
                       << loop.navigator->finalGoal().pose.x() << ", " << loop.navigator->finalGoal().pose.y() << ", "
                       << loop.navigator->finalGoal().pose.heading();
  EXPECT_TRUE(std::find(loop.phases.begin(), loop.phases.end(), NavPhase::kManoeuvring) != loop.phases.end());
  expectParkedIn(loop, "A10");
}

// 0.46 m from the manoeuvre's goal (beyond its 0.4 m) but inside the place's
// markings: parked; 0.55 m to the side, over the line by 0.2 m: not yet.
TEST(Navigator, ACarAtRestWithinThePlacesLinesHasArrived) {
  for (const auto& [lateral, inside] : {std::pair{0.3, true}, std::pair{0.55, false}}) {
    const Premises premises = *loadPremisesFile(AVP_DEFAULT_MAP);
    const Place& place = *premises.findPlace("A10");
    const Pose2 at = VehicleParams{}.rearAxleFor(place.pose * Pose2(0.0, lateral, 0.0));
    Loop loop(VehicleState{at.x(), at.y(), at.heading(), 0.0, 0.0});
    loop.navigator->toPlace({at}, place);
    const double from_goal = (loop.navigator->finalGoal().pose.translation() - at.translation()).norm();
    ASSERT_GT(from_goal, loop.navigator->finalGoal().tolerance_m);
    loop.navigator->cycle(loop.world.car("ego")->state(), 0.0);
    EXPECT_EQ(loop.navigator->phase() == NavPhase::kArrived, inside) << "lateral offset " << lateral;
  }
}

// Stopped in the place, square to it but 0.6 m beside its middle line (over
// the line by 0.25 m), toward the empty place beside it, with the planner
// all but stopped (one tree node a cycle: in the demo, among walkers, it
// found no way): the car backs out straight onto the line and drives in
// again, never leaving the place's mouth (the way back to the manoeuvre's
// start is 10 m and more).
TEST(Navigator, SquaresUpInAPlaceItEnteredBesideTheLine) {
  for (const auto& [lateral, neighbour] : {std::pair{0.6, "A09"}, std::pair{-0.6, "A11"}}) {
    const Premises premises = *loadPremisesFile(AVP_DEFAULT_MAP);
    const Place& place = *premises.findPlace("A10");
    const Pose2 at = VehicleParams{}.rearAxleFor(place.pose * Pose2(0.0, lateral, 0.0)) * Pose2(-0.35, 0.0, 0.0);
    NavigatorConfig nc;
    nc.refresh_within_m = 0.0;  // the neighbour is known from the start
    Loop loop(VehicleState{at.x(), at.y(), at.heading(), 0.0, 0.0}, nc, {neighbour}, 1);
    loop.navigator->toPlace({Pose2(place.pose.x() - 6.0, 8.55, 0.0), Pose2(place.pose.x(), 8.55, 0.0)}, place);
    // It came along the manoeuvre's path.
    for (const Pose2& p : loop.navigator->entry()->manoeuvre.path) loop.navigator->follower()->localGoal(p);
    ASSERT_TRUE(loop.navigator->follower()->inPrecisePart());
    ASSERT_GT(loop.future->staticClearance(at), 0.0) << "lateral " << lateral;
    const ParkingRun run = runIntoThePlace(loop, 60.0);
    ASSERT_TRUE(run.arrived) << "lateral " << lateral << ": " << run.story;
    EXPECT_STREQ(loop.navigator->lastRemedy().what, "square up");
    EXPECT_GE(loop.navigator->retries(), 1);
    EXPECT_LT(run.farthest_m, 5.5) << "lateral " << lateral;
    expectParkedIn(loop, "A10");
  }
}

// Turned into A01 too late, 0.65 rad from square, the front toward A02's
// car, with the planner all but stopped: the forward path from here would
// graze A02's car; the car backs up 1.5 m and goes in forward, within 6 m
// of the place's goal all along (back at the manoeuvre's start it would be
// 9-10 m away).
TEST(Navigator, ShuntsIntoAPlaceItTurnedIntoTooLate) {
  const Premises premises = *loadPremisesFile(AVP_DEFAULT_MAP);
  const Place& place = *premises.findPlace("A01");
  NavigatorConfig nc;
  nc.refresh_within_m = 0.0;
  const VehicleState start{15.25, 8.75, -0.90, 0.0, 0.0};
  Loop loop(start, nc, {"A02"}, 1);
  loop.navigator->toPlace({Pose2(3.5, 8.55, 0.0), Pose2(10.5, 8.55, 0.0), Pose2(20.0, 8.55, 0.0)}, place);
  for (const Pose2& p : loop.navigator->entry()->manoeuvre.path) {
    if ((p.translation() - start.pose().translation()).norm() < 1.0) {
      loop.navigator->follower()->localGoal(p);
      break;
    }
    loop.navigator->follower()->localGoal(p);
  }
  ASSERT_TRUE(loop.navigator->follower()->inPrecisePart());
  ASSERT_GT(loop.future->staticClearance(start.pose()), 0.0);
  const ParkingRun run = runIntoThePlace(loop, 60.0);
  ASSERT_TRUE(run.arrived) << run.story;
  EXPECT_STREQ(loop.navigator->lastRemedy().what, "shunt");
  EXPECT_LT(run.farthest_m, 6.0);
  expectParkedIn(loop, "A01");
}

TEST(Navigator, LeavesAPlaceInReverseAndDrivesDownTheAisle) {
  const Premises premises = *loadPremisesFile(AVP_DEFAULT_MAP);
  const Place& place = *premises.findPlace("A10");
  const Pose2 parked = VehicleParams{}.rearAxleFor(place.pose) * Pose2(-0.35, 0.0, 0.0);
  Loop loop(VehicleState{parked.x(), parked.y(), parked.heading(), 0.0, 0.0});
  PlanGoal goal;
  goal.pose = Pose2(52.0, 7.0, 0.0);
  goal.tolerance_m = 1.0;
  std::vector<Pose2> itinerary;
  for (double x = place.pose.x(); x <= 52.0; x += 1.0) itinerary.emplace_back(x, 7.0, 0.0);
  loop.navigator->toPose(itinerary, goal, &place, parked);
  ASSERT_EQ(loop.navigator->phase(), NavPhase::kLeaving);
  ASSERT_TRUE(loop.run(90.0));
  EXPECT_LT(loop.min_speed, -0.2);  // it reversed out
  EXPECT_LT((loop.world.car("ego")->state().pose().translation() - goal.pose.translation()).norm(), 1.0);
  EXPECT_TRUE(loop.world.collisionMonitor().collisions().empty());
}

// Every pose the pick-up stop accepts (drawn at random within its
// tolerances, and its four extreme corners) has the car's middle 0.5 m or
// more inside the zone, on both maps' zones.
TEST(ZoneStop, EveryAcceptedPoseHasTheMiddleInsideTheZoneByTheMargin) {
  const VehicleParams params;
  for (const char* map : {AVP_DEFAULT_MAP, AVP_SMALL_MAP}) {
    const Zone zone = loadPremisesFile(map)->pick_up;
    const PlanGoal goal = zoneStop(zone, M_PI, params, 0.5);
    ASSERT_TRUE(goal.heading_matters);
    EXPECT_TRUE(middleInZone(zone, goal.pose, params, 0.5));
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    int accepted = 0;
    for (int k = 0; k < 20000; ++k) {
      const bool extreme = k < 4;
      const double r = extreme ? goal.tolerance_m : goal.tolerance_m * std::abs(unit(rng));
      const double bearing = extreme ? (k % 2) * M_PI / 2 : M_PI * unit(rng);
      const double dh = extreme ? (k < 2 ? 1 : -1) * goal.tolerance_rad : goal.tolerance_rad * unit(rng);
      const Pose2 p(goal.pose.x() + r * std::cos(bearing), goal.pose.y() + r * std::sin(bearing),
                    goal.pose.heading() + dh);
      if (!goalSatisfied(goal, p)) continue;
      ++accepted;
      ASSERT_TRUE(middleInZone(zone, p, params, 0.5)) << map << ": " << p.x() << ", " << p.y() << ", " << p.heading();
    }
    EXPECT_GT(accepted, 19000);
    // Not vacuous: 1.1 m to the side of the stop is outside.
    EXPECT_FALSE(middleInZone(zone, goal.pose * Pose2(0.0, 1.1, 0.0), params, 0.5));
  }
}

TEST(ZoneStop, TheItineraryEndsWhereItEntersTheZone) {
  const Zone zone = loadPremisesFile(AVP_DEFAULT_MAP)->pick_up;  // x 0.5..6.5, y 24.15..27.15
  std::vector<Pose2> itinerary;
  for (double x = 12.0; x >= 3.0; x -= 1.0) itinerary.emplace_back(x, 25.65, M_PI);
  const std::vector<Pose2> into = itineraryIntoZone(itinerary, zone);
  ASSERT_EQ(into.size(), 6u);  // 12 .. 7
  EXPECT_DOUBLE_EQ(into.back().x(), 7.0);
  EXPECT_EQ(itineraryIntoZone({Pose2(3.0, 25.65, M_PI)}, zone).size(), 1u);
}

// Down the northern aisle to the pick-up: the car stops with its true middle
// inside the zone, as the world would collect it.
TEST(Navigator, StopsInThePickUpZoneFromTheAisle) {
  Loop loop(VehicleState{20.0, 25.65, M_PI, 0.0, 0.0});
  const Zone& zone = loop.premises.pick_up;
  std::vector<Pose2> itinerary;
  for (double x = 20.0; x >= 3.5; x -= 0.5) itinerary.emplace_back(x, 25.65, M_PI);
  const PlanGoal goal = zoneStop(zone, M_PI, loop.config.vehicle, 0.5);
  loop.navigator->toPose(itineraryIntoZone(itinerary, zone), goal);
  ASSERT_TRUE(loop.run(90.0));
  const sim::SimCar& car = *loop.world.car("ego");
  EXPECT_TRUE(zone.area.shrunk(0.5).contains(car.footprint().pose().translation()))
      << car.footprint().pose().x() << ", " << car.footprint().pose().y();
  EXPECT_TRUE(loop.world.collisionMonitor().collisions().empty());
}

// The itinerary the server gives from A01's approach node to the pick-up
// (the lane graph's route with its lanes' widths and speed limits): west
// along aisle 1, north up the west aisle, west along aisle 2.
std::vector<LaneWaypoint> fromA01ToThePickUp(const Premises& premises, const VehicleParams& vehicle) {
  const LaneGraph& g = premises.lane_graph;
  const parking::RoutePlanner planner(g);
  const auto r = planner.plan(*g.nodeIndex("a1_01"), *g.nodeIndex("pickup"));
  return laneWaypoints(g, planner.itinerary(*r, vehicle.minTurningRadius()));
}

// Out of A01 for the pick-up zone, as the car agent is sent there (the
// server's itinerary, the zone's stop), from `parked`: nose in at the
// place's stop, or backed in; with cars parked in `taken`. Records the car's
// heading when the planner takes the drive over from the way out.
struct OutOfA01 {
  Premises premises = *loadPremisesFile(AVP_DEFAULT_MAP);
  const Place& place = *premises.findPlace("A01");
  const Zone& zone = premises.pick_up;
  Pose2 parked;
  Loop loop;
  double handover_heading = NAN;

  explicit OutOfA01(bool tail_first = false, std::vector<std::string> taken = {}, NavigatorConfig nc = {})
      : parked(tail_first ? VehicleParams{}.rearAxleFor(place.pose * Pose2(0.0, 0.0, M_PI)) * Pose2(0.5, 0.0, 0.0)
                          : VehicleParams{}.rearAxleFor(place.pose) * Pose2(-0.35, 0.0, 0.0)),
        loop(VehicleState{parked.x(), parked.y(), parked.heading(), 0.0, 0.0}, nc, std::move(taken)) {}

  void leave() {
    loop.navigator->toPose(itineraryIntoZone(fromA01ToThePickUp(premises, loop.config.vehicle), zone),
                           zoneStop(zone, M_PI, loop.config.vehicle, 0.5), &place, parked);
    // Arrived as the car agent judges the pick-up (CarAgent::report: at
    // rest, its middle in the zone, whatever the navigator says), here on
    // the true middle and 0.5 m inside (the agent asks 0.1 m, or 3 sigma of
    // its estimate).
    loop.there = [this] {
      const VehicleState& s = loop.world.car("ego")->state();
      return std::abs(s.speed) < CarAgentConfig{}.at_rest_speed && middleInZone(zone, s.pose(), loop.config.vehicle, 0.5);
    };
  }
  // Loop::run, `also` called after every physics step too.
  bool run(double limit_s, const std::function<void(const sim::SimCar&)>& also = {}) {
    loop.watch = [&](const sim::SimCar& c) {
      if (std::isnan(handover_heading) && loop.navigator->phase() == NavPhase::kDriving) {
        handover_heading = c.state().heading;
      }
      if (also) also(c);
    };
    const bool arrived = loop.run(limit_s);
    loop.watch = nullptr;
    return arrived;
  }
  const VehicleState& car() const { return loop.world.car("ego")->state(); }
  std::string where() const {
    std::ostringstream out;
    out << "at " << car().x << ", " << car().y << ", " << car().heading;
    return out.str();
  }
  // The true middle in the zone, and no collision on the way.
  void expectInTheZoneUnhurt() const {
    EXPECT_TRUE(zone.area.contains(loop.world.car("ego")->footprint().pose().translation()));
    EXPECT_TRUE(loop.world.collisionMonitor().collisions().empty());
  }
  // Facing down the aisle (pi) when the planner took over: the way out was driven.
  void expectTheWayOutDriven() const {
    EXPECT_LT(std::abs(normalizeAngle(handover_heading - M_PI)), 0.6) << "the planner took over at " << handover_heading;
  }
};

// Out of A01 (nose in, next to the drop-off's corner) and round two corners
// to the pick-up: the car stops with its true middle in the zone.
TEST(Navigator, LeavesAPlaceForThePickUpZone) {
  OutOfA01 out;
  out.leave();
  ASSERT_TRUE(out.run(150.0)) << out.where();
  out.expectInTheZoneUnhurt();
}

// Half way out of A01 the drive is stopped (an emergency stop, an order) and
// goes on: the rest of the way out is driven as a path, and the planner takes
// the car on only once it faces down the aisle. (Left to the planner there,
// facing south-west, a car in the demo drove off into the open floor beyond
// the row's end.)
TEST(Navigator, DrivesTheRestOfAWayOutThatWasCutShort) {
  OutOfA01 out;
  out.leave();
  double cut_heading = NAN;
  const bool arrived = out.run(150.0, [&](const sim::SimCar& car) {
    const VehicleState s = car.state();
    if (std::isnan(cut_heading) && (s.pose().translation() - out.parked.translation()).norm() > 1.5) {
      cut_heading = s.heading;
      out.loop.navigator->stop(s, toSeconds(out.loop.world.now()));
      out.loop.navigator->resume();
    }
  });
  ASSERT_TRUE(arrived) << out.where();
  // Not vacuous: cut where the car was still turning out (down the aisle is pi).
  ASSERT_GT(std::abs(normalizeAngle(cut_heading - M_PI)), 1.0);
  out.expectTheWayOutDriven();
  out.expectInTheZoneUnhurt();
}

// No way out of A01 keeps its room (what the laser sees across the aisle,
// 1.7 m from the place's mouth): the car stands in the place, planning its
// way out again, and leaves by it once the aisle is clear. (Given to the
// planner at once, a car in the demo backed out and on, in reverse, 10 m up
// the west aisle.)
TEST(Navigator, WaitsInThePlaceUntilAWayOutKeepsItsRoom) {
  OutOfA01 out;
  std::vector<Vec2> across;
  for (double x = 8.0; x <= 24.0; x += 0.1) across.emplace_back(x, 7.0);
  out.loop.future->setOccupiedPoints(across, 0.05);
  out.leave();
  ASSERT_FALSE(out.loop.run(10.0));
  EXPECT_EQ(out.loop.navigator->phase(), NavPhase::kLeaving);
  EXPECT_LT((out.car().pose().translation() - out.parked.translation()).norm(), 0.05);
  out.loop.future->setOccupiedPoints({}, 0.05);
  double first_speed = 0.0;
  const bool arrived = out.run(160.0, [&](const sim::SimCar& c) {
    if (first_speed == 0.0 && std::abs(c.state().speed) > 0.1) first_speed = c.state().speed;
  });
  ASSERT_TRUE(arrived) << out.where();
  // Out in reverse by the way out, facing down the aisle (pi) when the planner takes over.
  EXPECT_LT(first_speed, 0.0);
  out.expectTheWayOutDriven();
  out.expectInTheZoneUnhurt();
}

// Parked in A01 with something the laser sees 0.02 m from the car's cover
// beside it, to the east or to the west (less room than the 0.04 m the
// manoeuvres keep): the car backs out straight before it turns, keeping no
// less room than it has where it stands, and leaves at once. (Turning at
// once and asked for 0.04 m everywhere, it found no way out at all and
// stood until the planner took it.)
TEST(Navigator, LeavesAPlaceItStandsTightInStraightFirst) {
  for (const double side : {1.0, -1.0}) {
    SCOPED_TRACE(side > 0 ? "points to the east" : "points to the west");
    OutOfA01 out;
    // A column of points beside the car, moved out until its cover is 0.02 m from them.
    const double x0 = out.place.pose.x();
    std::vector<Vec2> column;
    for (double x = x0 + side * 1.0; std::abs(x - x0) < 2.0; x += side * 0.005) {
      column.clear();
      for (double y = 0.8; y <= 5.0; y += 0.1) column.emplace_back(x, y);
      out.loop.future->setOccupiedPoints(column, 0.05);
      if (out.loop.future->staticClearance(out.parked) >= 0.02) break;
    }
    ASSERT_NEAR(out.loop.future->staticClearance(out.parked), 0.02, 0.005);
    out.leave();
    double moved_at = NAN;
    const bool arrived = out.run(150.0, [&](const sim::SimCar& c) {
      if (std::isnan(moved_at) && std::abs(c.state().speed) > 0.1) moved_at = toSeconds(out.loop.world.now());
    });
    ASSERT_TRUE(arrived) << out.where();
    EXPECT_LT(moved_at, 5.0);
    out.expectTheWayOutDriven();
    EXPECT_TRUE(out.loop.world.collisionMonitor().collisions().empty());
  }
}

// Parked 0.1 and 0.25 m deeper in A01 than its stop (the estimate of a car
// at rest wanders so; the stop's cover is 0.07 m from the wall's margin):
// in its model the car stands in the wall, and without the slack the car
// agent gives it there (updateFieldSlack) no way out was ever free.
void leaveFromTooDeepIn(bool lane_planning) {
  NavigatorConfig nc;
  nc.lane_planning = lane_planning;
  for (const double deeper : {0.1, 0.25}) {
    SCOPED_TRACE(deeper);
    OutOfA01 out(false, {}, nc);
    out.parked = out.parked * Pose2(deeper, 0.0, 0.0);
    out.loop.world.~World();
    new (&out.loop.world) sim::World(out.loop.premises, out.loop.config, withParked({}));
    out.loop.world.spawnCar("ego", VehicleState{out.parked.x(), out.parked.y(), out.parked.heading(), 0.0, 0.0});
    ASSERT_LT(out.loop.future->staticClearance(out.parked), -0.02);
    out.leave();
    const bool arrived = out.run(150.0, [&](const sim::SimCar& c) {
      const NavPhase phase = out.loop.navigator->phase();
      updateFieldSlack(*out.loop.future, c.state().pose(), phase == NavPhase::kLeaving && std::abs(c.state().speed) < 0.05);
    });
    ASSERT_TRUE(arrived) << out.where();
    out.expectTheWayOutDriven();
    out.expectInTheZoneUnhurt();
    if (lane_planning) {
      EXPECT_LT(std::abs(normalizeAngle(out.car().heading - M_PI)), 0.2) << "on the lane's heading at the stop";
    }
    EXPECT_EQ(out.loop.future->fieldSlack(), 0.0) << "gone once the car is out";
  }
}

TEST(Navigator, LeavesAPlaceItStandsTooDeepIn) { leaveFromTooDeepIn(false); }

// The same along the lanes: round the corner into aisle 2 the car comes
// 0.8 m off the lane's line, 1.5 m short of the zone's stop, and stops part
// way onto the line on the lane's heading (LaneStop::squeeze off).
TEST(Navigator, OnTheLaneLeavesAPlaceItStandsTooDeepInForThePickUp) { leaveFromTooDeepIn(true); }

// Stopped on its way with its tail in pillar-1's margin (where an emergency
// brake left car-1 in a 1-car demo; no plan starts in collision, and it
// stood there 440 s): once it has stood still 5 s the slack lets it drive
// out and on, never deeper in; without the slack it never moves.
TEST(Navigator, DrivesOnFromAPillarsMarginItStoppedIn) {
  const Pose2 start(13.47, 15.56, -1.10);
  for (const bool slack : {true, false}) {
    SCOPED_TRACE(slack);
    Loop loop(VehicleState{start.x(), start.y(), start.heading(), 0.0, 0.0});
    const double overlap = -loop.future->fieldClearance(start);
    ASSERT_GT(overlap, 0.0);
    ASSERT_LT(overlap, FieldSlackConfig{}.max_overlap_m);
    std::vector<Pose2> itinerary;
    for (double s = 0.0; s <= 4.0; s += 0.5) itinerary.push_back(start * Pose2(s, 0.0, 0.0));
    PlanGoal goal;
    goal.pose = itinerary.back();
    loop.navigator->toPose(itinerary, goal);
    Standstill still(FieldSlackConfig{}.still_within_m);
    double odometer = 0.0, deepest = overlap;
    loop.watch = [&](const sim::SimCar& c) {
      const double now = toSeconds(loop.world.now());
      odometer += c.state().speed * 0.05;  // signed, as the car agent's
      still.observe(odometer, now);
      updateFieldSlack(*loop.future, c.state().pose(), false, slack ? still.stoodFor(now) : 0.0);
      deepest = std::max(deepest, -loop.future->fieldClearance(c.state().pose()));
    };
    const bool arrived = loop.run(slack ? 60.0 : 20.0);
    if (!slack) {
      EXPECT_FALSE(arrived);
      EXPECT_LT((loop.world.car("ego")->state().pose().translation() - start.translation()).norm(), 0.05);
      continue;
    }
    ASSERT_TRUE(arrived);
    EXPECT_LE(deepest, overlap + 0.01);
    EXPECT_EQ(loop.future->fieldSlack(), 0.0) << "gone once the car is out";
    EXPECT_TRUE(loop.world.collisionMonitor().collisions().empty());
  }
}

// Parked tail first in A01 (as it backs in with A02 and B01 taken): out
// forward, and on to the pick-up zone.
TEST(Navigator, LeavesAPlaceItBackedIntoForward) {
  OutOfA01 out(true, {"A02", "B01"});
  out.leave();
  ASSERT_EQ(out.loop.navigator->phase(), NavPhase::kLeaving);
  double first_speed = 0.0;
  const bool arrived = out.run(150.0, [&](const sim::SimCar& c) {
    if (first_speed == 0.0 && std::abs(c.state().speed) > 0.1) first_speed = c.state().speed;
  });
  ASSERT_TRUE(arrived) << out.where();
  EXPECT_GT(first_speed, 0.0);  // out forward
  out.expectInTheZoneUnhurt();
}

// Facing the wrong way down aisle 1 with someone standing in an empty place
// 3 m off: the Reeds-Shepp turn waits while that person might move, and
// goes ahead after 30 s without progress (someone near a door always is).
TEST(Navigator, TurnsRoundAfterWaitingThirtySecondsWithSomeoneNear) {
  for (const bool patient : {true, false}) {
    NavigatorConfig nc;
    if (!patient) nc.crowd_patience_s = std::numeric_limits<double>::infinity();
    Loop loop(VehicleState{30.0, 8.55, M_PI, 0.0, 0.0}, nc);
    PredictedObstacle person;
    person.id = "someone";
    person.body = DiscCover::ofDisc(0.35);
    person.path = {{0.0, Pose2(28.0, 13.5, 0.0)}, {1e6, Pose2(28.0, 13.5, 0.0)}};
    loop.future->setMovingObstacles({person});
    std::vector<Pose2> itinerary;
    for (double x = 30.0; x <= 50.0; x += 1.0) itinerary.emplace_back(x, 8.55, 0.0);
    PlanGoal goal;
    goal.pose = itinerary.back();
    loop.navigator->toPose(itinerary, goal);
    double first_unstick_s = -1.0;
    loop.watch = [&](const sim::SimCar&) {
      if (first_unstick_s < 0.0 && loop.navigator->unsticks() > 0) first_unstick_s = toSeconds(loop.world.now());
    };
    const bool arrived = loop.run(patient ? 90.0 : 60.0);
    if (patient) {
      const VehicleState end = loop.world.car("ego")->state();
      ASSERT_TRUE(arrived) << "at " << end.x << ", " << end.y << ", " << end.heading;
      EXPECT_GE(first_unstick_s, 30.0);
      EXPECT_TRUE(loop.world.collisionMonitor().collisions().empty());
    } else {
      EXPECT_FALSE(arrived);
      EXPECT_EQ(loop.navigator->unsticks(), 0);
    }
  }
}

// From the drop-off along the aisle into A01 (the first place the server
// gives), with A02 beside it and B01 across the aisle taken: no forward
// swing keeps its room (place_entry_test.cpp), the car drives past the
// place and backs in. (Before, the forward quarter circle it fell back on
// ran it against A02's car, and the remedies took it round for minutes.)
void backIntoA01(bool lane_planning) {
  const Premises premises = *loadPremisesFile(AVP_DEFAULT_MAP);
  const Place& place = *premises.findPlace("A01");
  NavigatorConfig nc;
  nc.refresh_within_m = 0.0;
  nc.lane_planning = lane_planning;
  Loop loop(VehicleState{3.5, 8.55, 0.0, 0.0, 0.0}, nc, {"A02", "B01"});
  std::vector<Pose2> itinerary;
  for (double x = 3.5; x <= 15.25 + 1e-9; x += 1.0) itinerary.emplace_back(x, 8.55, 0.0);
  loop.navigator->toPlace(itinerary, place);
  ASSERT_TRUE(loop.navigator->entry()->reverse_in);
  const ParkingRun run = runIntoThePlace(loop, 90.0);
  ASSERT_TRUE(run.arrived) << run.story;
  EXPECT_LT(loop.min_speed, -0.2);  // it backed in
  expectParkedIn(loop, "A01");
}

TEST(Navigator, BacksIntoA01FromTheDropOffWithA02AndB01Taken) { backIntoA01(false); }

// The same along the lane: the manoeuvre's start lies past the itinerary's
// end (the place's node), and the lane planner's reference runs on to it.
// (Ending with the itinerary, the car stood at its end for good.)
TEST(Navigator, OnTheLaneBacksIntoA01PastTheItinerarysEnd) { backIntoA01(true); }

}  // namespace
}  // namespace avp::car

namespace avp::car {
namespace {

// The lane planner's drive along aisle 1 of the default map, eastbound in
// its south half as the server would route it, to a stop down the aisle.
struct LaneDrive {
  VehicleState start = [] {
    VehicleState s;
    s.x = 12.0;
    s.y = 7.0;
    return s;
  }();
  NavigatorConfig config = [] {
    NavigatorConfig c;
    c.lane_planning = true;
    return c;
  }();
  Loop loop{start, config};

  std::vector<LaneWaypoint> route(const std::string& from, const std::string& to) {
    const LaneGraph& g = loop.premises.lane_graph;
    const parking::RoutePlanner planner(g);
    const auto r = planner.plan(*g.nodeIndex(from), *g.nodeIndex(to));
    return laneWaypoints(g, planner.itinerary(*r, loop.config.vehicle.minTurningRadius()));
  }
};

TEST(Navigator, OnTheLaneStopsWithinTwentyCentimetresAndThreeDegreesOfTheGoalInOneApproach) {
  LaneDrive drive;
  PlanGoal goal;
  goal.pose = Pose2(40.0, 6.9, 0.0);
  drive.loop.navigator->toPose(drive.route("a1_w", "a1_12"), goal);
  ASSERT_FALSE(drive.loop.navigator->reference().empty());
  // One approach: it never backs up, and it arrives at rest.
  ASSERT_TRUE(drive.loop.run(40.0)) << drive.loop.world.car("ego")->state().x << " lane fallbacks "
                                     << drive.loop.navigator->driver().stats().lane_fallbacks << " emergencies "
                                     << drive.loop.navigator->driver().stats().emergencies << " off track "
                                     << drive.loop.navigator->driver().stats().off_track;
  drive.loop.world.advanceTo(drive.loop.world.now() + fromSeconds(1.0));
  const VehicleState end = drive.loop.world.car("ego")->state();
  EXPECT_LT((end.pose().translation() - goal.pose.translation()).norm(), 0.2) << end.x << ", " << end.y;
  EXPECT_LT(std::abs(normalizeAngle(end.heading - goal.pose.heading())), 3.0 * M_PI / 180.0) << end.heading;
  // (The brakes' last 10 ms step crosses zero by a few cm/s: not a reversal.)
  EXPECT_GE(drive.loop.min_speed, -0.05);
  EXPECT_EQ(drive.loop.navigator->controlFallbacks(), 0);
  EXPECT_EQ(drive.loop.navigator->driver().stats().lane_fallbacks, 0);
  EXPECT_TRUE(drive.loop.world.collisionMonitor().collisions().empty());
}

TEST(Navigator, OnTheLaneKeepsToTheRightHalfOfATwoWayAisle) {
  // Aisle 1 is two-way, 6.5 m wide about y = 8.55: an eastbound car keeps
  // its rear axle near the south half's centre (y = 8.55 - 1.625).
  LaneDrive drive;
  PlanGoal goal;
  goal.pose = Pose2(45.0, 6.925, 0.0);
  drive.loop.navigator->toPose(drive.route("a1_w", "a1_14"), goal);
  double worst = 0.0;
  drive.loop.watch = [&](const sim::SimCar& car) {
    if (car.state().x > 20.0) worst = std::max(worst, std::abs(car.state().y - 6.925));
  };
  ASSERT_TRUE(drive.loop.run(40.0));
  EXPECT_LT(worst, 0.15);
}

}  // namespace
}  // namespace avp::car
