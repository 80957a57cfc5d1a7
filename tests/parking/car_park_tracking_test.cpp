// CarParkTracking: the server's tracking without DDS. Frames of a sensor that
// sees the whole square go in; what goes out is checked against the rules
// of the header: after a batch with frames, at most once a publish period;
// an AVP car's track is its fix, published with its id, and never learnt.
#include <gtest/gtest.h>

#include <algorithm>

#include "avp/parking/car_park_tracking.hpp"
#include "avp/vehicle/vehicle_params.hpp"

namespace avp::parking {
namespace {

Premises openSquare() {
  Premises p;
  p.id = "square";
  p.bounds = Eigen::AlignedBox2d(Vec2(0, 0), Vec2(40, 40));
  InfrastructureSensor camera;
  camera.id = "camera";
  camera.coverage = Polygon({Vec2(0, 0), Vec2(40, 0), Vec2(40, 40), Vec2(0, 40)});
  p.sensors.push_back(camera);
  return p;
}

Detections frameOf(ObjectClass what, const Vec2& at, TimeNs t) {
  Detections d;
  d.stamp = d.measured = t;
  d.sensor_id = "camera";
  Detection det;
  det.object_class = what;
  det.position = at;
  det.covariance = 0.01 * Eigen::Matrix2d::Identity();
  d.detections.push_back(det);
  return d;
}

TEST(CarParkTracking, PublishesOnlyAfterABatchWithFramesAndAtMostOnceAPeriod) {
  const Premises square = openSquare();
  MotionPatterns motion;
  CarParkTracking tracking(square, motion);
  const double period = CarParkTrackingConfig{}.publish_period_s;
  int published = 0;
  // A walker seen at 50 Hz for 2 s, each frame its own batch.
  for (int k = 0; k < 100; ++k) {
    const TimeNs t = fromSeconds(0.02 * k);
    tracking.onDetections(frameOf(ObjectClass::kPedestrian, Vec2(5.0 + 0.03 * k, 20.0), t));
    if (tracking.publish(t).moving) ++published;
  }
  EXPECT_LE(published, static_cast<int>(2.0 / period) + 1);
  EXPECT_GE(published, static_cast<int>(2.0 / period) - 1);
  // A batch without frames publishes nothing, however long after.
  EXPECT_FALSE(tracking.publish(fromSeconds(3.0)).moving.has_value());
  // The walker's track is confirmed and goes out as a pedestrian.
  tracking.onDetections(frameOf(ObjectClass::kPedestrian, Vec2(8.0, 20.0), fromSeconds(3.0)));
  const auto out = tracking.publish(fromSeconds(3.0));
  ASSERT_TRUE(out.moving.has_value());
  ASSERT_EQ(out.moving->objects.size(), 1u);
  EXPECT_EQ(out.moving->objects[0].object_class, ObjectClass::kPedestrian);
  EXPECT_TRUE(out.fixes.empty()) << "no AVP car";
}

// A car drives east at 1 m/s for 6 s, then stands still for 8 s, so that its
// track's trajectory ends (stopped); with `avp`, it says where it is as an
// AVP car does. Returns the fixes published, and whether its track went out
// with its id.
struct DriveAndStop {
  std::size_t fixes = 0;
  bool named = false;
  std::size_t learnt = 0;
};
DriveAndStop driveAndStop(bool avp) {
  const Premises square = openSquare();
  MotionPatternsConfig config;
  config.min_learnt = 0;
  MotionPatterns motion(config);
  CarParkTracking tracking(square, motion);
  DriveAndStop r;
  for (int k = 0; k <= 140; ++k) {
    const TimeNs t = fromSeconds(0.1 * k);
    const Vec2 at(5.0 + 0.1 * std::min(k, 60), 20.0);
    if (avp) {
      CarStatus s;
      s.stamp = t;
      s.car_id = "car-1";
      s.state.stamp = t;
      // The status is of the rear axle; the detections are of the body's middle.
      s.state.state.x = at.x() - VehicleParams{}.centreAhead();
      s.state.state.y = at.y();
      s.state.state.speed = k < 60 ? 1.0 : 0.0;
      s.mission = MissionState::kDriving;
      tracking.onCarStatus(s);
    }
    tracking.onDetections(frameOf(ObjectClass::kCar, at, t));
    const auto out = tracking.publish(t);
    r.fixes += out.fixes.size();
    for (const LocalisationFix& f : out.fixes) EXPECT_EQ(f.car_id, "car-1");
    if (out.moving) {
      for (const MovingObject& o : out.moving->objects) r.named |= o.car_id == "car-1";
    }
    r.learnt += tracking.takeLearnt();
  }
  EXPECT_EQ(r.learnt, motion.model(ObjectClass::kCar)->learnt());
  return r;
}

TEST(CarParkTracking, AnAvpCarsTrackIsItsFixAndItsTrajectoryIsNeverLearnt) {
  const DriveAndStop avp = driveAndStop(true);
  EXPECT_TRUE(avp.named) << "the car's track goes out with its id";
  EXPECT_GT(avp.fixes, 50u) << "about one fix per publication while tracked";
  EXPECT_EQ(avp.learnt, 0u) << "an AVP car's trajectory is not a motion pattern";
  // The same drive by a car the system does not know is learnt, and gets no fix.
  const DriveAndStop other = driveAndStop(false);
  EXPECT_FALSE(other.named);
  EXPECT_EQ(other.fixes, 0u);
  EXPECT_EQ(other.learnt, 1u);
}

}  // namespace
}  // namespace avp::parking
