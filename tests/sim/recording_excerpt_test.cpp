#include <gtest/gtest.h>

#include "recording_excerpt.hpp"

namespace avp::sim {
namespace {

proto::RecordFrame truthAt(double t, std::vector<std::tuple<std::string, double, double>> objects) {
  proto::RecordFrame f;
  f.set_sim_time_ns(static_cast<std::int64_t>(t * 1e9));
  auto* g = f.mutable_ground_truth();
  for (const auto& [id, x, y] : objects) {
    auto* o = g->add_object();
    o->set_id(id);
    o->set_x(x);
    o->set_y(y);
  }
  return f;
}

// car-1 drives east 1 m per second from (0, 0) until 4 s; ped-1 stands at
// (3, 4), ped-2 at (20, 0); a camera sees ped-1 at 2.5 s and something at
// (30, 4); car-1 hits ped-1 at 3 s (recorded after the 4 s ground truth).
std::vector<proto::RecordFrame> recording() {
  std::vector<proto::RecordFrame> frames;
  for (int k = 0; k <= 4; ++k) frames.push_back(truthAt(k, {{"car-1", k, 0.0}, {"ped-1", 3.0, 4.0}, {"ped-2", 20.0, 0.0}}));
  proto::RecordFrame seen;
  seen.set_sim_time_ns(2'500'000'000);
  seen.mutable_detections()->set_sensor_id("cam-1");
  for (const double x : {3.1, 30.0}) {
    auto* d = seen.mutable_detections()->add_detection();
    d->set_x(x);
    d->set_y(4.0);
  }
  frames.insert(frames.begin() + 3, seen);
  proto::RecordFrame hit;
  hit.set_sim_time_ns(3'000'000'000);
  hit.mutable_collision()->set_car_id("car-1");
  hit.mutable_collision()->set_other_id("ped-1");
  hit.mutable_collision()->set_x(3.0);
  hit.mutable_collision()->set_y(3.5);
  hit.mutable_collision()->set_relative_speed(0.5);
  frames.push_back(hit);
  frames.push_back(truthAt(5, {{"ped-1", 3.0, 4.0}}));  // car-1 no longer recorded
  return frames;
}

TEST(RecordingExcerpt, PrintsWhatWasNearTheCarInTheWindow) {
  ExcerptFilter filter;
  filter.near_id = "car-1";
  filter.radius_m = 5.0;
  filter.from_s = 1.0;
  filter.to_s = 3.0;
  // ped-1 is 5 m from car-1 at t = 0 (outside the window), 4.2 m at 1 s, 4 m
  // at 3 s; ped-2 always farther than 5 m; the detection at (3.1, 4) is 4.3 m
  // from car-1's last position (2, 0), the one at (30, 4) is not near.
  const std::vector<std::string> expected{
      "1.00,truth,,car-1,0,1.000,0.000,0.000,0.000,0.000", "1.00,truth,,ped-1,0,3.000,4.000,0.000,0.000,0.000",
      "2.00,truth,,car-1,0,2.000,0.000,0.000,0.000,0.000", "2.00,truth,,ped-1,0,3.000,4.000,0.000,0.000,0.000",
      "2.50,detection,cam-1,,0,3.100,4.000,,,",            "3.00,truth,,car-1,0,3.000,0.000,0.000,0.000,0.000",
      "3.00,truth,,ped-1,0,3.000,4.000,0.000,0.000,0.000", "3.00,collision,car-1,ped-1,,3.000,3.500,,0.500,"};
  EXPECT_EQ(excerpt(recording(), filter), expected);
  filter.detections = false;
  EXPECT_EQ(excerpt(recording(), filter).size(), expected.size() - 1);
}

TEST(RecordingExcerpt, AroundAPointOrEverything) {
  ExcerptFilter filter;
  filter.near_point = Vec2(20, 0);
  filter.radius_m = 1.0;
  const auto rows = excerpt(recording(), filter);
  ASSERT_EQ(rows.size(), 5u);  // ped-2 in the five frames it was recorded
  for (const std::string& row : rows) EXPECT_NE(row.find(",ped-2,"), std::string::npos) << row;
  // No reference: every object, detection and collision (16 + 2 + 1).
  EXPECT_EQ(excerpt(recording(), {}).size(), 19u);
  // Around an object that is not in the recording: nothing.
  filter.near_point.reset();
  filter.near_id = "car-9";
  EXPECT_TRUE(excerpt(recording(), filter).empty());
}

}  // namespace
}  // namespace avp::sim
