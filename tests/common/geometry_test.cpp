#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "avp/geometry/oriented_box.hpp"
#include "avp/geometry/polygon.hpp"
#include "avp/geometry/polyline.hpp"
#include "avp/geometry/pose2.hpp"
#include "avp/geometry/segment.hpp"

namespace avp {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(NormalizeAngle, WrapsIntoHalfOpenInterval) {
  EXPECT_NEAR(normalizeAngle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(normalizeAngle(-kPi), kPi, 1e-12);
  EXPECT_NEAR(normalizeAngle(2 * kPi + 0.25), 0.25, 1e-12);
  EXPECT_NEAR(normalizeAngle(-0.5), -0.5, 1e-12);
}

TEST(Pose2, TransformsPointsByRotationThenTranslation) {
  const Pose2 pose(1.0, 2.0, kPi / 2);
  // (1, 0) rotated by 90 degrees is (0, 1), then moved by (1, 2).
  const Vec2 p = pose.transformPoint({1.0, 0.0});
  EXPECT_NEAR(p.x(), 1.0, 1e-12);
  EXPECT_NEAR(p.y(), 3.0, 1e-12);
  const Vec2 back = pose.inverseTransformPoint(p);
  EXPECT_NEAR(back.x(), 1.0, 1e-12);
  EXPECT_NEAR(back.y(), 0.0, 1e-12);
}

TEST(Pose2, ComposesLikeHomogeneousMatrices) {
  const Pose2 a(1.0, -2.0, 0.7);
  const Pose2 b(-0.5, 3.0, -2.1);
  const Pose2 ab = a * b;
  const Eigen::Isometry2d expected = a.toIsometry() * b.toIsometry();
  EXPECT_NEAR(ab.x(), expected.translation().x(), 1e-12);
  EXPECT_NEAR(ab.y(), expected.translation().y(), 1e-12);
  EXPECT_NEAR(ab.heading(), Eigen::Rotation2Dd(expected.linear()).angle(), 1e-12);

  const Pose2 identity = a * a.inverse();
  EXPECT_NEAR(identity.x(), 0.0, 1e-12);
  EXPECT_NEAR(identity.y(), 0.0, 1e-12);
  EXPECT_NEAR(identity.heading(), 0.0, 1e-12);
}

TEST(Segment, IntersectionIncludesTouchingAndCollinearOverlap) {
  EXPECT_TRUE(segmentsIntersect({0, 0}, {2, 2}, {0, 2}, {2, 0}));
  EXPECT_TRUE(segmentsIntersect({0, 0}, {1, 0}, {1, 0}, {2, 5}));     // shared end point
  EXPECT_TRUE(segmentsIntersect({0, 0}, {2, 0}, {1, 0}, {3, 0}));     // collinear overlap
  EXPECT_FALSE(segmentsIntersect({0, 0}, {1, 0}, {1.5, 0}, {3, 0}));  // collinear, apart
  EXPECT_FALSE(segmentsIntersect({0, 0}, {1, 1}, {0, 1}, {0.4, 0.6}));
  EXPECT_NEAR(distancePointToSegment({1, 1}, {0, 0}, {2, 0}), 1.0, 1e-12);
  EXPECT_NEAR(distancePointToSegment({3, 4}, {0, 0}, {0, 0}), 5.0, 1e-12);
}

TEST(Polygon, AreaOfConcaveLShapeByShoelace) {
  // An L: 2 x 2 square minus its 1 x 1 upper right quarter = 3 m^2.
  const Polygon l({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}});
  EXPECT_NEAR(l.signedArea(), 3.0, 1e-12);
  const Polygon clockwise({{0, 2}, {1, 2}, {1, 1}, {2, 1}, {2, 0}, {0, 0}});
  EXPECT_NEAR(clockwise.signedArea(), -3.0, 1e-12);
  EXPECT_TRUE(l.isSimple());
  EXPECT_TRUE(l.contains({0.5, 1.5}));
  EXPECT_FALSE(l.contains({1.5, 1.5}));  // the missing quarter
  EXPECT_TRUE(l.contains({2.0, 0.5}));   // boundary counts
  EXPECT_NEAR(l.distanceTo({1.5, 1.5}), 0.5, 1e-12);
  EXPECT_EQ(l.distanceTo({0.5, 0.5}), 0.0);
}

TEST(Polygon, BowTieIsNotSimple) {
  EXPECT_FALSE(Polygon({{0, 0}, {1, 1}, {1, 0}, {0, 1}}).isSimple());
  EXPECT_FALSE(Polygon({{0, 0}, {1, 1}}).isSimple());
  EXPECT_FALSE(Polygon({{0, 0}, {1, 1}, {2, 2}}).isSimple());  // no area
}

TEST(Polygon, IntersectsWhenCrossingTouchingOrContained) {
  const Polygon square({{0, 0}, {4, 0}, {4, 4}, {0, 4}});
  EXPECT_TRUE(square.intersects(Polygon({{3, 3}, {5, 3}, {5, 5}, {3, 5}})));
  EXPECT_TRUE(square.intersects(Polygon({{4, 0}, {6, 0}, {6, 4}, {4, 4}})));  // shares an edge
  EXPECT_TRUE(square.intersects(Polygon({{1, 1}, {2, 1}, {2, 2}})));          // inside
  EXPECT_TRUE(Polygon({{1, 1}, {2, 1}, {2, 2}}).intersects(square));
  EXPECT_FALSE(square.intersects(Polygon({{5, 5}, {6, 5}, {6, 6}})));
}

TEST(OrientedBox, CornersOfRotatedBox) {
  const OrientedBox box(Pose2(1.0, 1.0, kPi / 2), 4.0, 2.0);
  const auto c = box.corners();
  // Rear right corner: local (-2, -1) rotated by 90 degrees is (1, -2).
  EXPECT_NEAR(c[0].x(), 2.0, 1e-12);
  EXPECT_NEAR(c[0].y(), -1.0, 1e-12);
  EXPECT_NEAR(box.toPolygon().signedArea(), 8.0, 1e-12);  // counter-clockwise
  EXPECT_TRUE(box.contains({1.9, 2.9}));
  EXPECT_FALSE(box.contains({2.1, 1.0}));
}

TEST(OrientedBox, SeparatingAxisAgreesWithPolygonTest) {
  const OrientedBox a(Pose2(0, 0, 0), 2.0, 2.0);
  // A unit square turned 45 degrees has half-diagonal sqrt(2)/2: it touches
  // a's right side x = 1 when centred at x = 1 + sqrt(2)/2.
  const double touch = 1.0 + std::sqrt(0.5);
  EXPECT_TRUE(a.intersects(OrientedBox(Pose2(touch - 1e-6, 0, kPi / 4), 1.0, 1.0)));
  EXPECT_FALSE(a.intersects(OrientedBox(Pose2(touch + 1e-6, 0, kPi / 4), 1.0, 1.0)));
  for (double x = 1.0; x < 3.0; x += 0.05) {
    const OrientedBox b(Pose2(x, 0.3 * x, 0.4 * x), 1.5, 0.7);
    EXPECT_EQ(a.intersects(b), a.toPolygon().intersects(b.toPolygon())) << "x = " << x;
  }
}

TEST(OrientedBox, ShrunkRemovesMarginOnEverySide) {
  const OrientedBox box(Pose2(0, 0, 0.3), 5.0, 2.5);
  const OrientedBox small = box.shrunk(0.25);
  EXPECT_DOUBLE_EQ(small.length(), 4.5);
  EXPECT_DOUBLE_EQ(small.width(), 2.0);
}

TEST(Polyline, ArcLengthPointsAndProjection) {
  const Polyline line({{0, 0}, {3, 0}, {3, 4}});
  EXPECT_DOUBLE_EQ(line.length(), 7.0);
  EXPECT_TRUE(line.pointAt(5.0).isApprox(Vec2(3, 2)));
  EXPECT_TRUE(line.pointAt(-1.0).isApprox(Vec2(0, 0)));
  EXPECT_TRUE(line.pointAt(99.0).isApprox(Vec2(3, 4)));
  EXPECT_NEAR(line.headingAt(1.0), 0.0, 1e-12);
  EXPECT_NEAR(line.headingAt(4.0), kPi / 2, 1e-12);
  const auto proj = line.project({4, 1});
  EXPECT_NEAR(proj.arc_length, 4.0, 1e-12);
  EXPECT_NEAR(proj.distance, 1.0, 1e-12);
}

}  // namespace
}  // namespace avp

