// The car's side of the protocol: requests and retries, refusals,
// replacements, commands whenever they were published, unsafe stops.
#include <gtest/gtest.h>

#include "avp/car/mission.hpp"

namespace avp::car {
namespace {

TimeNs s(double seconds) { return fromSeconds(seconds); }

Assignment place(std::uint64_t request_id, const std::string& place_id, std::uint32_t revision = 1) {
  Assignment a;
  a.car_id = "car-1";
  a.request_id = request_id;
  a.revision = revision;
  a.kind = AssignmentKind::kPlace;
  a.place_id = place_id;
  a.itinerary = {{Pose2(0, 0, 0), 2.0}, {Pose2(10, 0, 0), 2.0}};
  return a;
}

Assignment refusal(std::uint64_t request_id, RefusalReason reason) {
  Assignment a;
  a.car_id = "car-1";
  a.request_id = request_id;
  a.kind = AssignmentKind::kRefusal;
  a.refusal_reason = reason;
  a.refusal_text = "no";
  return a;
}

CarCommand command(double stamp, std::uint64_t id, CommandKind kind, const std::string& car = "car-1") {
  return {s(stamp), car, id, kind, kind == CommandKind::kStop ? "operator" : ""};
}

TEST(Mission, RequestsAreRetriedWithTheSameIdUntilAnswered) {
  MissionController m("car-1", VehicleParams{});
  EXPECT_FALSE(m.pendingRequest(s(0)));  // not ready: nothing
  m.ready(s(1.0));
  EXPECT_EQ(m.state(), MissionState::kRequesting);
  auto first = m.pendingRequest(s(1.0));
  ASSERT_TRUE(first);
  EXPECT_EQ(first->request_id, 1u);
  EXPECT_EQ(first->kind, RequestKind::kPark);
  EXPECT_FALSE(m.pendingRequest(s(1.5)));
  auto retry = m.pendingRequest(s(2.0));
  ASSERT_TRUE(retry);
  EXPECT_EQ(retry->request_id, 1u);
  EXPECT_TRUE(m.onAssignment(place(1, "A01"), s(2.1)));
  EXPECT_EQ(m.state(), MissionState::kAssigned);
  EXPECT_EQ(m.drive(), Drive::kToPlace);
  EXPECT_EQ(m.placeId(), "A01");
  EXPECT_FALSE(m.pendingRequest(s(10.0)));
  EXPECT_EQ(m.requestsSent(), 2u);
  // Another car's assignment changes nothing.
  Assignment other = place(1, "B01");
  other.car_id = "car-2";
  EXPECT_FALSE(m.onAssignment(other, s(3)));
  EXPECT_EQ(m.placeId(), "A01");
}

TEST(Mission, AFullCarParkIsAskedAgainLaterAnUnsuitableCarFails) {
  MissionController m("car-1", VehicleParams{});
  m.ready(s(0));
  ASSERT_TRUE(m.pendingRequest(s(0)));
  m.onAssignment(refusal(1, RefusalReason::kFull), s(0.5));
  EXPECT_EQ(m.state(), MissionState::kRequesting);
  EXPECT_FALSE(m.pendingRequest(s(5)));
  auto again = m.pendingRequest(s(10.6));
  ASSERT_TRUE(again);
  EXPECT_EQ(again->request_id, 2u);
  // A stale refusal (of request 1) does not answer request 2.
  m.onAssignment(refusal(1, RefusalReason::kVehicleUnsuitable), s(10.7));
  EXPECT_EQ(m.state(), MissionState::kRequesting);
  m.onAssignment(refusal(2, RefusalReason::kVehicleUnsuitable), s(10.8));
  EXPECT_EQ(m.state(), MissionState::kFailed);
  EXPECT_EQ(m.drive(), Drive::kHold);
  EXPECT_EQ(m.refusals(), 2u);
}

TEST(Mission, ANewAssignmentWhileDrivingReplacesTheOld) {
  MissionController m("car-1", VehicleParams{});
  m.ready(s(0));
  (void)m.pendingRequest(s(0));
  EXPECT_TRUE(m.onAssignment(place(1, "A01"), s(0.1)));
  m.moving();
  EXPECT_EQ(m.state(), MissionState::kDriving);
  EXPECT_FALSE(m.onAssignment(place(1, "A01"), s(0.2)));  // republished: the same
  Assignment moved = place(1, "A07", 2);
  moved.itinerary.push_back({Pose2(20, 0, 0), 2.0});
  EXPECT_TRUE(m.onAssignment(moved, s(3)));
  EXPECT_EQ(m.placeId(), "A07");
  EXPECT_EQ(m.itinerary().size(), 3u);
  EXPECT_EQ(m.replacements(), 1u);
  EXPECT_EQ(m.drive(), Drive::kToPlace);
}

TEST(Mission, AStopPublishedBeforeTheCarJoinedHoldsItAndRunResumes) {
  MissionController m("car-1", VehicleParams{});
  m.onCommand(command(0.5, 7, CommandKind::kStop, std::string(kAllCars)));  // durable, seen on joining
  m.ready(s(1));
  (void)m.pendingRequest(s(1));
  m.onAssignment(place(1, "A01"), s(1.1));
  EXPECT_EQ(m.state(), MissionState::kStopped);
  EXPECT_EQ(m.reason(), "operator");
  EXPECT_EQ(m.drive(), Drive::kHold);
  m.onCommand(command(0.2, 3, CommandKind::kRun));  // older than the stop: ignored
  EXPECT_EQ(m.drive(), Drive::kHold);
  m.onCommand(command(5.0, 8, CommandKind::kRun));
  EXPECT_EQ(m.drive(), Drive::kToPlace);
  EXPECT_EQ(m.state(), MissionState::kAssigned);
  m.onCommand(command(6.0, 9, CommandKind::kStop));  // this car only
  EXPECT_EQ(m.state(), MissionState::kStopped);
  m.onCommand(command(6.0, 9, CommandKind::kStop, "car-2"));
  m.onCommand(command(7.0, 10, CommandKind::kRun, "car-2"));  // not ours
  EXPECT_EQ(m.state(), MissionState::kStopped);
}

TEST(Mission, UnsafeConditionsStopTheCarUntilTheyClear) {
  MissionController m("car-1", VehicleParams{});
  m.ready(s(0));
  (void)m.pendingRequest(s(0));
  m.onAssignment(place(1, "A01"), s(0.1));
  m.moving();
  m.setUnsafe("laser lost", true);
  EXPECT_EQ(m.state(), MissionState::kStopped);
  EXPECT_EQ(m.reason(), "laser lost");
  EXPECT_EQ(m.drive(), Drive::kHold);
  m.setUnsafe("laser lost", false);
  EXPECT_EQ(m.state(), MissionState::kDriving);
}

TEST(Mission, ParkedThenRetrievedToThePickupZone) {
  MissionController m("car-1", VehicleParams{});
  m.ready(s(0));
  (void)m.pendingRequest(s(0));
  m.onAssignment(place(1, "A01"), s(0.1));
  m.moving();
  m.manoeuvring();
  EXPECT_EQ(m.state(), MissionState::kManoeuvring);
  m.parked();
  EXPECT_EQ(m.state(), MissionState::kParked);
  EXPECT_EQ(m.drive(), Drive::kHold);
  // Summoned: the command first; the itinerary does not come, so the car asks.
  m.onCommand(command(40.0, 11, CommandKind::kRetrieve));
  EXPECT_FALSE(m.pendingRequest(s(41.0)));
  auto ask = m.pendingRequest(s(42.0));
  ASSERT_TRUE(ask);
  EXPECT_EQ(ask->kind, RequestKind::kRetrieve);
  EXPECT_EQ(ask->request_id, 2u);
  Assignment back;
  back.car_id = "car-1";
  back.request_id = 2;
  back.revision = 2;
  back.kind = AssignmentKind::kRetrieval;
  back.place_id = "A01";
  back.itinerary = {{Pose2(5, 0, M_PI), 2.0}, {Pose2(0, 0, M_PI), 2.0}};
  EXPECT_TRUE(m.onAssignment(back, s(42.1)));
  EXPECT_EQ(m.drive(), Drive::kToPickup);
  EXPECT_EQ(m.state(), MissionState::kDriving);
  EXPECT_FALSE(m.pendingRequest(s(50.0)));
  EXPECT_FALSE(m.onAssignment(back, s(43)));  // again: the same
  m.atPickup();
  EXPECT_EQ(m.state(), MissionState::kAtPickup);
  EXPECT_EQ(m.drive(), Drive::kHold);
}

TEST(Mission, ARetrievalThatArrivesBeforeTheCarParkedWaitsForIt) {
  MissionController m("car-1", VehicleParams{});
  m.ready(s(0));
  (void)m.pendingRequest(s(0));
  m.onAssignment(place(1, "A01"), s(0.1));
  m.moving();
  Assignment back = place(1, "A01", 2);
  back.kind = AssignmentKind::kRetrieval;
  EXPECT_FALSE(m.onAssignment(back, s(5)));
  EXPECT_EQ(m.drive(), Drive::kToPlace);
  m.parked();
  EXPECT_EQ(m.drive(), Drive::kToPickup);
}

}  // namespace
}  // namespace avp::car
