#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "avp/parking/car_fixes.hpp"
#include "avp/vehicle/vehicle_params.hpp"

namespace avp::parking {
namespace {

Track trackAt(const Vec2& position, const Vec2& velocity) {
  Track t;
  t.id = 7;
  t.confirmed = true;
  t.x << position, velocity;
  t.P = 0.01 * Eigen::Matrix4d::Identity();
  t.time = fromSeconds(10.0);
  return t;
}

CarStatus statusOf(double heading, double speed) {
  CarStatus s;
  s.stamp = fromSeconds(10.0);
  s.car_id = "car-1";
  s.state.stamp = s.stamp;
  s.state.state.x = 5.0;
  s.state.state.y = 5.0;
  s.state.state.heading = heading;
  s.state.state.speed = speed;
  return s;
}

bool hasHeading(const LocalisationFix& f) { return f.covariance(2, 2) < 1.0; }

TEST(CarFixes, ADrivingCarsHeadingIsItsTracksDirectionOfMotion) {
  const CarStatus s = statusOf(0.3, 2.0);
  const LocalisationFix f = fixOf(trackAt({6, 6}, {2.0 * std::cos(0.4), 2.0 * std::sin(0.4)}), "car-1", &s, s.stamp);
  ASSERT_TRUE(hasHeading(f));
  EXPECT_NEAR(f.pose.heading(), 0.4, 1e-9);
  EXPECT_GE(f.covariance(2, 2), 0.04);
  EXPECT_EQ(f.pose.translation(), Vec2(6, 6));
  EXPECT_NEAR(f.covariance(0, 0), 0.01 + 0.15 * 0.15, 1e-12);
}

TEST(CarFixes, AReversingCarFacesAgainstItsTracksMotion) {
  // Backing west: the car faces east.
  const CarStatus s = statusOf(0.1, -1.0);
  const LocalisationFix f = fixOf(trackAt({6, 6}, {-1.0, 0.0}), "car-1", &s, s.stamp);
  ASSERT_TRUE(hasHeading(f));
  EXPECT_NEAR(f.pose.heading(), 0.0, 1e-9);
}

TEST(CarFixes, NoHeadingForACarAtRestWhoseTrackMoves) {
  // Someone walking past was taken into the standing car's track.
  const CarStatus s = statusOf(0.1, 0.0);
  const LocalisationFix f = fixOf(trackAt({6, 6}, {0.7, 0.7}), "car-1", &s, s.stamp);
  EXPECT_FALSE(hasHeading(f));
  EXPECT_EQ(f.pose.translation(), Vec2(6, 6)) << "the position is still a fix";
}

TEST(CarFixes, NoHeadingWhereTheTrackDisagreesWithTheCarOrThereIsNoStatus) {
  const CarStatus s = statusOf(0.0, 1.5);
  const Track across = trackAt({6, 6}, {0.0, 1.5});  // north, the car says east
  EXPECT_FALSE(hasHeading(fixOf(across, "car-1", &s, s.stamp)));
  const Track along = trackAt({6, 6}, {1.5, 0.0});
  EXPECT_TRUE(hasHeading(fixOf(along, "car-1", &s, s.stamp)));
  EXPECT_FALSE(hasHeading(fixOf(along, "car-1", nullptr, s.stamp)));
  // Just inside and just outside the agreement.
  const double a = kFixHeadingAgreement;
  EXPECT_TRUE(hasHeading(fixOf(trackAt({6, 6}, {1.5 * std::cos(a - 0.01), 1.5 * std::sin(a - 0.01)}), "car-1", &s, s.stamp)));
  EXPECT_FALSE(hasHeading(fixOf(trackAt({6, 6}, {1.5 * std::cos(a + 0.01), 1.5 * std::sin(a + 0.01)}), "car-1", &s, s.stamp)));
}

TEST(CarFixes, EachCarGetsTheNearestVehicleTrackToItsMiddle) {
  MultiTargetTracker tracker(MultiTargetTrackerConfig{}, Eigen::AlignedBox2d(Vec2(0, 0), Vec2(60, 40)));
  // Three frames of two vehicles confirm two tracks.
  const VehicleParams params;
  const CarStatus s = statusOf(0.0, 0.0);
  const Vec2 middle = params.centreOf(s.state.state.pose()).translation();
  for (int k = 0; k < 4; ++k) {
    Detections d;
    d.stamp = d.measured = fromSeconds(9.0 + 0.1 * k);
    d.sensor_id = "cam";
    d.detections.push_back({ObjectClass::kCar, middle + Vec2(0.3, 0), 0.01 * Eigen::Matrix2d::Identity()});
    d.detections.push_back({ObjectClass::kCar, middle + Vec2(0, 5), 0.01 * Eigen::Matrix2d::Identity()});
    tracker.update(d);
  }
  ASSERT_EQ(tracker.tracks().size(), 2u);
  const auto cars = carTracks(tracker, {{"car-1", s}}, s.stamp);
  ASSERT_EQ(cars.size(), 1u);
  const Track* mine = nullptr;
  for (const Track& t : tracker.tracks()) {
    if (t.id == cars.begin()->first) mine = &t;
  }
  ASSERT_NE(mine, nullptr);
  EXPECT_LT((mine->position() - middle).norm(), 0.5);
  EXPECT_EQ(cars.begin()->second, "car-1");
  // A status older than a second picks nothing.
  EXPECT_TRUE(carTracks(tracker, {{"car-1", s}}, s.stamp + fromSeconds(1.5)).empty());
}

// 6 s of frames at 10 Hz: a parked car at `parked`, and a car driving east
// at 1 m/s that is at `driving_end` at the last frame; the tracks' ids.
struct TwoCars {
  MultiTargetTracker tracker{MultiTargetTrackerConfig{}, Eigen::AlignedBox2d(Vec2(0, 0), Vec2(60, 40))};
  std::uint32_t parked_id = 0, driving_id = 0;
  TimeNs end = fromSeconds(6.0);
  TwoCars(const Vec2& parked, const Vec2& driving_end) {
    for (int k = 0; k <= 60; ++k) {
      Detections d;
      d.stamp = d.measured = fromSeconds(0.1 * k);
      d.sensor_id = "cam";
      d.detections.push_back({ObjectClass::kCar, parked, 0.01 * Eigen::Matrix2d::Identity()});
      d.detections.push_back({ObjectClass::kCar, driving_end - Vec2(6.0 - 0.1 * k, 0.0), 0.01 * Eigen::Matrix2d::Identity()});
      tracker.update(d);
    }
    for (const Track& t : tracker.tracks()) ((t.position() - parked).norm() < 0.5 ? parked_id : driving_id) = t.id;
  }
};

TEST(CarFixes, ADrivingCarTakesNoStandingTrackAndKeepsItsOwn) {
  const VehicleParams params;
  const Vec2 middle(20.0, 8.0);
  // Its localisation is 1.2 m off its track; a parked car stands 1.0 m from where it thinks it is.
  TwoCars world(middle + Vec2(0.0, 1.0), middle + Vec2(1.2, 0.0));
  ASSERT_EQ(world.tracker.tracks().size(), 2u);
  ASSERT_NE(world.parked_id, world.driving_id);
  bool parked_standing = false;
  for (const Track& t : world.tracker.tracks()) {
    if (t.id == world.parked_id) parked_standing = t.standing;
  }
  ASSERT_TRUE(parked_standing) << "the parked car's track has stood for 5 s";
  CarStatus s = statusOf(0.0, 1.0);
  const Pose2 rear = params.rearAxleFor(Pose2(middle, 0.0));
  s.state.state.x = rear.x();
  s.state.state.y = rear.y();
  s.stamp = world.end;
  const auto driving = carTracks(world.tracker, {{"car-1", s}}, world.end);
  ASSERT_EQ(driving.size(), 1u);
  EXPECT_EQ(driving.begin()->first, world.driving_id) << "not the parked car's, though nearer";
  // At rest, the nearest: the parked car's (its fixes will not pass the localisation's gate).
  s.state.state.speed = 0.0;
  EXPECT_EQ(carTracks(world.tracker, {{"car-1", s}}, world.end).begin()->first, world.parked_id);
  // ... unless it had its own track already.
  EXPECT_EQ(carTracks(world.tracker, {{"car-1", s}}, world.end, {{"car-1", world.driving_id}}).begin()->first,
            world.driving_id);
  // A previous track out of reach is not kept.
  s.state.state.x += 5.0;
  EXPECT_TRUE(carTracks(world.tracker, {{"car-1", s}}, world.end, {{"car-1", world.driving_id}}).empty());
}

}  // namespace
}  // namespace avp::parking