#include "avp/geometry/ray.hpp"

namespace avp {
namespace {

TEST(Ray, MeetsSegmentAtHandComputedDistance) {
  // A wall x = 5 from y = -10 to 10; a ray from the origin at 30 degrees
  // meets it after 5 / cos(30 deg).
  const double a = kPi / 6;
  const Ray ray{{0, 0}, {std::cos(a), std::sin(a)}};
  const auto t = intersect(ray, Vec2(5, -10), Vec2(5, 10));
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(*t, 5.0 / std::cos(a), 1e-12);
  EXPECT_FALSE(intersect(ray, Vec2(-5, -10), Vec2(-5, 10)).has_value());  // behind
  EXPECT_FALSE(intersect(ray, Vec2(5, -10), Vec2(5, 2)).has_value());     // too short
  // Collinear: the nearer end point.
  EXPECT_NEAR(*intersect(Ray{{0, 0}, {1, 0}}, Vec2(7, 0), Vec2(3, 0)), 3.0, 1e-12);
}

TEST(Ray, MeetsCircleWhereItEnters) {
  const Ray ray{{0, 0}, {1, 0}};
  EXPECT_NEAR(*intersect(ray, Vec2(10, 0), 1.0), 9.0, 1e-12);
  // Offset by 0.6: enters at 10 - sqrt(1 - 0.36) = 9.2.
  EXPECT_NEAR(*intersect(ray, Vec2(10, 0.6), 1.0), 9.2, 1e-12);
  EXPECT_FALSE(intersect(ray, Vec2(10, 1.01), 1.0).has_value());
  EXPECT_FALSE(intersect(ray, Vec2(-10, 0), 1.0).has_value());
  EXPECT_EQ(*intersect(ray, Vec2(0.5, 0), 1.0), 0.0);  // inside
}

}  // namespace
}  // namespace avp
