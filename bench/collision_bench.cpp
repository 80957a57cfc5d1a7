// collision_bench: the planner's static collision check of the car against
// the default car park (walls, pillars, 15 parked cars), two ways, at the same
// 1,024 poses along the aisles:
//   BM_DistanceFieldCover   StaticObstacleField + the car's disc cover (what the planner uses)
//   BM_FclBroadPhase        FCL: the car's box against a DynamicAABBTree of the static boxes
//   BM_CoverWithPoints      the cover, plus perception's occupied points (the parked
//                           cars' outlines every 0.125 m, as the WOG reports them) in
//                           PointBuckets, what the car agent does
//   BM_CoverWithPointsScan  the same points, every one visited per check (the
//                           baseline that PointBuckets replace)
// Counters: `collisions` (share of poses found in collision, so the two can
// be compared: the cover is conservative, it finds a few more).
//   build/bench/collision_bench --benchmark_format=json
#include <random>

#include <benchmark/benchmark.h>
#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/broadphase/default_broadphase_callbacks.h>
#include <fcl/geometry/shape/box.h>

#include "avp/car/future_model.hpp"
#include "avp/premises/premises_loader.hpp"
#include "avp/sim/world.hpp"

namespace {

struct Setup {
  avp::Premises premises;
  std::vector<avp::Polygon> statics;
  std::vector<avp::Pose2> poses;
  avp::VehicleParams car;
  Setup() {
    premises = *avp::loadPremisesFile(AVP_DEFAULT_MAP);
    avp::sim::WorldConfig wc;
    wc.pedestrians.count = 0;
    wc.infrastructure_sensors = false;
    const avp::sim::World world(premises, wc);
    for (const auto& s : world.scene().statics) statics.push_back(s.polygon);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> x(11.0, 54.0), y(5.0, 12.0), th(-3.14, 3.14);
    for (int i = 0; i < 1024; ++i) poses.emplace_back(x(rng), y(rng), th(rng));
  }
};

const Setup& setup() {
  static const Setup s;
  return s;
}

// `collides(pose)` at the 1,024 poses in turn; the share found in collision.
template <typename Collides>
void checkPoses(benchmark::State& state, Collides&& collides) {
  const Setup& s = setup();
  std::size_t i = 0;
  long hits = 0, checks = 0;
  for (auto _ : state) {
    const bool c = collides(s.poses[i++ & 1023]);
    benchmark::DoNotOptimize(c);
    hits += c;
    ++checks;
  }
  state.counters["collisions"] = static_cast<double>(hits) / static_cast<double>(checks);
}

void BM_DistanceFieldCover(benchmark::State& state) {
  const Setup& s = setup();
  const avp::car::FutureModel future(avp::car::StaticObstacleField(s.premises.bounds, s.statics),
                                     avp::car::carCover(s.car, 0.1));
  checkPoses(state, [&](const avp::Pose2& pose) { return future.collidesStatic(pose); });
}
BENCHMARK(BM_DistanceFieldCover);

// The parked cars' outlines, one point every 0.125 m.
std::vector<avp::Vec2> outlinePoints(const Setup& s) {
  std::vector<avp::Vec2> points;
  for (const avp::Polygon& p : s.statics) {
    const auto& v = p.vertices();
    for (std::size_t k = 0; k < v.size(); ++k) {
      const avp::Vec2 a = v[k], b = v[(k + 1) % v.size()];
      const int n = std::max(1, static_cast<int>((b - a).norm() / 0.125));
      for (int j = 0; j < n; ++j) points.push_back(a + (b - a) * (static_cast<double>(j) / n));
    }
  }
  return points;
}

void BM_CoverWithPoints(benchmark::State& state) {
  const Setup& s = setup();
  avp::car::FutureModel future(avp::car::StaticObstacleField(s.premises.bounds, {}),
                               avp::car::carCover(s.car, 0.1));
  const std::vector<avp::Vec2> points = outlinePoints(s);
  future.setOccupiedPoints(points, 0.09);
  checkPoses(state, [&](const avp::Pose2& pose) { return future.collidesStatic(pose); });
  state.counters["points"] = static_cast<double>(points.size());
}
BENCHMARK(BM_CoverWithPoints);

void BM_CoverWithPointsScan(benchmark::State& state) {
  const Setup& s = setup();
  const avp::car::FutureModel future(avp::car::StaticObstacleField(s.premises.bounds, {}),
                                     avp::car::carCover(s.car, 0.1));
  const avp::car::DiscCover& cover = future.car();
  const std::vector<avp::Vec2> points = outlinePoints(s);
  const double radius = 0.09;
  checkPoses(state, [&](const avp::Pose2& pose) {
    if (future.collidesStatic(pose)) return true;
    for (std::size_t d = 0; d < cover.centres.size(); ++d) {
      const avp::Vec2 centre = pose.transformPoint(cover.centres[d]);
      for (const avp::Vec2& p : points) {
        if ((p - centre).norm() <= cover.radii[d] + radius) return true;
      }
    }
    return false;
  });
  state.counters["points"] = static_cast<double>(points.size());
}
BENCHMARK(BM_CoverWithPointsScan);

// An oriented box around a polygon: its own box when it has four corners at
// right angles (walls, pillars, cars are boxes), else its bounding box.
fcl::Transform3d boxOf(const avp::Polygon& p, double& length, double& width) {
  const auto& v = p.vertices();
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  if (v.size() == 4) {
    const avp::Vec2 a = v[1] - v[0], b = v[2] - v[1];
    length = a.norm();
    width = b.norm();
    const avp::Vec2 c = 0.25 * (v[0] + v[1] + v[2] + v[3]);
    tf.translation() = fcl::Vector3d(c.x(), c.y(), 0.0);
    tf.linear() = Eigen::AngleAxisd(std::atan2(a.y(), a.x()), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  } else {
    const auto box = p.boundingBox();
    length = box.sizes().x();
    width = box.sizes().y();
    tf.translation() = fcl::Vector3d(box.center().x(), box.center().y(), 0.0);
  }
  return tf;
}

void BM_FclBroadPhase(benchmark::State& state) {
  const Setup& s = setup();
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  std::vector<fcl::CollisionObjectd*> raw;
  for (const avp::Polygon& p : s.statics) {
    double l = 0.0, w = 0.0;
    const fcl::Transform3d tf = boxOf(p, l, w);
    objects.push_back(std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Boxd>(l, w, 1.0), tf));
    objects.back()->computeAABB();
    raw.push_back(objects.back().get());
  }
  fcl::DynamicAABBTreeCollisionManagerd manager;
  manager.registerObjects(raw);
  manager.setup();
  fcl::CollisionObjectd car(std::make_shared<fcl::Boxd>(s.car.length, s.car.width, 1.0));
  std::size_t i = 0;
  long hits = 0, checks = 0;
  for (auto _ : state) {
    const avp::OrientedBox box = s.car.footprint(s.poses[i++ & 1023]);
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() = fcl::Vector3d(box.pose().x(), box.pose().y(), 0.0);
    tf.linear() = Eigen::AngleAxisd(box.pose().heading(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    car.setTransform(tf);
    car.computeAABB();
    fcl::DefaultCollisionData<double> data;
    manager.collide(&car, &data, fcl::DefaultCollisionFunction);
    benchmark::DoNotOptimize(data.result.isCollision());
    hits += data.result.isCollision();
    ++checks;
  }
  state.counters["collisions"] = static_cast<double>(hits) / static_cast<double>(checks);
}
BENCHMARK(BM_FclBroadPhase);

}  // namespace

BENCHMARK_MAIN();
