#include <filesystem>
#include <fstream>
#include <random>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "avp/parking/growing_hmm_record.hpp"
#include "avp/parking/motion_patterns.hpp"

namespace avp::parking {
namespace {

TimedPoint at(double t, double x, double y) { return {fromSeconds(t), Vec2(x, y)}; }

TEST(MotionPatterns, ResamplesToTheModelsStepByInterpolation) {
  // 0.4 s apart in, 0.5 s apart out: by hand, x(t) = 2 t on the first leg.
  const std::vector<TimedPoint> in{at(0.0, 0, 0), at(0.4, 0.8, 0), at(0.8, 1.6, 0), at(1.2, 1.6, 1.2)};
  const auto out = resample(in, 0.5);
  ASSERT_EQ(out.size(), 3u);  // t = 0, 0.5, 1.0
  EXPECT_TRUE(out[0].isApprox(Vec2(0, 0)));
  EXPECT_NEAR((out[1] - Vec2(1.0, 0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((out[2] - Vec2(1.6, 0.6)).norm(), 0.0, 1e-9);  // halfway up the last leg
}

// A walker east from (12, 6) at 1.2 m/s for 4 m, then north 6 m: a turn.
FinishedTrajectory turningWalk(std::uint32_t id, double lateral) {
  FinishedTrajectory f{id, ObjectClass::kPedestrian, TrajectoryEnd::kStopped, {}};
  double t = 0.0;
  for (double s = 0.0; s <= 10.0; s += 0.12, t += 0.1) {
    f.points.push_back(at(t, s <= 4.0 ? 12.0 + s : 16.0 + lateral, s <= 4.0 ? 6.0 + lateral : 6.0 + (s - 4.0)));
  }
  return f;
}

// The same walk the other way, from its end back to its start.
FinishedTrajectory walkedBack(FinishedTrajectory f) {
  std::vector<TimedPoint> back(f.points.rbegin(), f.points.rend());
  for (std::size_t k = 0; k < back.size(); ++k) back[k].t = f.points[k].t;
  f.points = std::move(back);
  return f;
}

Track walkerTrack(std::uint32_t id, const Vec2& p, const Vec2& v, TimeNs t, TimeNs began) {
  Track track;
  track.id = id;
  track.confirmed = true;
  track.x << p, v;
  track.P = 0.01 * Eigen::Matrix4d::Identity();
  track.time = t;
  track.votes[ObjectClass::kPedestrian] = 5;
  track.trajectory.push_back({began, p});
  return track;
}

TEST(MotionPatterns, PredictsOnlyOnceAClassHasLearntEnoughAndThenAlongTheLearntTurn) {
  MotionPatternsConfig config;
  config.min_learnt = 30;
  MotionPatterns motion(config);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> lateral(-0.2, 0.2);
  // A car's or an unknown object's trajectory teaches the pedestrians nothing.
  auto car = turningWalk(99, 0.0);
  car.object_class = ObjectClass::kUnknown;
  EXPECT_FALSE(motion.learn(car));
  FinishedTrajectory too_short{98, ObjectClass::kPedestrian, TrajectoryEnd::kLost, {at(0, 0, 0), at(0.5, 1, 0)}};
  EXPECT_FALSE(motion.learn(too_short));
  for (std::uint32_t k = 0; k < 29; ++k) EXPECT_TRUE(motion.learn(turningWalk(k, lateral(rng))));
  // Walking east towards the corner, observed every 0.1 s.
  const auto walkTo = [&](double until) {
    for (double t = 0.0; t <= until + 1e-9; t += 0.1) {
      motion.observe({walkerTrack(7, Vec2(12.0 + 1.2 * t, 6.0), Vec2(1.2, 0), fromSeconds(t), 0)});
    }
  };
  walkTo(1.5);
  EXPECT_FALSE(motion.forecast(walkerTrack(7, {13.8, 6}, {1.2, 0}, fromSeconds(1.5), 0))) << "29 walks are not enough";
  EXPECT_TRUE(motion.learn(turningWalk(29, 0.0)));
  walkTo(1.5);
  const auto forecast = motion.forecast(walkerTrack(7, {13.8, 6}, {1.2, 0}, fromSeconds(1.5), 0));
  ASSERT_TRUE(forecast);
  ASSERT_EQ(forecast->prediction.size(), 10u);
  // Steps every 0.5 s from the last one fed (t = 1.5 s).
  EXPECT_EQ(forecast->prediction.front().stamp, fromSeconds(2.0));
  EXPECT_EQ(forecast->prediction.back().stamp, fromSeconds(6.5));
  // 5 s on: 6 m along the walk, up the north leg (constant velocity: 19.8, 6);
  // the walker's offset from its state's centroid, along the east leg, is
  // carried onto the north leg as a sideways one.
  const Vec2 last = forecast->prediction.back().position;
  EXPECT_NEAR(last.x(), 16.0, 1.2) << last.transpose();
  EXPECT_GT(last.y(), 8.0) << last.transpose();
  ASSERT_FALSE(forecast->goals.empty());
  EXPECT_GT(forecast->goals.front().second, 0.9);
  EXPECT_NEAR((motion.model(ObjectClass::kPedestrian)->goalCentre(forecast->goals.front().first) - Vec2(16, 12)).norm(), 0.0, 0.5);
  EXPECT_EQ(motion.filters(), 1u);
  motion.observe({});
  EXPECT_EQ(motion.filters(), 0u) << "a track that is gone is no longer followed";
}

std::filesystem::path tempFile(const std::string& name) {
  return std::filesystem::path(::testing::TempDir()) / fmt::format("motion_patterns_{}", name);
}

TEST(MotionPatterns, ASavedModelLoadsBackTheSame) {
  MotionPatterns motion;
  std::mt19937_64 rng(10);
  std::uniform_real_distribution<double> lateral(-0.2, 0.2);
  // There and back: all but the first start at the other's goal (journeys).
  for (std::uint32_t k = 0; k < 25; ++k) {
    const auto walk = turningWalk(k, lateral(rng));
    motion.learn(k % 2 == 0 ? walk : walkedBack(walk));
  }
  const auto file = tempFile("roundtrip.pb");
  ASSERT_TRUE(motion.save(file));
  MotionPatterns loaded;
  ASSERT_TRUE(loaded.load(file));
  const GrowingHmm& a = *motion.model(ObjectClass::kPedestrian);
  const GrowingHmm& b = *loaded.model(ObjectClass::kPedestrian);
  EXPECT_EQ(b.learnt(), 25u);
  EXPECT_EQ(toRecord(a).SerializeAsString(), toRecord(b).SerializeAsString());
  const auto ma = a.model(), mb = b.model();
  EXPECT_EQ(ma->prob, mb->prob);
  EXPECT_EQ(ma->next_hop, mb->next_hop);
  EXPECT_EQ(ma->flow, mb->flow);
  ASSERT_FALSE(a.counts().onward.empty());
  ASSERT_EQ(ma->paths.size(), mb->paths.size());
  std::size_t points = 0;
  for (std::uint32_t g = 0; g < ma->goals(); ++g) {
    for (std::uint32_t i = 0; i < ma->states(); ++i) {
      const auto pa = ma->onwardPath(g, i), pb = mb->onwardPath(g, i);
      ASSERT_EQ(pa.size(), pb.size());
      for (std::size_t k = 0; k < pa.size(); ++k) EXPECT_EQ(pa[k], pb[k]);
      EXPECT_EQ(ma->onwardPathGoesOn(g, i), mb->onwardPathGoesOn(g, i));
      points += pa.size();
    }
  }
  EXPECT_GT(points, 0u) << "the onward paths were saved and loaded";
  ASSERT_EQ(a.counts().journeys.size(), 2u);
  ASSERT_EQ(ma->journeys.size(), mb->journeys.size());
  std::size_t journeys = 0;
  for (std::size_t k = 0; k < ma->journeys.size(); ++k) {
    ASSERT_EQ(ma->journeys[k] == nullptr, mb->journeys[k] == nullptr) << k;
    if (!ma->journeys[k]) continue;
    ++journeys;
    EXPECT_EQ(ma->journeys[k]->first, mb->journeys[k]->first);
    EXPECT_EQ(ma->journeys[k]->to, mb->journeys[k]->to);
    EXPECT_EQ(ma->journeys[k]->count, mb->journeys[k]->count);
    EXPECT_EQ(ma->journeys[k]->paths->points, mb->journeys[k]->paths->points);
    EXPECT_FALSE(ma->journeys[k]->paths->points.empty());
  }
  EXPECT_EQ(journeys, 2u) << "both journeys were saved and loaded";
  EXPECT_EQ(loaded.model(ObjectClass::kCar)->learnt(), 0u);
}

TEST(MotionPatterns, ABadFileIsRefusedWithItsReasonAndChangesNothing) {
  MotionPatterns motion;
  for (std::uint32_t k = 0; k < 3; ++k) motion.learn(k % 2 == 0 ? turningWalk(k, 0.0) : walkedBack(turningWalk(k, 0.0)));
  const auto garbage = tempFile("garbage.pb");
  std::ofstream(garbage) << "this is not a protobuf message \xff\xff\xff";
  auto r = motion.load(garbage);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("garbage.pb"), std::string::npos) << r.error();
  EXPECT_EQ(motion.model(ObjectClass::kPedestrian)->learnt(), 3u);
  EXPECT_FALSE(motion.load(tempFile("missing.pb")));

  // Well-formed protobuf, wrong content: each is named.
  proto::MotionPatternsRecord record;
  record.set_version(1);
  *record.mutable_pedestrians() = toRecord(*motion.model(ObjectClass::kPedestrian));
  const auto write = [&](const proto::MotionPatternsRecord& rec, const std::string& name) {
    const auto f = tempFile(name);
    std::ofstream(f, std::ios::binary) << rec.SerializeAsString();
    return f;
  };
  auto nan = record;
  nan.mutable_pedestrians()->mutable_states()->mutable_nodes(0)->set_x(std::nan(""));
  r = motion.load(write(nan, "nan.pb"));
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("not finite"), std::string::npos) << r.error();
  auto dangling = record;
  auto* t = dangling.mutable_pedestrians()->add_transitions();
  t->set_goal(1);
  t->set_from(100000);
  t->set_to(1);
  t->set_count(1.0);
  r = motion.load(write(dangling, "dangling.pb"));
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("does not exist"), std::string::npos) << r.error();
  auto ragged = record;
  ASSERT_GT(ragged.pedestrians().onward_size(), 0);
  ragged.mutable_pedestrians()->mutable_onward(0)->add_sum_x(1.0);
  r = motion.load(write(ragged, "ragged.pb"));
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("must be as many"), std::string::npos) << r.error();
  auto overcounted = record;
  auto* o = overcounted.mutable_pedestrians()->mutable_onward(0);
  o->set_reached(0, o->visits() + 1.0);
  r = motion.load(write(overcounted, "overcounted.pb"));
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("above its visits"), std::string::npos) << r.error();
  auto nowhere = record;
  bool from_somewhere = false;
  for (auto& e : *nowhere.mutable_pedestrians()->mutable_ended()) {
    if (e.origin() != 0) {
      e.set_origin(e.goal());
      from_somewhere = true;
    }
  }
  ASSERT_TRUE(from_somewhere);
  r = motion.load(write(nowhere, "nowhere.pb"));
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("no other goal"), std::string::npos) << r.error();
  auto negative = record;
  negative.mutable_pedestrians()->mutable_ended(0)->set_ended(-1.0);
  EXPECT_FALSE(motion.load(write(negative, "negative.pb")));
  auto future = record;
  future.set_version(2);
  r = motion.load(write(future, "future.pb"));
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("version 2"), std::string::npos) << r.error();
  EXPECT_EQ(motion.model(ObjectClass::kPedestrian)->learnt(), 3u) << "nothing was half loaded";
  ASSERT_TRUE(motion.load(write(record, "good.pb")));
}

}  // namespace
}  // namespace avp::parking
