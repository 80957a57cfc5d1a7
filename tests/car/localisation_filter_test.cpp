// The localisation EKF: dead reckoning, the Mahalanobis gate against a
// hand computation, delayed fixes against fixes fused on time, and the
// reliability of sources (a biased one, one that stops).
#include <random>

#include <gtest/gtest.h>

#include "avp/car/localisation_filter.hpp"

namespace avp::car {
namespace {

constexpr double kDt = 0.02;

// A car on a circle of radius 10 at 1 m/s, from (0, 0) heading +x.
Pose2 truth(double t) {
  const double w = 0.1, r = 10.0;
  return Pose2(r * std::sin(w * t), r * (1.0 - std::cos(w * t)), w * t);
}

PoseFix fixAt(double t, const std::string& source, Vec2 bias = Vec2::Zero(), double sigma = 0.05) {
  PoseFix f;
  f.measured = fromSeconds(t);
  const Pose2 p = truth(t);
  f.pose = Pose2(p.x() + bias.x(), p.y() + bias.y(), p.heading());
  f.covariance = Eigen::Vector3d(sigma * sigma, sigma * sigma, 100.0).asDiagonal();  // position only
  f.source = source;
  return f;
}

TEST(LocalisationFilter, DeadReckoningFollowsTheOdometryAndGrowsUncertain) {
  LocalisationFilter f;
  f.reset(truth(0), Eigen::Matrix3d::Identity() * 1e-4, 0);
  double last_trace = f.covariance().trace();
  for (int k = 1; k <= 500; ++k) {
    f.predict({fromSeconds(k * kDt), 1.0, 0.1});
    EXPECT_GT(f.covariance().trace(), last_trace);
    last_trace = f.covariance().trace();
  }
  // Exact odometry, midpoint integration of a circle: millimetres after 10 m.
  EXPECT_NEAR(f.pose().x(), truth(10).x(), 2e-3);
  EXPECT_NEAR(f.pose().y(), truth(10).y(), 2e-3);
  EXPECT_NEAR(f.pose().heading(), 1.0, 1e-9);
}

TEST(LocalisationFilter, GateMatchesTheMahalanobisDistanceByHand) {
  // P = 0.01 I (position), R = 0.01 I: S = 0.02 I, d^2 = |y|^2 / 0.02;
  // the 2-dof gate 13.82 lets 0.5 m through (12.5) and not 0.6 m (18).
  for (const auto& [offset, fused] : {std::pair{0.5, true}, std::pair{0.6, false}}) {
    LocalisationFilter f;
    f.reset(Pose2(0, 0, 0), Eigen::Vector3d(0.01, 0.01, 0.001).asDiagonal(), fromSeconds(1.0));
    PoseFix fix;
    fix.measured = fromSeconds(1.0);
    fix.pose = Pose2(offset, 0.0, 0.0);
    fix.covariance = Eigen::Vector3d(0.01, 0.01, 100.0).asDiagonal();
    fix.source = "cam";
    EXPECT_EQ(f.correct(fix), fused ? FixOutcome::kFused : FixOutcome::kRejected) << offset;
    // Fused: equal variances, the estimate goes half way.
    EXPECT_NEAR(f.pose().x(), fused ? 0.5 * offset : 0.0, 1e-12);
    if (fused) {
      EXPECT_NEAR(f.covariance()(0, 0), 0.005, 1e-12);
    }
  }
}

TEST(LocalisationFilter, AFixOfThePointAheadCorrectsTheHeadingThroughItsLeverArm) {
  // State (0, 0, 0), P = 0.01 I; a fix of the point 1 m ahead at (1, 0.1),
  // R = 0.01 I (position only). H = [1 0 0; 0 1 1], S = diag(0.02, 0.03),
  // K = P H' S^-1 = [0.5 0; 0 1/3; 0 1/3]: y and the heading move 0.1 / 3.
  LocalisationFilter f;
  f.reset(Pose2(0, 0, 0), Eigen::Matrix3d::Identity() * 0.01, fromSeconds(1.0));
  PoseFix fix;
  fix.measured = fromSeconds(1.0);
  fix.pose = Pose2(1.0, 0.1, 0.0);
  fix.lever_m = 1.0;
  fix.covariance = Eigen::Vector3d(0.01, 0.01, 100.0).asDiagonal();
  fix.source = "cam";
  ASSERT_EQ(f.correct(fix), FixOutcome::kFused);
  EXPECT_NEAR(f.pose().x(), 0.0, 1e-12);
  EXPECT_NEAR(f.pose().y(), 0.1 / 3.0, 1e-12);
  EXPECT_NEAR(f.pose().heading(), 0.1 / 3.0, 1e-12);
  // (I - K H) P: the heading's variance 0.01 - 0.01 / 3, and now tied to y.
  EXPECT_NEAR(f.covariance()(2, 2), 0.01 * 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(f.covariance()(1, 2), -0.01 / 3.0, 1e-12);
}

TEST(LocalisationFilter, AtRestOnNoisyFixesOfItsMiddleTheHeadingHolds) {
  // A car standing 400 s (noisy odometry of nothing) with fixes of its
  // body's middle, 1.4 m ahead of the axle, every 0.1 s with 0.1 m of noise.
  // Moving such fixes back to the axle along the estimate's own heading fed
  // their error into the heading: a standing car's estimate turned 1 rad.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  const Pose2 parked(9.3, 10.2, 0.25);
  const double lever = 1.4;
  LocalisationFilter f;
  f.reset(parked, Eigen::Vector3d(0.0016, 0.0016, 0.0004).asDiagonal(), 0);
  double worst = 0.0;
  for (int k = 1; k <= 20000; ++k) {
    const double t = k * kDt;
    f.predict({fromSeconds(t), 0.02 * n(rng), 0.005 * n(rng)});
    if (k % 5 != 0) continue;
    PoseFix fix;
    fix.measured = fromSeconds(t - 0.1);
    const Vec2 middle = (parked * Pose2(lever, 0.0, 0.0)).translation() + 0.1 * Vec2(n(rng), n(rng));
    fix.pose = Pose2(middle.x(), middle.y(), 0.0);
    fix.lever_m = lever;
    fix.covariance = Eigen::Vector3d(0.0325, 0.0325, 1e4).asDiagonal();
    fix.source = "infrastructure";
    f.correct(fix);
    worst = std::max(worst, std::abs(normalizeAngle(f.pose().heading() - parked.heading())));
  }
  EXPECT_LT(worst, 0.08);
  EXPECT_LT((f.pose().translation() - parked.translation()).norm(), 0.1);
  EXPECT_TRUE(f.sources().at("infrastructure").reliable);
}

TEST(LocalisationFilter, ADelayedFixIsFusedWhereItBelongs) {
  // Two filters start 0.4 m off; one gets the fix of t = 4.5 s at 4.5 s,
  // the other only at 5 s (it travelled): they must end up the same.
  const Pose2 start(0.4, -0.3, 0.05);
  LocalisationFilter on_time, late;
  for (LocalisationFilter* f : {&on_time, &late}) f->reset(start, Eigen::Vector3d(0.25, 0.25, 0.01).asDiagonal(), 0);
  const PoseFix fix = fixAt(4.5, "cam");
  for (int k = 1; k <= 250; ++k) {
    const OdometryInput o{fromSeconds(k * kDt), 1.0, 0.1};
    on_time.predict(o);
    late.predict(o);
    if (k == 225) {
      ASSERT_EQ(on_time.correct(fix), FixOutcome::kFused);
    }
  }
  ASSERT_EQ(late.correct(fix), FixOutcome::kFused);
  EXPECT_NEAR(late.pose().x(), on_time.pose().x(), 1e-9);
  EXPECT_NEAR(late.pose().y(), on_time.pose().y(), 1e-9);
  EXPECT_NEAR(late.pose().heading(), on_time.pose().heading(), 1e-9);
  EXPECT_NEAR((late.covariance() - on_time.covariance()).norm(), 0.0, 1e-12);
  // And the fix helped: nearer the truth than without it.
  EXPECT_LT((late.pose().translation() - truth(5).translation()).norm(), 0.15);
  // A fix older than the history is refused as too old.
  EXPECT_EQ(late.correct(fixAt(1.0, "cam")), FixOutcome::kTooOld);
}

TEST(LocalisationFilter, ABiasedSourceIsFlaggedAndTheGoodOneKeepsTheCarLocalised) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.05);
  LocalisationFilter f;
  f.reset(truth(0), Eigen::Vector3d(0.04, 0.04, 0.01).asDiagonal(), 0);
  int biased_fused = 0;
  for (int k = 1; k <= 1500; ++k) {
    const double t = k * kDt;
    f.predict({fromSeconds(t), 1.0 + noise(rng) * 0.2, 0.1 + noise(rng) * 0.1});
    if (k % 10 == 0) {
      f.correct(fixAt(t, "good", Vec2(noise(rng), noise(rng))));
      biased_fused += f.correct(fixAt(t, "biased", Vec2(1.5 + noise(rng), noise(rng)))) == FixOutcome::kFused;
    }
  }
  EXPECT_FALSE(f.sources().at("biased").reliable);
  EXPECT_TRUE(f.sources().at("good").reliable);
  EXPECT_TRUE(f.anyUnreliable());
  EXPECT_EQ(biased_fused, 0);
  EXPECT_LT((f.pose().translation() - truth(30).translation()).norm(), 0.15);
}

TEST(LocalisationFilter, ABiasedSourceAloneIsFlaggedAndNotLetBackAsTheFilterDrifts) {
  LocalisationFilter f;
  f.reset(truth(0), Eigen::Vector3d(0.04, 0.04, 0.01).asDiagonal(), 0);
  for (int k = 1; k <= 3000; ++k) {
    const double t = k * kDt;
    f.predict({fromSeconds(t), 1.0, 0.1});
    if (k % 10 == 0) f.correct(fixAt(t, "biased", Vec2(1.2, 0.0)));
  }
  EXPECT_FALSE(f.sources().at("biased").reliable);
  EXPECT_EQ(f.sources().at("biased").fused, 0u);
  // Dead reckoning on exact odometry: still where the car is.
  EXPECT_LT((f.pose().translation() - truth(60).translation()).norm(), 0.05);
}

TEST(LocalisationFilter, WhenFixesStopTheUncertaintyGrows) {
  LocalisationFilter f;
  f.reset(truth(0), Eigen::Vector3d(0.04, 0.04, 0.01).asDiagonal(), 0);
  double sigma_at_stop = 0.0;
  for (int k = 1; k <= 1500; ++k) {
    const double t = k * kDt;
    f.predict({fromSeconds(t), 1.0, 0.1});
    if (t <= 5.0 && k % 10 == 0) {
      EXPECT_EQ(f.correct(fixAt(t, "cam")), FixOutcome::kFused);
    }
    if (k == 250) sigma_at_stop = f.positionSigma();
  }
  EXPECT_LT(sigma_at_stop, 0.06);
  EXPECT_GT(f.positionSigma(), 2.0 * sigma_at_stop);
  EXPECT_TRUE(f.sources().at("cam").reliable);  // silent is not unreliable
}

TEST(LocalisationFilter, InvalidFixesAreRefused) {
  LocalisationFilter f;
  f.reset(Pose2(0, 0, 0), Eigen::Matrix3d::Identity() * 0.01, 0);
  PoseFix bad = fixAt(0.0, "cam");
  bad.pose = Pose2(std::numeric_limits<double>::quiet_NaN(), 0, 0);
  EXPECT_EQ(f.correct(bad), FixOutcome::kInvalid);
  bad = fixAt(0.0, "cam");
  bad.covariance(0, 0) = -1.0;
  EXPECT_EQ(f.correct(bad), FixOutcome::kInvalid);
  EXPECT_TRUE(f.pose().translation().allFinite());
}

}  // namespace
}  // namespace avp::car
