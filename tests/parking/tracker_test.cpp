#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "avp/parking/assignment.hpp"
#include "avp/parking/multi_target_tracker.hpp"

namespace avp::parking {
namespace {

// The objective the assignment minimises: assigned costs, and `forbidden`
// for every row and column left out.
double objective(const std::vector<std::vector<double>>& cost, const std::vector<int>& a, double forbidden) {
  const std::size_t cols = cost.empty() ? 0 : cost[0].size();
  double total = 0.0;
  std::vector<bool> col_used(cols, false);
  for (std::size_t r = 0; r < a.size(); ++r) {
    if (a[r] < 0) {
      total += forbidden;
      continue;
    }
    total += cost[r][static_cast<std::size_t>(a[r])];
    col_used[static_cast<std::size_t>(a[r])] = true;
  }
  for (bool u : col_used) total += u ? 0.0 : forbidden;
  return total;
}

// Every partial matching of allowed pairs, by recursion.
double bruteForce(const std::vector<std::vector<double>>& cost, double forbidden, std::size_t row,
                  std::vector<int>& a, std::vector<bool>& used) {
  if (row == cost.size()) return objective(cost, a, forbidden);
  a[row] = -1;
  double best = bruteForce(cost, forbidden, row + 1, a, used);
  for (std::size_t c = 0; c < used.size(); ++c) {
    if (used[c] || cost[row][c] >= forbidden) continue;
    used[c] = true;
    a[row] = static_cast<int>(c);
    best = std::min(best, bruteForce(cost, forbidden, row + 1, a, used));
    used[c] = false;
  }
  a[row] = -1;
  return best;
}

TEST(Assignment, IsOptimalAgainstBruteForce) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(0.0, 12.0);
  for (int trial = 0; trial < 300; ++trial) {
    const std::size_t rows = 1 + trial % 6, cols = 1 + (trial / 6) % 6;
    std::vector<std::vector<double>> cost(rows, std::vector<double>(cols));
    for (auto& row : cost) {
      for (double& c : row) c = u(rng);  // about a quarter above the gate of 9
    }
    const auto a = optimalAssignment(cost, 9.0);
    for (std::size_t r = 0; r < rows; ++r) {
      if (a[r] >= 0) {
        ASSERT_LT(cost[r][static_cast<std::size_t>(a[r])], 9.0) << "a forbidden pair";
      }
    }
    std::vector<int> scratch(rows, -1);
    std::vector<bool> used(cols, false);
    EXPECT_NEAR(objective(cost, a, 9.0), bruteForce(cost, 9.0, 0, scratch, used), 1e-9) << "trial " << trial;
  }
}

Detection at(const Vec2& p, double sigma, ObjectClass c = ObjectClass::kPedestrian) {
  return {c, p, sigma * sigma * Eigen::Matrix2d::Identity()};
}

Detections frame(TimeNs t, std::vector<Detection> d, std::string sensor = "s1") {
  return {t, std::move(sensor), 0, t, std::move(d)};
}

const Eigen::AlignedBox2d kPremises(Vec2(0, 0), Vec2(60, 40));
constexpr TimeNs kFrame = 100'000'000;  // 10 Hz

TEST(Tracker, FollowsOneWalkerAndEstimatesItsVelocity) {
  MultiTargetTracker tracker({}, kPremises);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 0.15);
  const Vec2 start(5, 10), v(1.2, 0.4);
  double squared_error = 0.0;
  Vec2 mean_velocity = Vec2::Zero();
  int n = 0;
  for (int k = 0; k < 200; ++k) {
    const TimeNs t = k * kFrame;
    const Vec2 truth = start + toSeconds(t) * v;
    tracker.update(frame(t, {at(truth + Vec2(noise(rng), noise(rng)), 0.15)}));
    if (k >= 50) {
      squared_error += (tracker.tracks().front().position() - truth).squaredNorm();
      mean_velocity += tracker.tracks().front().velocity();
      ++n;
    }
  }
  mean_velocity /= n;
  ASSERT_EQ(tracker.tracks().size(), 1u);
  const Track& track = tracker.tracks().front();
  EXPECT_TRUE(track.confirmed);
  // Tuned for walkers who change pace (1 m/s^2), the filter's velocity
  // wanders within its own uncertainty; on average it is the true one.
  const Eigen::Vector2d error = track.velocity() - v;
  EXPECT_LT(error.dot(track.P.bottomRightCorner<2, 2>().ldlt().solve(error)), 13.8) << "chi^2, 2 dof, 99.9 %";
  EXPECT_LT((mean_velocity - v).norm(), 0.08);
  // The filter averages the noise: its error is below the sensor's (0.15 m per axis).
  EXPECT_LT(std::sqrt(squared_error / n), 0.15 * std::sqrt(2.0) * 0.7);
  EXPECT_EQ(track.objectClass(), ObjectClass::kPedestrian);
}

