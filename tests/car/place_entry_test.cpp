// Where a car goes into a place (place_manoeuvres.hpp), against what stands
// in the default car park.
#include <cmath>

#include <gtest/gtest.h>

#include "avp/car/future_model.hpp"
#include "avp/car/place_manoeuvres.hpp"
#include "avp/premises/premises_loader.hpp"
#include "avp/sim/world.hpp"

namespace avp::car {
namespace {

// What stands in the default car park with cars parked in `parked`: the
// map's solids and those cars, as the car agent's model holds them.
struct Standing {
  Premises premises = *loadPremisesFile(AVP_DEFAULT_MAP);
  VehicleParams params;
  std::unique_ptr<FutureModel> future;

  explicit Standing(std::vector<std::string> parked) {
    sim::WorldConfig c;
    c.pedestrians.count = 0;
    c.occupied_places = 0;
    c.infrastructure_sensors = false;
    sim::Scenario s;
    s.parked_places = std::move(parked);
    const sim::World world(premises, c, s);
    std::vector<Polygon> statics;
    for (const sim::StaticShape& shape : world.scene().statics) statics.push_back(shape.polygon);
    future = std::make_unique<FutureModel>(StaticObstacleField(premises.bounds, statics, 0.025),
                                           carCover(params, 0.04));
  }
  ClearanceAt clearance() const {
    return [this](const Pose2& p) { return future->staticClearance(p); };
  }
  double roomAlong(const std::vector<Pose2>& path) const {
    double least = 1e9;
    for (const Pose2& p : path) least = std::min(least, future->staticClearance(p));
    return least;
  }
};

constexpr double kMinRoom = 0.04;

// A01 by the entrance, with A02 beside it and B01 across the 6.5 m aisle
// taken: every forward swing at the least turn sweeps the car's cover over
// A02's car or B01's (the quarter circle it would fall back on too), so the
// car backs in from past the place, and ends facing the aisle inside it.
TEST(PlaceEntry, BacksIntoAPlaceNoForwardSwingReachesWithRoom) {
  const Standing standing({"A02", "B01"});
  const Place& place = *standing.premises.findPlace("A01");
  const PlaceEntry entry = planPlaceEntry(place, 0.0, standing.params, standing.clearance(), kMinRoom);
  ASSERT_TRUE(entry.reverse_in);
  EXPECT_NEAR(normalizeAngle(entry.final_goal.pose.heading() - (place.pose.heading() + M_PI)), 0.0, 1e-9);
  // The car's middle at the stop is inside the place.
  const Vec2 middle = entry.final_goal.pose.transformPoint({standing.params.centreAhead(), 0.0});
  EXPECT_TRUE(place.footprint().contains(middle));
  EXPECT_GT(standing.roomAlong(entry.manoeuvre.path), kMinRoom);
  // The stop leaves the laser's points of the wall behind the place room to scatter.
  EXPECT_GT(standing.future->staticClearance(entry.final_goal.pose), 0.15);
  EXPECT_NEAR(entry.room, standing.roomAlong(entry.manoeuvre.path), 1e-9);
  // It starts past the place along the aisle (x grows along it here).
  EXPECT_GT(entry.manoeuvre.start.x(), place.pose.x() + 2.0);
  // Not vacuous: the forward fallback, a quarter circle, would hit.
  const double radius = 1.25 * standing.params.minTurningRadius();
  const Pose2 forward_stop = standing.params.rearAxleFor(place.pose) * Pose2(-0.35, 0.0, 0.0);
  EXPECT_LT(standing.roomAlong(forwardIntoPlace(forward_stop, 0.0, radius, 6.0).path), 0.0);
}

// With the aisle's far side free the same place is entered forward, as before.
TEST(PlaceEntry, GoesForwardIntoAPlaceWhereTheSwingHasRoom) {
  const Standing standing({"A02"});
  const Place& place = *standing.premises.findPlace("A01");
  const PlaceEntry entry = planPlaceEntry(place, 0.0, standing.params, standing.clearance(), kMinRoom);
  EXPECT_FALSE(entry.reverse_in);
  EXPECT_NEAR(normalizeAngle(entry.final_goal.pose.heading() - place.pose.heading()), 0.0, 1e-9);
  EXPECT_GT(standing.roomAlong(entry.manoeuvre.path), kMinRoom);
}

}  // namespace
}  // namespace avp::car
