// The IDL <-> domain conversion layer, without a network.
#include <cmath>

#include <gtest/gtest.h>

#include "avp/dds/conversion.hpp"
#include "avp/premises/premises_loader.hpp"

namespace avp::dds {
namespace {

const Premises& defaultMap() {
  static const Premises premises = *loadPremisesFile(std::string(AVP_MAPS_DIR) + "/default.textproto");
  return premises;
}

CarStatus sampleStatus() {
  CarStatus s;
  s.stamp = 123456789;
  s.car_id = "car-7";
  s.state = {s.stamp, {20.0, 8.5, 0.3, 1.2, -0.05}};
  s.covariance << 0.04, 0.01, 0.0, 0.01, 0.05, 0.0, 0.0, 0.0, 0.002;
  s.mission = MissionState::kDriving;
  s.place_id = "B07";
  s.trajectory = {{s.stamp + 100'000'000, {20.1, 8.5, 0.3, 1.2, -0.05}}};
  return s;
}

TEST(Conversion, CarStatusRoundTrip) {
  const CarStatus s = sampleStatus();
  const auto back = fromIdl(toIdl(s));
  ASSERT_TRUE(back.has_value()) << back.error().describe();
  EXPECT_EQ(back->car_id, s.car_id);
  EXPECT_EQ(back->stamp, s.stamp);
  EXPECT_DOUBLE_EQ(back->state.state.heading, 0.3);
  EXPECT_TRUE(back->covariance.isApprox(s.covariance));
  EXPECT_EQ(back->covariance(0, 1), 0.01);
  EXPECT_EQ(back->mission, MissionState::kDriving);
  ASSERT_EQ(back->trajectory.size(), 1u);
  EXPECT_EQ(back->trajectory[0].stamp, s.stamp + 100'000'000);
  EXPECT_EQ(toIdl(s).header().protocol_version(), avp_msg::AVP_PROTOCOL_VERSION);
}

TEST(Conversion, AssignmentAndRequestRoundTrip) {
  Assignment a;
  a.car_id = "car-1";
  a.request_id = 42;
  a.revision = 2;
  a.kind = AssignmentKind::kPlace;
  a.place_id = "C03";
  a.itinerary = {{Pose2(3.5, 8.55, 0.0), 1.5}, {Pose2(10.5, 8.55, 0.0), 2.0}};
  const auto back = fromIdl(toIdl(a), {&defaultMap()});
  ASSERT_TRUE(back.has_value()) << back.error().describe();
  EXPECT_EQ(back->revision, 2u);
  ASSERT_EQ(back->itinerary.size(), 2u);
  EXPECT_DOUBLE_EQ(back->itinerary[1].pose.x(), 10.5);

  ParkingRequest r{5, "car-1", 77, RequestKind::kRetrieve, VehicleParams{}};
  const auto request = fromIdl(toIdl(r));
  ASSERT_TRUE(request.has_value()) << request.error().describe();
  EXPECT_EQ(request->request_id, 77u);
  EXPECT_EQ(request->kind, RequestKind::kRetrieve);
  EXPECT_DOUBLE_EQ(request->vehicle.wheelbase, VehicleParams{}.wheelbase);
}

TEST(Conversion, PremisesRoundTripKeepsTheModel) {
  const Premises& map = defaultMap();
  const auto back = fromIdl(toIdl(map, 1));
  ASSERT_TRUE(back.has_value()) << back.error().describe();
  EXPECT_EQ(back->id, map.id);
  ASSERT_EQ(back->places.size(), map.places.size());
  EXPECT_EQ(back->places[17].id, map.places[17].id);
  EXPECT_DOUBLE_EQ(back->places[17].pose.heading(), map.places[17].pose.heading());
  EXPECT_EQ(back->lane_graph.edges().size(), map.lane_graph.edges().size());
  EXPECT_EQ(back->lane_graph.turnRestrictions().size(), map.lane_graph.turnRestrictions().size());
  EXPECT_EQ(back->obstacles.size(), map.obstacles.size());
  EXPECT_TRUE(back->obstacles[0].box.has_value());
  EXPECT_EQ(back->walls.size(), map.walls.size());
  EXPECT_EQ(back->walkable.size(), map.walkable.size());
  EXPECT_EQ(back->crossings.size(), map.crossings.size());
  EXPECT_EQ(back->sensors.size(), map.sensors.size());
  EXPECT_EQ(back->pick_up.lane_node, map.pick_up.lane_node);
  // The graph still answers the same questions.
  const auto& g = back->lane_graph;
  const auto reach = g.reachableFrom(*g.nodeIndex(back->drop_off.lane_node));
  EXPECT_EQ(reach, map.lane_graph.reachableFrom(*map.lane_graph.nodeIndex(map.drop_off.lane_node)));
}

struct Case {
  const char* name;
  RejectReason reason;
  const char* phrase;
};

Rejection rejectionOf(const avp_msg::CarStatus& m, const ValidationContext& context = {}) {
  const auto r = fromIdl(m, context);
  EXPECT_FALSE(r.has_value());
  return r.has_value() ? Rejection{RejectReason::kInvalidValue, "accepted"} : r.error();
}

TEST(Conversion, RejectsMalformedCarStatusWithItsReason) {
  const avp_msg::CarStatus good = toIdl(sampleStatus());
  {
    auto m = good;
    m.state().y(std::numeric_limits<double>::infinity());
    const Rejection r = rejectionOf(m);
    EXPECT_EQ(r.reason, RejectReason::kNonFinite);
    EXPECT_NE(r.detail.find("CarStatus.state.y is inf"), std::string::npos) << r.detail;
  }
  {
    auto m = good;
    m.trajectory().resize(avp_msg::MAX_TRAJECTORY_STATES + 1);
    const Rejection r = rejectionOf(m);
    EXPECT_EQ(r.reason, RejectReason::kOversized);
    EXPECT_NE(r.detail.find("trajectory has 513 elements, at most 512"), std::string::npos) << r.detail;
  }
  {
    auto m = good;
    m.header().protocol_version(7);
    EXPECT_EQ(rejectionOf(m).reason, RejectReason::kUnknownVersion);
  }
  {
    auto m = good;
    m.mission(static_cast<avp_msg::MissionState>(9));
    const Rejection r = rejectionOf(m);
    EXPECT_EQ(r.reason, RejectReason::kUnknownEnum);
    EXPECT_NE(r.detail.find("mission is 9"), std::string::npos) << r.detail;
  }
  {
    auto m = good;
    m.car_id("");
    EXPECT_EQ(rejectionOf(m).reason, RejectReason::kMissingId);
  }
  {
    auto m = good;
    m.car_id(std::string(avp_msg::MAX_ID_LENGTH + 1, 'x'));
    EXPECT_EQ(rejectionOf(m).reason, RejectReason::kOversized);
  }
  {
    auto m = good;
    m.covariance()[4] = -1.0;
    EXPECT_EQ(rejectionOf(m).reason, RejectReason::kInvalidValue);
  }
  {
    auto m = good;
    m.trajectory()[0].speed(std::nan(""));
    const Rejection r = rejectionOf(m);
    EXPECT_NE(r.detail.find("trajectory[0].speed"), std::string::npos) << r.detail;
  }
}

TEST(Conversion, WithPremisesRejectsOutOfMapAndUnknownPlaces) {
  const ValidationContext context{&defaultMap()};
  const avp_msg::CarStatus good = toIdl(sampleStatus());
  ASSERT_TRUE(fromIdl(good, context).has_value());
  {
    auto m = good;
    m.state().x(500.0);
    const Rejection r = rejectionOf(m, context);
    EXPECT_EQ(r.reason, RejectReason::kOutOfMap);
    EXPECT_NE(r.detail.find("outside the premises"), std::string::npos);
  }
  {
    auto m = good;
    m.place_id("Z99");
    const Rejection r = rejectionOf(m, context);
    EXPECT_EQ(r.reason, RejectReason::kUnknownId);
    EXPECT_NE(r.detail.find("'Z99'"), std::string::npos);
  }
  // Without premises the same message is only checked for itself.
  auto far = good;
  far.state().x(500.0);
  EXPECT_TRUE(fromIdl(far).has_value());
}

TEST(Conversion, RejectsOtherMessagesToo) {
  // One check per message type, on the field most likely to go wrong.
  PlaceStatus held{1, "A01", PlaceState::kOccupied, ""};
  EXPECT_EQ(fromIdl(toIdl(held)).error().reason, RejectReason::kMissingId);

  ParkingRequest r{1, "car-1", 1, RequestKind::kPark, VehicleParams{}};
  r.vehicle.width = -2.0;
  EXPECT_EQ(fromIdl(toIdl(r)).error().reason, RejectReason::kInvalidValue);
  r.vehicle = VehicleParams{};
  r.vehicle.wheelbase = 9.0;  // longer than the car
  EXPECT_EQ(fromIdl(toIdl(r)).error().reason, RejectReason::kInvalidValue);

  Assignment a;
  a.car_id = "car-1";
  a.place_id = "A01";
  a.revision = 0;
  EXPECT_EQ(fromIdl(toIdl(a)).error().reason, RejectReason::kInvalidValue);

  MovingObjects objects;
  MovingObject o;
  o.goals = {{"lift", 1.5}};
  objects.objects.push_back(o);
  EXPECT_EQ(fromIdl(toIdl(objects)).error().reason, RejectReason::kInvalidValue);

  OperatorRequest summon{1, "desk", 1, OperatorAction::kSummon, "", "", ""};
  EXPECT_EQ(fromIdl(toIdl(summon)).error().reason, RejectReason::kMissingId);

  LaserScan scan{1, "car-1", 3, Pose2(), -1.5f, 0.01f, 30.0f, {1.0f, 2.0f, std::numeric_limits<float>::infinity()}};
  EXPECT_TRUE(fromIdl(toIdl(scan)).has_value()) << "inf is 'nothing seen'";
  scan.ranges[1] = std::nanf("");
  EXPECT_EQ(fromIdl(toIdl(scan)).error().reason, RejectReason::kNonFinite);

  Detections detections{1, "cam-1", 3, 1, {Detection{}}};
  auto idl = toIdl(detections);
  idl.detections()[0].object_class(17);
  EXPECT_EQ(fromIdl(idl).error().reason, RejectReason::kUnknownEnum);

  ClockTick tick{1, 1, 0, 0};
  EXPECT_EQ(fromIdl(toIdl(tick)).error().reason, RejectReason::kInvalidValue);

  auto premises = toIdl(defaultMap(), 1);
  premises.lane_edges()[3].to_node(100000);
  EXPECT_EQ(fromIdl(premises).error().reason, RejectReason::kUnknownId);
  premises = toIdl(defaultMap(), 1);
  premises.places()[0].pose().x(-30.0);
  EXPECT_EQ(fromIdl(premises).error().reason, RejectReason::kOutOfMap);
}

TEST(RejectionCounters, CountPerReason) {
  RejectionCounters counters;
  counters.count(RejectReason::kNonFinite);
  counters.count(RejectReason::kNonFinite);
  counters.count(RejectReason::kOutOfMap);
  EXPECT_EQ(counters.get(RejectReason::kNonFinite), 2u);
  EXPECT_EQ(counters.get(RejectReason::kOutOfMap), 1u);
  EXPECT_EQ(counters.get(RejectReason::kOversized), 0u);
  EXPECT_EQ(counters.total(), 3u);
  EXPECT_EQ(toString(RejectReason::kUnknownVersion), "unknown_version");
}

}  // namespace
}  // namespace avp::dds