TEST(Tracker, KeepsIdentitiesOfTwoWalkersWhoseLinesCross) {
  MultiTargetTracker tracker({}, kPremises);
  std::mt19937_64 rng(2);
  std::normal_distribution<double> noise(0.0, 0.1);
  // They cross at (20, 20) at t = 5 s, at right angles.
  const auto a = [](double t) { return Vec2(14 + 1.2 * t, 20); };
  const auto b = [](double t) { return Vec2(20, 14 + 1.2 * t); };
  std::uint32_t id_a = 0, id_b = 0;
  for (int k = 0; k <= 100; ++k) {
    const TimeNs t = k * kFrame;
    std::vector<Detection> d{at(a(toSeconds(t)) + Vec2(noise(rng), noise(rng)), 0.1),
                             at(b(toSeconds(t)) + Vec2(noise(rng), noise(rng)), 0.1)};
    if (k % 2) std::swap(d[0], d[1]);  // the order of detections means nothing
    tracker.update(frame(t, d));
    if (k == 20) {
      for (const Track& tr : tracker.tracks()) (tr.position().y() < 20.5 && tr.position().y() > 19.5 ? id_a : id_b) = tr.id;
    }
  }
  ASSERT_EQ(tracker.tracks().size(), 2u);
  ASSERT_NE(id_a, id_b);
  for (const Track& tr : tracker.tracks()) {
    const Vec2 expected = tr.id == id_a ? a(10.0) : b(10.0);
    EXPECT_LT((tr.position() - expected).norm(), 0.5) << "track " << tr.id << " swapped";
  }
}

TEST(Tracker, AFalseAlarmIsNeverConfirmed) {
  MultiTargetTracker tracker({}, kPremises);
  tracker.update(frame(0, {at({30, 30}, 0.15)}));
  EXPECT_FALSE(tracker.tracks().front().confirmed);
  for (int k = 1; k < 10; ++k) tracker.update(frame(k * kFrame, {}));
  EXPECT_TRUE(tracker.tracks().empty()) << "M of N failed: deleted";
  EXPECT_TRUE(tracker.takeFinished().empty()) << "an unconfirmed track teaches nothing";
}

TEST(Tracker, CoastsThroughAShortOcclusionAndDropsALostTrack) {
  MultiTargetTracker tracker({}, kPremises);
  const auto walker = [](TimeNs t) { return Vec2(10 + 1.0 * toSeconds(t), 10); };
  for (int k = 0; k < 20; ++k) tracker.update(frame(k * kFrame, {at(walker(k * kFrame), 0.1)}));
  const std::uint32_t id = tracker.tracks().front().id;
  // Hidden for 1.5 s (coast 2 s), then seen again where it walked to.
  for (int k = 20; k < 35; ++k) tracker.update(frame(k * kFrame, {}));
  ASSERT_EQ(tracker.tracks().size(), 1u);
  for (int k = 35; k < 40; ++k) tracker.update(frame(k * kFrame, {at(walker(k * kFrame), 0.1)}));
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_EQ(tracker.tracks().front().id, id) << "the same track after the occlusion";
  // Gone for good: deleted after 2 s, its trajectory handed over.
  tracker.advanceTo(40 * kFrame + 2'100'000'000);
  EXPECT_TRUE(tracker.tracks().empty());
  const auto done = tracker.takeFinished();
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].end, TrajectoryEnd::kLost);
  EXPECT_EQ(done[0].points.size(), 25u);
}

TEST(Tracker, TheClassIsKeptByVote) {
  MultiTargetTracker tracker({}, kPremises);
  for (int k = 0; k < 10; ++k) {
    const ObjectClass c = k % 3 == 0 ? ObjectClass::kCar : ObjectClass::kPedestrian;  // 4 car, 6 pedestrian
    tracker.update(frame(k * kFrame, {at({20, 20}, 0.1, c)}));
  }
  EXPECT_EQ(tracker.tracks().front().objectClass(), ObjectClass::kPedestrian);
}

TEST(Tracker, EndsTrajectoriesWhenStoppedAndWhenLeaving) {
  MultiTargetTrackerConfig c;
  c.stopped_s = 3.0;
  MultiTargetTracker tracker(c, kPremises);
  TimeNs t = 0;
  Vec2 p(10, 10);
  const auto step = [&](const Vec2& v, int frames) {
    for (int k = 0; k < frames; ++k, t += kFrame) {
      p += toSeconds(kFrame) * v;
      tracker.update(frame(t, {at(p, 0.05)}));
    }
  };
  step({1.0, 0.0}, 50);  // walks 5 s
  step({0.0, 0.0}, 60);  // stands 6 s
  auto done = tracker.takeFinished();
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].end, TrajectoryEnd::kStopped);
  EXPECT_NEAR(done[0].points.back().position.x(), 15.0, 0.3);
  step({0.0, -1.5}, 80);  // walks out of the premises (y < 0)
  done = tracker.takeFinished();
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].end, TrajectoryEnd::kLeftPremises);
  EXPECT_LT(done[0].points.front().position.y(), 10.5) << "the new trajectory began when it moved again";
  EXPECT_TRUE(tracker.tracks().empty());
}

TEST(Tracker, ATrackOutOfASensorsCoverageHasNoChanceThere) {
  // Sensor "west" sees x < 30 only; a walker at x = 40 is seen by "east".
  MultiTargetTracker tracker({}, kPremises,
                             [](const std::string& s, const Vec2& p) { return s == "west" ? p.x() < 30 : p.x() >= 30; });
  for (int k = 0; k < 30; ++k) {
    tracker.update(frame(k * kFrame, {at({40, 10}, 0.1)}, "east"));
    tracker.update(frame(k * kFrame + 50'000'000, {}, "west"));  // says nothing of it
  }
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_TRUE(tracker.tracks().front().confirmed);
}

}  // namespace
}  // namespace avp::parking
