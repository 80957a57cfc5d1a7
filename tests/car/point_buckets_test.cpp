// PointBuckets against a scan of every point, on seeded random clouds.
#include <random>

#include <gtest/gtest.h>

#include "avp/car/point_buckets.hpp"

namespace avp::car {
namespace {

TEST(PointBuckets, AnswersAsAScanOfEveryPointWould) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coord(-20.0, 20.0), radius(0.0, 4.0);
  for (int cloud = 0; cloud < 20; ++cloud) {
    std::vector<Vec2> points(static_cast<std::size_t>(cloud * 40));
    for (Vec2& p : points) p = Vec2(coord(rng), 0.3 * coord(rng));  // a flat cloud: empty buckets too
    const PointBuckets buckets(points, 1.0);
    EXPECT_EQ(buckets.empty(), points.empty());
    for (int q = 0; q < 200; ++q) {
      const Vec2 c(1.2 * coord(rng), 0.5 * coord(rng));  // some queries outside the cloud's box
      const double r = radius(rng);
      double nearest = r;
      bool any = false;
      for (const Vec2& p : points) {
        nearest = std::min(nearest, (p - c).norm());
        any = any || (p - c).squaredNorm() <= r * r;
      }
      EXPECT_EQ(buckets.anyWithin(c, r), any);
      EXPECT_DOUBLE_EQ(buckets.nearestWithin(c, r), nearest);
    }
  }
}

TEST(PointBuckets, APointOnTheQueryCircleCounts) {
  const PointBuckets buckets({Vec2(3.0, 4.0)});
  EXPECT_TRUE(buckets.anyWithin(Vec2::Zero(), 5.0));
  EXPECT_FALSE(buckets.anyWithin(Vec2::Zero(), 4.999));
  EXPECT_DOUBLE_EQ(buckets.nearestWithin(Vec2::Zero(), 10.0), 5.0);
  EXPECT_DOUBLE_EQ(buckets.nearestWithin(Vec2::Zero(), 2.0), 2.0);
}

}  // namespace
}  // namespace avp::car
