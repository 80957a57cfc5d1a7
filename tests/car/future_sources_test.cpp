// What the model of the future is told each cycle: which of the car park's
// tracks and which other cars become moving obstacles.
#include <algorithm>
#include <set>

#include <gtest/gtest.h>

#include "avp/car/future_sources.hpp"
#include "avp/premises/premises_loader.hpp"
#include "avp/sim/laser_scanner.hpp"

namespace avp::car {
namespace {

MovingObject track(std::uint32_t id, ObjectClass cls, Vec2 at, Vec2 velocity, std::string car_id = "") {
  MovingObject o;
  o.track_id = id;
  o.object_class = cls;
  o.car_id = std::move(car_id);
  o.pose = Pose2(at.x(), at.y(), 0.0);
  o.velocity = velocity;
  o.covariance = Eigen::Matrix3d::Identity() * 0.01;
  for (int k = 1; k <= 4; ++k) o.prediction.push_back({fromSeconds(10.0 + 0.5 * k), at + 0.5 * k * velocity, 0.1});
  return o;
}

CarStatus status(const std::string& id, double stamp_s, const Pose2& at) {
  CarStatus s;
  s.stamp = fromSeconds(stamp_s);
  s.car_id = id;
  s.state.state = VehicleState{at.x(), at.y(), at.heading(), 1.0, 0.0};
  for (int k = 0; k < 3; ++k) {
    s.trajectory.push_back({fromSeconds(stamp_s + 0.5 * k), VehicleState{at.x() + 0.5 * k, at.y(), at.heading(), 1.0, 0.0}});
  }
  return s;
}

// Ten exact (noiseless) scans of `scene` from `sensor`, 0.1 s apart, told of
// `people` (the car park's tracked pedestrians).
void perceive(CarPerception& perception, const sim::Scene& scene, const Pose2& sensor,
              const std::vector<Vec2>& people = {}) {
  sim::LaserConfig lc;
  lc.range_sigma = 0.0;
  const sim::LaserScanner laser(lc);
  for (int k = 0; k < 10; ++k) {
    LaserObservation scan{sensor, laser.angleMin(), laser.angleIncrement(), lc.range_max, {}};
    for (double r : laser.castExact(scene, sensor, "self")) scan.ranges.push_back(static_cast<float>(r));
    perception.onScan(scan, 0.1 * k, people);
  }
}

TEST(FutureSources, TheCarParksTracksAndOtherCarsBecomeTheRightMovingObstacles) {
  const VehicleParams params;
  FutureModel future(StaticObstacleField(Eigen::AlignedBox2d(Vec2(0, 0), Vec2(60, 40)), {}, 0.05),
                     carCover(params, 0.04));
  CarPerception perception;
  const Pose2 self(10.0, 5.0, 0.0);
  const Vec2 middle = params.footprint(self).pose().translation();  // 1.35 m ahead of the rear axle
  MovingObjects tracked;
  tracked.stamp = fromSeconds(10.0);
  tracked.objects = {
      track(1, ObjectClass::kCar, middle + Vec2(0.3, 0.0), Vec2(1.0, 0.0)),        // us, unnamed: dropped
      track(2, ObjectClass::kPedestrian, middle + Vec2(0.0, 1.6), Vec2::Zero()),   // a person 0.7 m beside us: kept
      track(3, ObjectClass::kCar, Vec2(30, 20), Vec2(0.2, 0.0)),                    // a standing car: the WOG's
      track(4, ObjectClass::kCar, Vec2(40, 20), Vec2(2.0, 0.0)),                    // a moving car: kept
      track(5, ObjectClass::kAvpCar, Vec2(45, 20), Vec2(1.0, 0.0), "car-1"),       // us, named: dropped
      track(6, ObjectClass::kAvpCar, Vec2(50, 20), Vec2(1.0, 0.0), "car-2"),       // car-2: its trajectory instead
      track(7, ObjectClass::kPedestrian, middle + Vec2(-1.0, 0.3), Vec2::Zero()),  // inside our body: us, misclassed
      track(8, ObjectClass::kPedestrian, middle + Vec2(2.6, 0.0), Vec2::Zero()),   // 0.35 m ahead of us: kept
  };
  std::map<std::string, CarStatus> others{{"car-2", status("car-2", 9.9, Pose2(50, 20, 0))},
                                          {"car-3", status("car-3", 7.0, Pose2(20, 30, 0))},  // 3 s old
                                          {"car-4", status("car-4", 9.9, Pose2(30, 35, 0))}};
  others["car-4"].mission = MissionState::kManoeuvring;
  updateFutureModel(future, perception, "car-1", params, self, 10.0, others, tracked);
  std::set<std::string> ids;
  for (const PredictedObstacle& p : future.movingObstacles()) ids.insert(p.id);
  EXPECT_EQ(ids, (std::set<std::string>{"car-2", "car-4", "track-2", "track-4", "track-8"}));
  for (const PredictedObstacle& p : future.movingObstacles()) {
    if (p.id == "car-2") {
      EXPECT_EQ(p.path.size(), 3u);  // the committed trajectory, as published
      EXPECT_DOUBLE_EQ(p.spread, 0.15);
    }
    if (p.id == "car-4") {
      EXPECT_DOUBLE_EQ(p.spread, 1.5);  // manoeuvring: room kept around it
    }
    if (p.id == "track-4") {
      EXPECT_EQ(p.path.size(), 5u);  // now and the four predicted samples
    }
  }
  // The person beside the car is a moving obstacle the car touches if it turns into them.
  EXPECT_LT(future.movingClearance(self, 10.0), 1.0);
}

// A person 1.6 m beside the car whose track the car park then votes a car
// (standing: left to the WOG), names this car, or names another: still a
// person for 10 s after the last vote that said so, then what the car park
// says.
TEST(FutureSources, ATrackSeenAsAPersonStaysOneWhenTheCarParkCallsItACar) {
  const VehicleParams params;
  FutureModel future(StaticObstacleField(Eigen::AlignedBox2d(Vec2(0, 0), Vec2(60, 40)), {}, 0.05),
                     carCover(params, 0.04));
  CarPerception perception;
  BlindSpotMemory memory;
  const Pose2 self(10.0, 5.0, 0.0);
  const Vec2 beside = params.footprint(self).pose().translation() + Vec2(0.0, 2.5);
  std::map<std::string, CarStatus> others{{"car-2", status("car-2", 9.9, Pose2(50, 20, 0))}};
  const auto kept = [&](double t, ObjectClass cls, const std::string& named, bool remember) {
    MovingObjects tracked;
    tracked.stamp = fromSeconds(t);
    tracked.objects = {track(9, cls, beside, Vec2(0.2, 0.0), named)};
    updateFutureModel(future, perception, "car-1", params, self, t, others, tracked, {}, remember ? &memory : nullptr);
    const auto& m = future.movingObstacles();
    const auto it = std::find_if(m.begin(), m.end(), [](const PredictedObstacle& p) { return p.id == "track-9"; });
    return it != m.end() && it->body.centres.size() == 1;  // as a person: one disc
  };
  EXPECT_TRUE(kept(10.0, ObjectClass::kPedestrian, "", true));
  EXPECT_TRUE(kept(10.1, ObjectClass::kCar, "", true)) << "voted a standing car";
  EXPECT_TRUE(kept(10.2, ObjectClass::kAvpCar, "car-1", true)) << "named this car";
  EXPECT_TRUE(kept(10.3, ObjectClass::kAvpCar, "car-2", true)) << "named another car";
  EXPECT_TRUE(kept(19.9, ObjectClass::kCar, "", true)) << "9.9 s after the last person's vote";
  EXPECT_FALSE(kept(20.2, ObjectClass::kCar, "", true)) << "10.2 s after it: a standing car, the WOG's";
  EXPECT_FALSE(kept(20.3, ObjectClass::kCar, "", false)) << "without a memory, as the vote says";
}

// Two posts the laser saw from afar; then the car stands where one of them
// was (someone who stood there and left, the WOG not yet told): inside its
// body it cannot be, and is dropped; the other, 0.3 m beside the car, stays.
TEST(FutureSources, WhatTheWogHoldsInsideTheCarsOwnBodyIsNotAnObstacle) {
  const VehicleParams params;
  FutureModel future(StaticObstacleField(Eigen::AlignedBox2d(Vec2(0, 0), Vec2(60, 40)), {}, 0.05),
                     carCover(params, 0.04));
  CarPerception perception;
  const Pose2 self(20.0, 10.0, 0.0);  // the body: x 19.1 .. 23.6, y 9.1 .. 10.9
  const Vec2 under(21.0, 10.2), beside(21.0, 11.4);
  sim::Scene scene;
  scene.circles.push_back({"under", under, 0.15, Vec2::Zero()});
  scene.circles.push_back({"beside", beside, 0.15, Vec2::Zero()});
  perceive(perception, scene, Pose2(14.0, 14.0, 0.0));
  const auto nearest = [&](const Vec2& q) {
    double d = std::numeric_limits<double>::infinity();
    for (const Vec2& p : future.occupiedPoints()) d = std::min(d, (p - q).norm());
    return d;
  };
  // Seen from elsewhere, both are there.
  updateFutureModel(future, perception, "car-1", params, Pose2(25.0, 16.0, 0.0), 1.0, {}, {});
  ASSERT_LT(nearest(under), 0.3);
  ASSERT_LT(nearest(beside), 0.3);
  updateFutureModel(future, perception, "car-1", params, self, 1.0, {}, {});
  const OrientedBox inside = params.footprint(self).shrunk(0.1);
  for (const Vec2& p : future.occupiedPoints()) EXPECT_FALSE(inside.contains(p)) << p.x() << ", " << p.y();
  EXPECT_GT(nearest(under), 0.3);
  EXPECT_LT(nearest(beside), 0.3);
}

TEST(FutureSources, APersonTheCarParkTracksLeavesNothingInTheWog) {
  const VehicleParams params;
  const Vec2 person(21.0, 12.0), post(24.0, 12.0);
  sim::Scene scene;
  scene.circles.push_back({"person", person, 0.25, Vec2::Zero()});
  scene.circles.push_back({"post", post, 0.15, Vec2::Zero()});
  const Pose2 sensor(20.0, 8.0, 1.2);
  // Where each leaves occupied cells, with the person tracked or not.
  const auto seen = [&](const std::vector<Vec2>& people) {
    CarPerception perception;
    perceive(perception, scene, sensor, people);
    const auto points = perception.occupiedPoints(Pose2(20.0, 8.0, 0.0), {});
    const auto near = [&](const Vec2& q) {
      return std::any_of(points.begin(), points.end(), [&](const Vec2& p) { return (p - q).norm() < 0.4; });
    };
    return std::pair(near(person), near(post));
  };
  EXPECT_EQ(seen({}), std::pair(true, true)) << "untracked, the person is marked like the post";
  EXPECT_EQ(seen({person + Vec2(0.1, -0.1)}), std::pair(false, true)) << "tracked (0.14 m off): the post only";
  EXPECT_EQ(seen({person + Vec2(1.5, 0.0)}), std::pair(true, true)) << "a track 1.5 m away is somebody else";
}

TEST(FutureSources, ACarStandingInItsStaticObstaclesMayMoveButNotDeeperIn) {
  const VehicleParams params;
  FutureModel future(StaticObstacleField(Eigen::AlignedBox2d(Vec2(0, 0), Vec2(60, 40)), {}, 0.05),
                     carCover(params, 0.04));
  future.setSpeedMargin(0.08);  // as the car agent: the slack is the overlap, no room for it on top
  CarPerception perception;
  // A post 0.05 m off the car's left side: inside its cover, outside its body.
  const Pose2 self(20.0, 10.0, 0.0);  // the body: y 9.1 .. 10.9
  const Vec2 post(21.4, 10.9 + 0.05 + 0.1);
  sim::Scene scene;
  scene.circles.push_back({"post", post, 0.1, Vec2::Zero()});
  perceive(perception, scene, Pose2(21.4, 16.0, -1.57));
  // Far from it: no slack.
  updateFutureModel(future, perception, "car-1", params, Pose2(20.0, 4.0, 0.0), 1.0, {}, {});
  EXPECT_EQ(future.staticSlack(), 0.0);
  ASSERT_TRUE(future.collidesStatic(self)) << "the post is within the cover's reach";
  updateFutureModel(future, perception, "car-1", params, self, 1.0, {}, {});
  const double overlap = -future.staticClearance(self);
  ASSERT_GT(overlap, 0.0);
  EXPECT_NEAR(future.staticSlack(), overlap, 1e-5);
  EXPECT_FALSE(future.collidesStatic(self)) << "where it stands";
  EXPECT_FALSE(future.collidesStatic(Pose2(20.0, 9.7, 0.0))) << "away from the post";
  EXPECT_FALSE(future.collidesStatic(Pose2(23.0, 10.0, 0.0))) << "past it, no nearer";
  EXPECT_TRUE(future.collidesStatic(Pose2(20.0, 10.05, 0.0))) << "nearer";
  EXPECT_TRUE(future.collidesStatic(Pose2(20.0, 10.0, 0.1))) << "turned into it";
  // With the slack, the clearance is 0 where the car stands, and as much
  // more as the car moves away; the map's walls get none.
  EXPECT_NEAR(future.staticClearanceWithSlack(self), 0.0, 1e-5);
  EXPECT_NEAR(future.staticClearanceWithSlack(Pose2(20.0, 9.8, 0.0)), future.staticClearance(Pose2(20.0, 9.8, 0.0)) + overlap,
              1e-5);
  EXPECT_NEAR(future.staticClearanceWithSlack(Pose2(20.0, 0.5, 0.0)), future.staticClearance(Pose2(20.0, 0.5, 0.0)), 1e-9)
      << "nearer the wall than the post + slack";
  // Driven 10 cm on and 2 cm deeper in (the estimate's jitter): the slack does not follow.
  const double slack = future.staticSlack();
  updateFutureModel(future, perception, "car-1", params, Pose2(20.1, 10.02, 0.0), 1.1, {}, {});
  EXPECT_EQ(future.staticSlack(), slack);
  EXPECT_TRUE(future.collidesStatic(Pose2(20.1, 10.02, 0.0)));
  // Standing where it was set, the slack follows the model.
  updateFutureModel(future, perception, "car-1", params, Pose2(20.0, 10.02, 0.0), 1.2, {}, {});
  EXPECT_GT(future.staticSlack(), slack);
}

// The map of a pillar alone, 0.05 m off the left side of a car at (20, 10)
// facing east.
FutureModel besideAPillar(const VehicleParams& params) {
  const Polygon pillar({Vec2(21.0, 10.95), Vec2(21.4, 10.95), Vec2(21.4, 11.35), Vec2(21.0, 11.35)});
  return FutureModel(StaticObstacleField(Eigen::AlignedBox2d(Vec2(0, 0), Vec2(60, 40)), {pillar}, 0.025),
                     carCover(params, 0.04));
}

TEST(FutureSources, NoSlackForTheMapsWallsAndPillars) {
  const VehicleParams params;
  FutureModel future = besideAPillar(params);
  CarPerception perception;
  const Pose2 self(20.0, 10.0, 0.0);
  updateFutureModel(future, perception, "car-1", params, self, 1.0, {}, {});
  EXPECT_LT(future.staticClearance(self), 0.0);
  EXPECT_EQ(future.staticSlack(), 0.0);
  EXPECT_TRUE(future.collidesStatic(self));
  EXPECT_EQ(future.staticClearanceWithSlack(self), future.staticClearance(self));
}

// The same pillar: a car in its place (parked, or standing to leave it) is
// given the overlap, and 1 cm, as slack; a car that drives never gains any,
// and keeps only what it still overlaps as it moves out.
TEST(FutureSources, TheMapsSlackIsGivenOnlyInThePlaceAndOnlyShrinksElsewhere) {
  const VehicleParams params;
  FutureModel future = besideAPillar(params);
  const Pose2 self(20.0, 10.0, 0.0);
  const double overlap = -future.fieldClearance(self);
  ASSERT_GT(overlap, 0.0);
  EXPECT_EQ(updateFieldSlack(future, self, false), 0.0) << "driving: none";
  EXPECT_NEAR(updateFieldSlack(future, self, true), overlap + 0.01, 1e-12);
  EXPECT_FALSE(future.collidesStatic(self));
  EXPECT_NEAR(future.staticClearanceWithSlack(self), 0.01, 1e-9);
  EXPECT_TRUE(future.collidesStatic(Pose2(20.0, 10.05, 0.0))) << "0.05 m deeper";
  // Moving out (away from the pillar), not in the place any more: it shrinks.
  const Pose2 out(20.0, 9.9, 0.0);
  const double left = std::max(0.0, -future.fieldClearance(out));
  EXPECT_LT(left, overlap);
  EXPECT_NEAR(updateFieldSlack(future, out, false), left > 0.0 ? left + 0.01 : 0.0, 1e-12);
  // Back where it was, still driving: no more than it had.
  EXPECT_NEAR(updateFieldSlack(future, self, false), left > 0.0 ? left + 0.01 : 0.0, 1e-12);
  EXPECT_TRUE(future.collidesStatic(self));
}

// A driving car stopped with the pillar's margin under its cover: the
// overlap as slack once it has stood still 5 s, not before, not deeper than
// 0.1 m, and shrinking as it moves as elsewhere.
TEST(FutureSources, ADrivingCarThatStoodStillFiveSecondsInAPillarsMarginGetsTheOverlap) {
  const VehicleParams params;
  FutureModel future = besideAPillar(params);
  const Pose2 self(20.0, 9.9, 0.0);
  const double overlap = -future.fieldClearance(self);
  ASSERT_GT(overlap, 0.0);
  ASSERT_LE(overlap, FieldSlackConfig{}.max_overlap_m);
  EXPECT_EQ(updateFieldSlack(future, self, false, 4.9), 0.0) << "not yet";
  EXPECT_NEAR(updateFieldSlack(future, self, false, 5.0), overlap + 0.01, 1e-12);
  EXPECT_FALSE(future.collidesStatic(self));
  EXPECT_TRUE(future.collidesStatic(Pose2(20.0, 9.95, 0.0))) << "0.05 m deeper";
  const Pose2 out(20.0, 9.87, 0.0);
  const double left = std::max(0.0, -future.fieldClearance(out));
  ASSERT_GT(left, 0.0);
  ASSERT_LT(left, overlap);
  EXPECT_NEAR(updateFieldSlack(future, out, false, 0.0), left + 0.01, 1e-12) << "moving out";
  EXPECT_TRUE(future.collidesStatic(self)) << "back where it stood: less room than it had";
  // Deeper than FieldSlackConfig{}.max_overlap_m: none, however long it stands.
  future.setFieldSlack(0.0);
  const Pose2 deep(20.0, 9.9 + FieldSlackConfig{}.max_overlap_m, 0.0);
  ASSERT_GT(-future.fieldClearance(deep), FieldSlackConfig{}.max_overlap_m);
  EXPECT_EQ(updateFieldSlack(future, deep, false, 60.0), 0.0);
}

// Standing still is the odometer's (signed: forward less backward), not
// the estimate's: 2 cm of it restart the count, so a car creeping at
// 1 cm/s never stands still 5 s, and one rocking on its brakes by a few
// millimetres does.
TEST(FutureSources, ACarCreepingACentimetreASecondNeverStandsStill) {
  const double within = FieldSlackConfig{}.still_within_m;
  Standstill standing(within), rocking(within), creeping(within);
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.1 * k;
    standing.observe(3.0, t);
    rocking.observe(3.0 + 0.005 * (k % 2), t);
    creeping.observe(3.0 - 0.01 * t, t);
  }
  EXPECT_NEAR(standing.stoodFor(10.0), 10.0, 1e-9);
  EXPECT_NEAR(rocking.stoodFor(10.0), 10.0, 1e-9);
  EXPECT_LT(creeping.stoodFor(10.0), 2.1);
}

// The laser's picture of the wall behind the A row, each scan placed 5 cm
// and 0.01 rad off (the localisation's error): it spreads in front of the
// wall. Those points are the map's business; a post 0.5 m in front of the
// wall stays.
TEST(FutureSources, PerceptionsPointsOfTheMapsWallsAreLeftToTheMap) {
  const Premises premises = *loadPremisesFile(AVP_DEFAULT_MAP);
  const VehicleParams params;
  sim::Scene scene;
  scene.setStatic(premises, {}, {});
  const Vec2 post(22.0, 0.85);  // the wall's face is at y = 0.2
  scene.circles.push_back({"post", post, 0.15, Vec2::Zero()});
  FutureModel future(StaticObstacleField(premises.bounds, premises.solids(), 0.025), carCover(params, 0.04));
  CarPerception perception;
  sim::LaserConfig lc;
  lc.range_sigma = 0.0;
  const sim::LaserScanner laser(lc);
  double t = 0.0;
  for (double x = 14.0; x < 26.0; x += 0.25) {
    const Pose2 truth(x, 8.55, 0.0);
    const Pose2 believed = Pose2(0.0, 0.05, 0.01) * truth;
    LaserObservation scan{believed, laser.angleMin(), laser.angleIncrement(), lc.range_max, {}};
    for (double r : laser.castExact(scene, truth, "self")) scan.ranges.push_back(static_cast<float>(r));
    perception.onScan(scan, t, {});
    t += 0.1;
  }
  const Pose2 self(20.0, 8.55, 0.0);
  const auto in_front_of_the_wall = [&](const std::vector<Vec2>& points) {
    return std::count_if(points.begin(), points.end(), [&](const Vec2& p) {
      return p.y() < 2.0 && future.field().clearance(p) >= 0.05 && future.field().clearance(p) < 0.25 &&
             (p - post).norm() > 0.6;
    });
  };
  // Not vacuous: perception has points of the wall well in front of it.
  ASSERT_GT(in_front_of_the_wall(perception.occupiedPoints(self, {})), 5);
  updateFutureModel(future, perception, "car-1", params, self, t, {}, {});
  EXPECT_EQ(in_front_of_the_wall(future.occupiedPoints()), 0);
  double to_post = std::numeric_limits<double>::infinity();
  for (const Vec2& p : future.occupiedPoints()) to_post = std::min(to_post, (p - post).norm());
  EXPECT_LT(to_post, 0.3);
}

}  // namespace
}  // namespace avp::car

