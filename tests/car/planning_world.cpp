#include "planning_world.hpp"

#include <cmath>

namespace avp::car::test {

std::vector<Polygon> PlanningWorld::polygons() const {
  std::vector<Polygon> out;
  for (const OrientedBox& b : boxes) out.push_back(b.toPolygon());
  return out;
}

FutureModel PlanningWorld::future(const VehicleParams& car, double margin, double horizon) const {
  FutureModel model(StaticObstacleField(bounds, polygons()), carCover(car, margin));
  std::vector<PredictedObstacle> moving;
  for (const Walker& w : walkers) {
    PredictedObstacle p{w.id, DiscCover::ofDisc(w.radius), {}, 0.0, 0.0, 0.0};
    for (double t = 0.0; t <= horizon + 1e-9; t += 0.5) p.path.push_back({t, Pose2(w.at(t).x(), w.at(t).y(), 0.0)});
    moving.push_back(std::move(p));
  }
  model.setMovingObstacles(std::move(moving));
  return model;
}

int PlanningWorld::collisions(const Trajectory& trajectory, const VehicleModel& model, double until) const {
  sim::Scene scene;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    scene.statics.push_back({"box-" + std::to_string(i), sim::ShapeKind::kObstacle, boxes[i].toPolygon()});
  }
  // The bounds as four thick walls.
  const Vec2 lo = bounds.min(), hi = bounds.max(), c = bounds.center(), size = bounds.sizes();
  const double t = 5.0;
  scene.statics.push_back({"wall-s", sim::ShapeKind::kWall, OrientedBox(Pose2(c.x(), lo.y() - t / 2, 0), size.x() + 2 * t, t).toPolygon()});
  scene.statics.push_back({"wall-n", sim::ShapeKind::kWall, OrientedBox(Pose2(c.x(), hi.y() + t / 2, 0), size.x() + 2 * t, t).toPolygon()});
  scene.statics.push_back({"wall-w", sim::ShapeKind::kWall, OrientedBox(Pose2(lo.x() - t / 2, c.y(), 0), t, size.y() + 2 * t).toPolygon()});
  scene.statics.push_back({"wall-e", sim::ShapeKind::kWall, OrientedBox(Pose2(hi.x() + t / 2, c.y(), 0), t, size.y() + 2 * t).toPolygon()});
  sim::CollisionMonitor monitor;
  const VehicleParams& p = model.params();
  constexpr double kStep = 0.001;
  VehicleState s = trajectory.front().state;
  double now = trajectory.front().t;
  std::size_t k = 0;
  while (now <= until + 1e-9) {
    while (k + 1 < trajectory.size() && trajectory[k + 1].t <= now + 1e-12) {
      ++k;
      s = trajectory[k].state;  // re-anchored at each sample: the samples are the plan
    }
    scene.clearDynamic();
    scene.boxes.push_back({"ego", sim::ShapeKind::kAvpCar, p.footprint(s.pose()),
                           Vec2(s.speed * std::cos(s.heading), s.speed * std::sin(s.heading))});
    for (const Walker& w : walkers) scene.circles.push_back({w.id, w.at(now), w.radius, w.velocity});
    monitor.check(static_cast<TimeNs>(std::llround(now * 1e9)), scene);
    // To the next millisecond, or to the next sample if it comes first.
    const bool last = k + 1 >= trajectory.size();
    const double next_sample = last ? until + 1.0 : trajectory[k + 1].t;
    const double h = std::min(kStep, next_sample - now);
    const VehicleControl u = last ? VehicleControl{} : trajectory[k].control;
    if (!last || s.speed != 0.0) s = model.propagate(s, u, h, h);
    now += h;
  }
  return static_cast<int>(monitor.collisions().size());
}

PlanningWorld PlanningWorld::random(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PlanningWorld w;
  w.bounds = Eigen::AlignedBox2d(Vec2(0, 0), Vec2(30, 20));
  const int boxes = 3 + static_cast<int>(u(rng) * 5);
  for (int i = 0; i < boxes; ++i) {
    w.boxes.emplace_back(Pose2(9 + 19 * u(rng), 2 + 16 * u(rng), 3.14 * u(rng)), 1 + 4 * u(rng), 0.5 + 2.5 * u(rng));
  }
  const int walkers = 1 + static_cast<int>(u(rng) * 4);
  for (int i = 0; i < walkers; ++i) {
    const Vec2 from(5 + 25 * u(rng), 20 * u(rng));
    const double heading = 6.283 * u(rng), speed = 0.5 + 1.3 * u(rng);
    w.walkers.push_back({"walker-" + std::to_string(i), from, speed * Vec2(std::cos(heading), std::sin(heading))});
  }
  return w;
}

}  // namespace avp::car::test
