#include <cmath>
#include <random>
#include <numbers>

#include <gtest/gtest.h>

#include "avp/vehicle/vehicle_model.hpp"

namespace avp {
namespace {

VehicleParams testParams() {
  VehicleParams p;
  p.wheelbase = 2.5;
  p.max_steering_angle = 0.55;
  p.max_steering_rate = 0.6;
  p.max_speed = 3.0;
  p.max_reverse_speed = 1.0;
  p.max_acceleration = 1.0;
  p.max_deceleration = 2.0;
  return p;
}

double positionError(const VehicleState& a, const VehicleState& b) { return std::hypot(a.x - b.x, a.y - b.y); }

TEST(VehicleParams, TurningRadiusAndFootprint) {
  const VehicleParams p = testParams();
  EXPECT_NEAR(p.minTurningRadius(), 2.5 / std::tan(0.55), 1e-12);
  const OrientedBox box = p.footprint(Pose2(0, 0, 0));
  const auto c = box.corners();
  EXPECT_NEAR(c[0].x(), -p.rear_overhang, 1e-12);                // rear bumper
  EXPECT_NEAR(c[1].x(), p.length - p.rear_overhang, 1e-12);      // front bumper
  EXPECT_NEAR(c[0].y(), -0.5 * p.width, 1e-12);
}

TEST(VehicleParams, ValidationNamesTheBadField) {
  VehicleParams p = testParams();
  EXPECT_TRUE(p.validate().has_value());
  p.width = -1.0;
  ASSERT_FALSE(p.validate().has_value());
  EXPECT_NE(p.validate().error().find("width"), std::string::npos);
  p = testParams();
  p.max_speed = std::nan("");
  EXPECT_NE(p.validate().error().find("max_speed"), std::string::npos);
  p = testParams();
  p.wheelbase = 5.0;  // longer than the car
  EXPECT_NE(p.validate().error().find("exceeds"), std::string::npos);
}

// Constant steering xi at constant speed: a circle of radius L / tan(xi).
TEST(VehicleModel, ConstantSteeringFollowsCircleOfRadiusLOverTanXi) {
  const VehicleModel model(testParams());
  const VehicleState start{1.0, -2.0, 0.4, 2.0, 0.3};
  const double radius = 2.5 / std::tan(0.3);
  const Vec2 centre(start.x - radius * std::sin(start.heading), start.y + radius * std::cos(start.heading));
  const double period = 2.0 * std::numbers::pi * radius / start.speed;
  VehicleState s = start;
  for (int i = 0; i < 40; ++i) {
    s = model.propagate(s, {0.0, 0.0}, period / 40.0);
    EXPECT_NEAR((Vec2(s.x, s.y) - centre).norm(), radius, 1e-9);
  }
  EXPECT_NEAR(positionError(s, start), 0.0, 1e-8);
  EXPECT_NEAR(normalizeAngle(s.heading - start.heading), 0.0, 1e-9);
}

TEST(VehicleModel, ArcClosedFormMatchesIntegration) {
  const VehicleModel model(testParams());
  for (double steering : {-0.5, -0.1, 0.0, 0.2, 0.55}) {
    const VehicleState start{0.0, 0.0, 1.0, -0.8, steering};
    const VehicleState arc = model.propagateArc(start, 3.0);
    const VehicleState rk4 = model.propagate(start, {0.0, 0.0}, 3.0, 0.001);
    EXPECT_NEAR(positionError(arc, rk4), 0.0, 1e-10) << steering;
    EXPECT_NEAR(normalizeAngle(arc.heading - rk4.heading), 0.0, 1e-12) << steering;
  }
}

// Braking from v at |a_min| stops after v^2 / (2 |a_min|) and stays stopped.
TEST(VehicleModel, BrakingStopsAfterVSquaredOverTwoA) {
  const VehicleModel model(testParams());
  for (double v : {0.5, 1.0, 3.0}) {
    const VehicleState start{0.0, 0.0, 0.0, v, 0.0};
    const double expected = v * v / (2.0 * 2.0);
    EXPECT_NEAR(model.brakingDistance(v), expected, 1e-12);
    const VehicleState stopped = model.brake(start, 0.0, model.brakingTime(v) + 5.0);
    EXPECT_NEAR(stopped.x, expected, 1e-9) << v;
    EXPECT_EQ(stopped.speed, 0.0);
  }
  // In reverse braking reduces |v| too; it never accelerates the car forward.
  const VehicleState reversing{0.0, 0.0, 0.0, -1.0, 0.0};
  const VehicleState stopped = model.brake(reversing, 0.0, 10.0);
  EXPECT_NEAR(stopped.x, -0.25, 1e-9);
  EXPECT_EQ(stopped.speed, 0.0);
}

TEST(VehicleModel, BrakingWhileSteeringKeepsTheStoppingDistanceAlongTheArc) {
  const VehicleModel model(testParams());
  // Steering rate 0 keeps xi: the car stops on the circle after v^2/(2a) of arc.
  const VehicleState start{0.0, 0.0, 0.0, 2.0, 0.3};
  const VehicleState stopped = model.brake(start, 0.0, 3.0);
  const double radius = 2.5 / std::tan(0.3);
  const double arc = 2.0 * 2.0 / (2.0 * 2.0);
  EXPECT_NEAR(stopped.heading, arc / radius, 1e-9);
  EXPECT_NEAR(stopped.x, radius * std::sin(arc / radius), 1e-9);
}

// Classical RK4: halving the step divides the error by about 2^4 = 16.
TEST(VehicleModel, Rk4ErrorShrinksAtFourthOrderOnCircle) {
  const VehicleModel model(testParams());
  const VehicleState start{0.0, 0.0, 0.0, 3.0, 0.5};
  const VehicleState exact = model.propagateArc(start, 4.0);
  double previous = 0.0;
  for (double h : {0.4, 0.2, 0.1}) {
    const double error = positionError(model.propagate(start, {0.0, 0.0}, 4.0, h), exact);
    if (previous > 0.0) {
      EXPECT_GT(previous / error, 12.0) << h;
      EXPECT_LT(previous / error, 20.0) << h;
    }
    previous = error;
  }
}

TEST(VehicleModel, Rk4ErrorShrinksAtFourthOrderWithChangingSpeedAndSteering) {
  VehicleParams params = testParams();
  params.max_speed = 10.0;
  const VehicleModel model(params);
  const VehicleState start{0.0, 0.0, 0.0, 1.0, -0.3};
  const VehicleControl u{0.8, 0.15};  // no bound is reached within 4 s
  const VehicleState reference = model.propagate(start, u, 4.0, 0.4 / 256);
  ASSERT_LT(reference.steering, params.max_steering_angle);
  double previous = 0.0;
  for (double h : {0.4, 0.2, 0.1}) {
    const double error = positionError(model.propagate(start, u, 4.0, h), reference);
    if (previous > 0.0) {
      EXPECT_GT(previous / error, 12.0) << h;
      EXPECT_LT(previous / error, 20.0) << h;
    }
    previous = error;
  }
}

TEST(VehicleModel, SteeringSaturatesAtItsBoundThenFollowsAnArc) {
  const VehicleModel model(testParams());
  const VehicleState start{0.0, 0.0, 0.0, 2.0, 0.0};
  // At 0.6 rad/s the wheel reaches 0.55 rad after 0.55 / 0.6 s.
  const double t_sat = 0.55 / 0.6;
  const VehicleState end = model.propagate(start, {0.0, 10.0}, 2.0, 0.001);
  const VehicleState at_bound = model.propagate(start, {0.0, 0.6}, t_sat, 0.001);
  EXPECT_NEAR(at_bound.steering, 0.55, 1e-12);
  const VehicleState expected = model.propagateArc(at_bound, 2.0 - t_sat);
  EXPECT_DOUBLE_EQ(end.steering, 0.55);
  EXPECT_NEAR(positionError(end, expected), 0.0, 1e-9);
}

TEST(VehicleModel, SpeedSaturatesAtMaxSpeed) {
  const VehicleModel model(testParams());
  // From 2.5 m/s at 1 m/s^2 the car reaches 3 m/s after 0.5 s:
  // x = 2.5 * 0.5 + 0.5 * 1 * 0.5^2 + 3 * 0.5 = 2.875 m.
  const VehicleState end = model.propagate({0.0, 0.0, 0.0, 2.5, 0.0}, {5.0, 0.0}, 1.0);
  EXPECT_DOUBLE_EQ(end.speed, 3.0);
  EXPECT_NEAR(end.x, 2.875, 1e-12);
  // The requested 5 m/s^2 was clamped to a_max = 1 m/s^2.
  EXPECT_EQ(model.clamp({5.0, -9.0}, 1.0).acceleration, 1.0);
  EXPECT_EQ(model.clamp({5.0, -9.0}, 1.0).steering_rate, -0.6);
  // Braking is bounded by |a_min| = 2 in both directions of travel.
  EXPECT_EQ(model.clamp({-5.0, 0.0}, 1.0).acceleration, -2.0);
  EXPECT_EQ(model.clamp({5.0, 0.0}, -1.0).acceleration, 2.0);
  EXPECT_EQ(model.clamp({-5.0, 0.0}, -1.0).acceleration, -1.0);
  EXPECT_EQ(model.clamp({-5.0, 0.0}, 0.0).acceleration, -1.0);
}

TEST(VehicleModel, BrakingThroughZeroSwitchesToTheAccelerationBound) {
  const VehicleModel model(testParams());
  // From 1 m/s, a = -5 requested: brakes at 2 m/s^2 for 0.5 s (0.25 m),
  // then accelerates backwards at a_max = 1 m/s^2 for 1 s (0.5 m back).
  const VehicleState end = model.propagate({0.0, 0.0, 0.0, 1.0, 0.0}, {-5.0, 0.0}, 1.5);
  EXPECT_NEAR(end.speed, -1.0, 1e-12);
  EXPECT_NEAR(end.x, 0.25 - 0.5, 1e-12);
}

}  // namespace
}  // namespace avp

namespace avp {
namespace {

TEST(VehicleModel, MidpointStepsAgreeWithRk4) {
  const VehicleModel model{VehicleParams{}};
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst_position = 0.0, worst_heading = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const VehicleState s{10 * u(rng), 10 * u(rng), 3 * u(rng), 1.0 + 2.0 * u(rng), 0.6 * u(rng)};
    const VehicleControl c{2.0 * u(rng), 0.6 * u(rng)};
    const VehicleState a = model.stepMidpoint(s, c, 0.05), b = model.propagate(s, c, 0.05, 0.001);
    worst_position = std::max(worst_position, std::hypot(a.x - b.x, a.y - b.y));
    worst_heading = std::max(worst_heading, std::abs(a.heading - b.heading));
    ASSERT_NEAR(a.speed, b.speed, 1e-9) << i;  // linear, with the same bounds and the same stop at zero
    ASSERT_NEAR(a.steering, b.steering, 1e-9) << i;
  }
  EXPECT_LT(worst_position, 1e-3);
  EXPECT_LT(worst_heading, 1e-3);
}

}  // namespace
}  // namespace avp