namespace avp::car {
namespace {

// 181 beams over the half plane ahead of a scanner at the origin facing +x,
// every one 10 m (nothing seen) but those within 2 degrees of straight
// ahead, which hit at 2 m.
LaserObservation halfPlaneScan() {
  LaserObservation scan{Pose2(), -M_PI / 2.0, M_PI / 180.0, 30.0, std::vector<float>(181, 10.0f)};
  for (int i = 88; i <= 92; ++i) scan.ranges[static_cast<std::size_t>(i)] = 2.0f;
  return scan;
}

TEST(BlindSpotMemory, ABeamSeesAPlaceFreeOnlyWhereItPassesBeyondIt) {
  const LaserObservation scan = halfPlaneScan();
  EXPECT_TRUE(seenFree(scan, Vec2(0.0, 3.0), 0.3));    // 90 degrees left: 10 m > 3.3 m
  EXPECT_TRUE(seenFree(scan, Vec2(4.0, -4.0), 0.3));   // 45 degrees right, 5.66 m
  EXPECT_FALSE(seenFree(scan, Vec2(3.0, 0.0), 0.3));   // behind the hit at 2 m
  EXPECT_FALSE(seenFree(scan, Vec2(0.5, 9.8), 0.3));   // the beams end at 10 m, short of 9.8 + 0.3
  EXPECT_FALSE(seenFree(scan, Vec2(-3.0, 0.0), 0.3));  // behind the scanner: outside the field of view
  LaserObservation moved = scan;
  moved.sensor = Pose2(10.0, 0.0, M_PI);                // now at (10, 0) facing -x: (7, 0) is 3 m ahead
  EXPECT_FALSE(seenFree(moved, Vec2(7.0, 0.0), 0.3));
  EXPECT_TRUE(seenFree(moved, Vec2(10.0, -3.0), 0.3));  // 90 degrees left of -x is -y
}

// The car at the origin facing +x; a person half a metre behind its rear
// bumper, then seen by nobody.
struct Behind {
  VehicleParams params;
  Pose2 self{0.0, 0.0, 0.0};
  OrientedBox body = params.footprint(self);
  Vec2 at{-params.rear_overhang - 0.5, 0.3};
  BlindSpotMemory memory;
};

TEST(BlindSpotMemory, APersonSeenBesideTheCarThenByNobodyStaysWhereLastSeen) {
  Behind b;
  EXPECT_TRUE(b.memory.update(0.0, {{"track-7", b.at}}, {}, b.body, nullptr).empty());  // seen: not remembered
  const auto held = b.memory.update(0.1, {}, {}, b.body, nullptr);
  ASSERT_EQ(held.size(), 1u);
  EXPECT_EQ(held[0].id, "remembered-track-7");
  EXPECT_NEAR((held[0].poseAt(5.0).translation() - b.at).norm(), 0.0, 1e-12);  // standing
  EXPECT_EQ(held[0].spreadAt(5.0), held[0].spreadAt(0.1));                      // and not spreading
  EXPECT_EQ(b.memory.update(10.0, {}, {}, b.body, nullptr).size(), 1u);
  EXPECT_EQ(b.memory.update(20.05, {}, {}, b.body, nullptr).size(), 1u);  // 19.95 s of the 20
  EXPECT_TRUE(b.memory.update(20.2, {}, {}, b.body, nullptr).empty());    // then forgotten
}

TEST(BlindSpotMemory, FarAwayOrSeenAgainOrSeenGoneIsNotRemembered) {
  {
    Behind b;  // 2.5 m behind the bumper: beyond the 2 m
    b.memory.update(0.0, {{"track-7", Vec2(-b.params.rear_overhang - 2.5, 0.0)}}, {}, b.body, nullptr);
    EXPECT_TRUE(b.memory.update(0.1, {}, {}, b.body, nullptr).empty());
  }
  {
    Behind b;  // found again under another id, 0.4 m on
    b.memory.update(0.0, {{"track-7", b.at}}, {}, b.body, nullptr);
    EXPECT_EQ(b.memory.update(0.1, {}, {}, b.body, nullptr).size(), 1u);
    EXPECT_TRUE(b.memory.update(0.2, {{"track-9", b.at + Vec2(0.0, 0.4)}}, {}, b.body, nullptr).empty());
  }
  {
    Behind b;  // the BOF sees something move there
    b.memory.update(0.0, {{"track-7", b.at}}, {}, b.body, nullptr);
    EXPECT_TRUE(b.memory.update(0.1, {}, {b.at + Vec2(0.5, 0.0)}, b.body, nullptr).empty());
  }
  {
    Behind b;  // a scanner behind the car sees through the place
    LaserObservation scan = halfPlaneScan();
    scan.sensor = Pose2(-5.0, 0.3, 0.0);
    b.memory.update(0.0, {{"track-7", b.at}}, {}, b.body, nullptr);
    EXPECT_EQ(b.memory.update(0.1, {}, {}, b.body, nullptr).size(), 1u);
    scan.ranges.assign(181, 10.0f);
    EXPECT_TRUE(b.memory.update(0.2, {}, {}, b.body, &scan).empty());
  }
}

// The car park's tracker carries a walker it no longer sees on at their
// last velocity: the track drifts off, its spread growing, and is dropped
// far from where the walker stopped. What it guesses is not a sighting.
TEST(BlindSpotMemory, APersonWhoseTrackCoastsAwayStaysWhereLastSeen) {
  Behind b;
  const auto at = [&](double t, const Vec2& where, double spread) {
    return b.memory.update(t, {{"track-7", where, true, spread}}, {}, b.body, nullptr);
  };
  EXPECT_TRUE(at(0.0, b.at, 0.2).empty());                       // seen
  EXPECT_TRUE(at(0.1, b.at + Vec2(-0.1, 0.0), 0.3).empty());      // still seen, a step on
  const Vec2 last = b.at + Vec2(-0.1, 0.0);
  auto held = at(0.2, b.at + Vec2(-0.4, 0.0), 0.6);               // coasting
  ASSERT_EQ(held.size(), 1u);
  EXPECT_NEAR((held[0].poseAt(1.0).translation() - last).norm(), 0.0, 1e-12);
  held = at(1.5, b.at + Vec2(-3.0, 0.0), 1.5);                    // 3 m off in the track
  ASSERT_EQ(held.size(), 1u);
  EXPECT_NEAR((held[0].poseAt(2.0).translation() - last).norm(), 0.0, 1e-12);
  EXPECT_EQ(b.memory.update(2.0, {}, {}, b.body, nullptr).size(), 1u);  // and the track dropped
  // Seen again by its own track, 2.9 m on, 2.3 s after it was held: it walked on.
  EXPECT_TRUE(at(2.5, last + Vec2(-2.9, 0.0), 0.2).empty());
}

// A coasting track's gate is metres wide: the track that takes another
// walker's detection far off is not the held person seen again.
TEST(BlindSpotMemory, AHeldPersonsTrackSeenFartherThanTheyCouldHaveWalkedIsSomeoneElse) {
  Behind b;
  b.memory.update(0.0, {{"track-7", b.at}}, {}, b.body, nullptr);
  ASSERT_EQ(b.memory.update(0.1, {{"track-7", b.at + Vec2(-0.6, 0.0), true, 0.6}}, {}, b.body, nullptr).size(), 1u);
  // 0.4 s after: 1 m + 0.8 m of walk at most; seen 2.5 m off.
  EXPECT_EQ(b.memory.update(0.5, {{"track-7", b.at + Vec2(-2.5, 0.0), true, 0.3}}, {}, b.body, nullptr).size(), 1u);
  EXPECT_TRUE(b.memory.update(0.6, {{"track-7", b.at + Vec2(-1.5, 0.0), true, 0.3}}, {}, b.body, nullptr).empty());
}

TEST(BlindSpotMemory, ACoastingTrackIsNoSightingOfAHeldPerson) {
  Behind b;
  b.memory.update(0.0, {{"track-7", b.at}}, {}, b.body, nullptr);
  ASSERT_EQ(b.memory.update(0.1, {}, {}, b.body, nullptr).size(), 1u);
  // Another track's guess at the place keeps it held; a sighting there does not.
  EXPECT_EQ(b.memory.update(0.2, {{"track-9", b.at + Vec2(0.3, 0.0), true, 0.9}}, {}, b.body, nullptr).size(), 1u);
  EXPECT_TRUE(b.memory.update(0.3, {{"track-9", b.at + Vec2(0.3, 0.0), true, 0.2}}, {}, b.body, nullptr).empty());
}

// Behind, with a model of the future in an empty car park to learn it all.
struct BehindInTheModel : Behind {
  FutureModel future{StaticObstacleField(Eigen::AlignedBox2d(Vec2(-20, -20), Vec2(20, 20)), {}, 0.05),
                     carCover(params, 0.04)};
  CarPerception perception;
  void update(double t, std::vector<MovingObject> objects, bool remember) {
    MovingObjects seen;
    seen.stamp = fromSeconds(t);
    seen.objects = std::move(objects);
    updateFutureModel(future, perception, "self", params, self, t, {}, seen, {}, remember ? &memory : nullptr);
  }
  // Whether the car may reverse half a metre, and drive on 3 m.
  bool reversingCollides() const { return future.collidesMoving(Pose2(-0.5, 0.0, 0.0), 13.0, -0.5); }
  bool aheadCollides() const { return future.collidesMoving(Pose2(3.0, 0.0, 0.0), 13.0, 0.5); }
};

// Through the model of the future: the person who vanished behind the car
// stops it reversing (a moving obstacle where they were), and without the
// memory nothing does.
TEST(BlindSpotMemory, TheModelOfTheFutureKeepsTheRememberedPersonBehindTheCar) {
  for (const bool remember : {true, false}) {
    BehindInTheModel b;
    b.update(10.0, {track(7, ObjectClass::kPedestrian, b.at, Vec2::Zero())}, remember);
    b.update(10.1, {}, remember);
    EXPECT_EQ(b.reversingCollides(), remember);
    EXPECT_FALSE(b.aheadCollides());
  }
}

// Through the model of the future, as in the two CI runs: the walker's
// track beside the car, then coasting away from it (its covariance grown as
// 2 s without a detection grow it) until the tracker drops it. The car may
// not reverse into where the walker was last seen.
TEST(BlindSpotMemory, TheModelOfTheFutureKeepsAWalkerWhoseTrackCoastedAway) {
  for (const bool remember : {true, false}) {
    BehindInTheModel b;
    b.update(10.0, {track(7, ObjectClass::kPedestrian, b.at, Vec2(-1.2, 0.0))}, remember);
    for (int k = 1; k <= 20; ++k) {  // 2 s coasting on at 1.2 m/s, its doubt growing
      MovingObject o = track(7, ObjectClass::kPedestrian, b.at + Vec2(-0.12 * k, 0.0), Vec2(-1.2, 0.0));
      o.covariance.topLeftCorner<2, 2>() = Eigen::Matrix2d::Identity() * std::pow(0.05 * k, 2.0);
      b.update(10.0 + 0.1 * k, {o}, remember);
    }
    b.update(12.2, {}, remember);
    EXPECT_EQ(b.reversingCollides(), remember);
    EXPECT_FALSE(b.aheadCollides());
  }
}

}  // namespace
}  // namespace avp::car

