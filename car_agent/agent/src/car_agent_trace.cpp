// The car agent's debug trace (--log-level debug): what a failed run's
// reader needs to know of each car every trace period and whenever it sets
// off from rest.
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "avp/car/car_agent.hpp"

namespace avp::car {

void CarAgent::trace(const VehicleState& ego, double t, bool setting_off) {
  const PmpDriver& driver = navigator_->driver();
  if (setting_off) {
    const VehicleState ahead = stateAt(driver.committed(), t + 1.0, model_);
    spdlog::debug("{}: sets off at t {:.2f}, {:.2f} m/s, following a path {}, committed {:.2f} m/s in 1 s at "
                  "({:.2f}, {:.2f})",
                  id_, t, ego.speed, driver.followingPath(), ahead.speed, ahead.x, ahead.y);
  }
  // What is nearest the car's middle, moving and standing.
  const Vec2 middle = params_.centreOf(ego.pose()).translation();
  std::string nearest = "-", near_ones;
  double nearest_d = std::numeric_limits<double>::infinity();
  for (const PredictedObstacle& m : future_->movingObstacles()) {
    const double d = (m.positionAt(t) - middle).norm();
    if (d < 6.0 + m.spreadAt(t)) near_ones += fmt::format(" {}@{:.1f}+-{:.1f}", m.id, d, m.spreadAt(t));
    if (d < nearest_d) {
      nearest_d = d;
      nearest = m.id;
    }
  }
  Vec2 nearest_point = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  double nearest_point_d = std::numeric_limits<double>::infinity();
  for (const Vec2& p : future_->occupiedPoints()) {
    if ((p - middle).norm() < nearest_point_d) {
      nearest_point_d = (p - middle).norm();
      nearest_point = p;
    }
  }
  const auto [closest, gap] = future_->closestMovingObstacle(ego.pose(), t);
  spdlog::debug("{}: nearest mover {} at {:.2f} m, nearest static point ({:.2f}, {:.2f}); movers within 6 m of it "
                "(+ spread):{}; the moving clearance's: {} at ({:.2f}, {:.2f}), {} path poses, gap {:.2f} m",
                id_, nearest, nearest_d, nearest_point.x(), nearest_point.y(), near_ones, closest ? closest->id : "-",
                closest ? closest->poseAt(t).x() : NAN, closest ? closest->poseAt(t).y() : NAN,
                closest ? closest->path.size() : std::size_t{0}, gap);
  const auto& st = driver.stats();
  spdlog::debug("{}: t {:.1f} at ({:.2f}, {:.2f}, {:.2f} rad, {:.2f} m/s) sigma {:.2f} m, phase {}, path {}, "
                "{:.1f} m to go, cycles {} replaced {} kept {} emergencies {} off track {} retries {}, {} static "
                "points, {} movers ({} remembered), clearance static {:.2f} m (slack {:.2f}, map {:.2f}) moving "
                "{:.2f} m, max ms: model {:.1f} cycle {:.1f}",
                id_, t, ego.x, ego.y, ego.heading, ego.speed, localisation_.positionSigma(),
                static_cast<int>(navigator_->phase()), driver.followingPath(), navigator_->remaining(), st.cycles,
                st.replaced, st.kept, st.emergencies, st.off_track, navigator_->retries(), static_points_,
                future_->movingObstacles().size(), blind_spot_.remembered(), future_->staticClearance(ego.pose()),
                future_->staticSlack(), future_->fieldSlack(), gap, model_ms_max_, cycle_ms_max_);
  traceEntry();
  if (const Navigator::Remedy& r = navigator_->lastRemedy(); r.t >= 0.0) {
    static constexpr const char* kStops[] = {"-", "the horizon", "something standing", "something moving", "a cusp"};
    spdlog::debug("{}: last remedy at t {:.1f}: {} ({:.1f} m), {}; {} of {} samples free, stopped by {}", id_, r.t,
                  r.what, r.check.length_m, r.check.committed ? "committed" : "refused", r.check.free, r.check.samples,
                  kStops[static_cast<int>(r.check.stopped_by)]);
  }
}

// The entry into the place the car holds, and the clearance at its stop and
// 0.5 m to either side: whether the stop itself is where the planner may not go.
void CarAgent::traceEntry() const {
  const auto& entry = navigator_->entry();
  if (!entry) return;
  const Pose2& g = entry->final_goal.pose;
  spdlog::debug("{}: into the place {}, from ({:.2f}, {:.2f}, {:.2f} rad), room {:.3f} m, radius {:.2f} m; "
                "clearance at the stop ({:.2f}, {:.2f}) {:.3f} m, 0.5 m left of it {:.3f}, right {:.3f}",
                id_, entry->reverse_in ? "tail first" : "forward", entry->manoeuvre.start.x(),
                entry->manoeuvre.start.y(), entry->manoeuvre.start.heading(), entry->room, entry->turning_radius, g.x(),
                g.y(), future_->staticClearanceWithSlack(g), future_->staticClearanceWithSlack(g * Pose2(0.0, 0.5, 0.0)),
                future_->staticClearanceWithSlack(g * Pose2(0.0, -0.5, 0.0)));
}

}  // namespace avp::car
