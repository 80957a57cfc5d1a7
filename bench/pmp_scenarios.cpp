// pmp_scenarios --json: Partial Motion Planning in closed loop with the
// simulator (no DDS), over the scenario files of deploy/scenarios/pmp
// (simulator/proto/scenario.proto with an `ego` task; drawn by
// tools/scenarios/make_pmp_scenarios.py). Four modes side by side: with and
// without the ICS check, each with exact predictions (the scripted actors'
// future) and with constant-velocity extrapolation (from the actors' current
// velocity, with a spread growing 0.3 m/s).
//
// Per mode: scenarios, collisions (onsets, the simulator's monitor),
// passive_collisions (the car at rest), goal_reached_pct, mean_time_to_goal_s,
// mean_free_road_time_s (over the same reached scenarios, the time the
// closed loop takes in mode ics_exact with the scripted actors removed: the
// route's own share; a scenario whose free road is not reached counts its
// own time),
// min_distance_to_pedestrians_m, cycle_ms_p50 / p99 (the budgeted cycles of
// the closed loop), nodes_per_cycle (median over scenarios of the nodes one
// 100 ms wall-clock cycle adds from the start state, each ICS-checked in the
// ICS modes; the goal's tolerance is 0 there, or RRT would stop at its first
// exact solution), ics_check_us_mean.
//
// The closed loop: a planning cycle every 0.1 s of simulated time with a
// budget of --nodes tree nodes (lockstep: work, not wall time), commands at
// 20 Hz from the tracker, the world's 10 ms physics. The itinerary is the
// lane graph's route to the goal (for a place: to its approach node, then
// the navigator's manoeuvre into it).
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <numeric>

#include <fmt/format.h>

#include "percentile.hpp"
#include "avp/car/car_agent.hpp"
#include "avp/car/navigator.hpp"
#include "avp/parking/route_planner.hpp"
#include "avp/premises/premises_loader.hpp"
#include "avp/sim/world.hpp"
#include "avp/util/command_line.hpp"
#include "avp/util/expected.hpp"
#include "avp/util/logging.hpp"

namespace avp::car {
namespace {

struct Mode {
  std::string name;
  bool ics;
  bool exact;
};

struct Result {
  std::string file;
  bool reached = false;
  double time_to_goal = 0.0;
  int collisions = 0;
  int passive = 0;
  double min_pedestrian = std::numeric_limits<double>::infinity();
  std::vector<double> cycle_ms;
  long timed_nodes = 0;
  long ics_checks = 0;
  double ics_us = 0.0;
  bool aisle_task = false;   // to a pose in an aisle (not into a place)
  double driving_s = 0.0;    // time in motion
  double off_lane_s = 0.0;   // of it, with a body corner outside every lane's drivable width
  long control_fallbacks = 0;
};

bool g_lane_planning = true;  // --planner lane (the default) or control

// The itinerary as the server would give it: the lane graph's route from the
// node nearest the start to the goal's (a place's approach node, or the
// node nearest the goal), with the map's lane attributes.
struct LaneRoute {
  std::vector<LaneWaypoint> waypoints;
  std::vector<OrientedBox> drivable;  // each lane edge's rectangle, its width wide, grown by half of it at the ends
};

std::size_t nearestNode(const LaneGraph& g, const Vec2& p) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < g.nodes().size(); ++i) {
    if ((g.nodes()[i].position - p).norm() < (g.nodes()[best].position - p).norm()) best = i;
  }
  return best;
}

LaneRoute laneRoute(const Premises& premises, const sim::EgoTask& task, const VehicleParams& params) {
  const LaneGraph& g = premises.lane_graph;
  LaneRoute out;
  if (g.nodes().empty()) return out;
  const std::size_t from = nearestNode(g, task.start.pose().translation());
  std::size_t to = nearestNode(g, task.goal_pose.translation());
  if (!task.goal_place.empty()) {
    if (const auto n = g.nodeIndex(premises.findPlace(task.goal_place)->approach_node)) to = *n;
  }
  const parking::RoutePlanner planner(g);
  const auto route = planner.plan(from, to);
  if (!route) return out;
  out.waypoints = laneWaypoints(g, planner.itinerary(*route, params.minTurningRadius()));
  for (const LaneGraph::Edge& edge : g.edges()) {
    const Vec2 a = g.nodes()[edge.from].position, b = g.nodes()[edge.to].position;
    const Vec2 d = b - a;
    out.drivable.emplace_back(Pose2(0.5 * (a + b), std::atan2(d.y(), d.x())), d.norm() + edge.width, edge.width);
  }
  return out;
}

bool withinLanes(const LaneRoute& route, const OrientedBox& body) {
  for (const Vec2& corner : body.corners()) {
    if (std::none_of(route.drivable.begin(), route.drivable.end(), [&](const OrientedBox& b) { return b.contains(corner); })) {
      return false;
    }
  }
  return true;
}

bool g_trace = false;  // --trace: the closed loop's progress on stderr

// The car agent's own cover margin, speed margin and obstacle field (its
// defaults: the evaluation drives what the agent drives), and its
// navigator's manoeuvre speed.
const CarAgentConfig kAgent;
const double kCarMargin = kAgent.cover_margin_m;
const double kSpeedMargin = kAgent.speed_margin_s;  // m per m/s
const double kManoeuvreSpeed = kAgent.navigator.manoeuvre_speed;
const double kFieldResolution = kAgent.map_field_resolution_m;
// Around what moves, room for the car's own tracking error: in stop-and-go
// the car runs up to 0.1 m ahead of its plan, and a plan may pass a walker
// by a few centimetres. (It also reaches more goals, without collision
// either way.)
constexpr double kTrackingBerth = 0.1;

std::vector<PredictedObstacle> predictions(const sim::World& world, const VehicleParams& car, bool exact,
                                           double horizon) {
  std::vector<PredictedObstacle> out;
  const double now = toSeconds(world.now());
  for (const sim::ScriptedActor& a : world.scriptedActors()) {
    PredictedObstacle p;
    p.id = a.id();
    // A scripted car's heading is known exactly: its box needs the ends of
    // the car's own cover (inset 0.45 m: 0.11 m past the sides), not a
    // track's (future_sources.hpp's 0.9 m: 0.37 m, for a heading estimated).
    p.body = a.kind() == sim::ScriptedActor::Kind::kCar ? DiscCover::ofBox(car.length, car.width, 0.0, 0.45, 0.0)
                                                         : DiscCover::ofDisc(a.radius());
    p.since = now;
    const Pose2 pose = a.poseAt(world.now());
    const Vec2 velocity = a.velocityAt(world.now());
    for (double k = 0.0; k <= horizon + 0.5; k += 0.5) {
      if (exact) {
        p.path.push_back({now + k, a.poseAt(world.now() + fromSeconds(k))});
      } else {
        const Vec2 at = pose.translation() + k * velocity;
        p.path.push_back({now + k, Pose2(at.x(), at.y(), pose.heading())});
      }
    }
    if (!exact) p.spread_rate = 0.3;
    p.spread = kTrackingBerth;
    out.push_back(std::move(p));
  }
  return out;
}

Result run(const Premises& premises, const std::string& file, const sim::Scenario& scenario, const Mode& mode,
           long nodes_per_cycle) {
  Result r;
  r.file = file;
  const sim::EgoTask& task = *scenario.ego;
  sim::WorldConfig wc;
  wc.pedestrians.count = 0;
  wc.occupied_places = 0;
  wc.infrastructure_sensors = false;
  sim::World world(premises, wc, scenario);
  world.spawnCar("ego", task.start);
  const VehicleParams params = wc.vehicle;
  const VehicleModel model(params);
  std::vector<Polygon> statics;
  for (const sim::StaticShape& s : world.scene().statics) statics.push_back(s.polygon);
  FutureModel future(StaticObstacleField(premises.bounds, statics, kFieldResolution), carCover(params, kCarMargin));
  future.setSpeedMargin(kSpeedMargin);

  // The final goal, and the itinerary to it: from the start (for a place,
  // on to a Reeds-Shepp manoeuvre into it: place_manoeuvres.hpp).
  const LaneRoute route = laneRoute(premises, task, params);
  r.aisle_task = task.goal_place.empty();
  PmpConfig pc;
  // Predictions (and the standing of braking trajectories) over 8 s: the
  // scripted cars never yield, and a car stopped in their way for longer
  // than the horizon is hit.
  pc.horizon_s = 8.0;
  pc.max_nodes = nodes_per_cycle;
  pc.max_wall_s = 0.0;
  pc.ics_check = mode.ics;
  NavigatorConfig nc;
  nc.manoeuvre_speed = kManoeuvreSpeed;
  nc.manoeuvre_min_room = kSpeedMargin * kManoeuvreSpeed;
  nc.refresh_within_m = 0.0;  // the scene is known from the start
  nc.lane_planning = g_lane_planning;
  // A corner of the body off what was checked by more than the cover's
  // margin at manoeuvring speed (0.04 m + 0.08 s x 0.5 m/s): the car is no
  // longer covered by it where it slows near something, and starts again
  // from where it is. Plans brake and steer at the car's limits, which
  // leaves the tracker nothing to catch up with: with a looser bound the car
  // runs ahead of a plan that slows past an obstacle a few centimetres off,
  // and hits it. (The agent's 0.5 m, which its localisation's jumps need, is
  // too loose here: the car grazes parked cars.)
  nc.tracker.off_track_m = kCarMargin + kSpeedMargin * kManoeuvreSpeed;
  Navigator navigator(model, future, pc, nc);
  PlanGoal goal_pose;
  // Without a route (a map without lanes), the start as the only waypoint.
  std::vector<LaneWaypoint> itinerary = route.waypoints;
  if (itinerary.empty()) itinerary = navigator.lanesOf({task.start.pose()});
  if (!task.goal_place.empty()) {
    navigator.toPlace(itinerary, *premises.findPlace(task.goal_place));
  } else {
    goal_pose.pose = task.goal_pose;
    goal_pose.tolerance_m = 1.0;
    navigator.toPose(itinerary, goal_pose);
  }
  const PlanGoal final_goal = navigator.finalGoal();
  const PmpDriver& driver = navigator.driver();

  // One wall-clock cycle from the start: the planner's speed here.
  future.setMovingObstacles(predictions(world, params, mode.exact, pc.horizon_s));
  {
    PmpConfig timed = pc;
    timed.max_nodes = 0;
    timed.max_wall_s = 0.1;
    PartialMotionPlanner probe(model, future, timed);
    // A goal it never quite reaches: RRT stops at the first exact solution,
    // and what is measured is how fast the tree grows over a whole cycle.
    PlanGoal unreachable = navigator.follower()->localGoal(task.start.pose());
    unreachable.tolerance_m = 0.0;
    const auto plan = probe.plan(task.start, 0.0, unreachable);
    r.timed_nodes = plan ? plan->nodes : 0;
    if (g_trace) fmt::print(stderr, "{}: {} nodes of {} attempts\n", file, r.timed_nodes, plan ? plan->attempts : 0);
  }

  const TimeNs command_step = fromSeconds(0.05);
  while (toSeconds(world.now()) < task.time_limit_s) {
    const double now = toSeconds(world.now());
    const VehicleState ego = world.car("ego")->state();
    future.setMovingObstacles(predictions(world, params, mode.exact, pc.horizon_s));
    navigator.cycle(ego, now);
    if (g_trace && std::fmod(now + 1e-6, 2.0) < 0.1) {
      fmt::print(stderr, "t {:.1f} ego ({:.2f}, {:.2f}, {:.2f} rad, {:.2f} m/s) phase {} replaced {} kept {} emergencies {}\n",
                 now, ego.x, ego.y, ego.heading, ego.speed, static_cast<int>(navigator.phase()), driver.stats().replaced,
                 driver.stats().kept, driver.stats().emergencies);
    }
    for (int k = 0; k < 2; ++k) {
      const VehicleState s = world.car("ego")->state();
      world.command("ego", navigator.command(s, toSeconds(world.now())));
      world.advanceTo(world.now() + command_step);
    }
    (void)world.takeOutputs();
    const VehicleState after = world.car("ego")->state();
    if (std::abs(after.speed) > 0.05) {
      r.driving_s += 0.1;
      if (!route.drivable.empty() && !withinLanes(route, params.footprint(after.pose()))) {
        r.off_lane_s += 0.1;
        if (g_trace) fmt::print(stderr, "t {:.1f} off the lanes at ({:.2f}, {:.2f}, {:.2f} rad)\n", toSeconds(world.now()), after.x, after.y, after.heading);
      }
    }
    const bool at_goal = goalSatisfied(final_goal, after.pose()) && std::abs(after.speed) < 0.2;
    if (at_goal) {
      r.reached = true;
      r.time_to_goal = toSeconds(world.now());
      break;
    }
  }
  for (const sim::Collision& c : world.collisionMonitor().collisions()) {
    if (c.car_id != "ego") continue;
    if (g_trace) fmt::print(stderr, "collision t {:.2f} with {} passive {}\n", toSeconds(c.onset), c.other_id, c.passive);
    ++r.collisions;
    r.passive += c.passive;
  }
  for (const auto& [pair, d] : world.collisionMonitor().minPedestrianDistance()) {
    if (pair.first == "ego") r.min_pedestrian = std::min(r.min_pedestrian, d);
  }
  for (double s : driver.stats().cycle_s) r.cycle_ms.push_back(1e3 * s);
  r.ics_us = driver.planner().icsMicrosMean();
  r.control_fallbacks = navigator.controlFallbacks() + driver.stats().lane_fallbacks;
  return r;
}

std::string jsonNumber(double v) { return std::isfinite(v) ? fmt::format("{:.3f}", v) : "null"; }

int main(int argc, char** argv) {
  CommandLine cli("pmp_scenarios", "Partial Motion Planning in closed loop over scenario files, four modes side by side.");
  cli.addFlag("json", "print one JSON object");
  cli.addOption("map", "FILE", "premises", AVP_DEFAULT_MAP);
  cli.addOption("scenario", "FILE", "one scenario file (instead of --scenario-dir)");
  cli.addOption("scenario-dir", "DIR", "every *.textproto in DIR, in name order", AVP_SCENARIO_DIR);
  cli.addOption("limit", "N", "the first N scenarios only (0: all)", "0");
  cli.addOption("nodes", "N", "tree nodes per planning cycle in the closed loop", "150");
  cli.addOption("modes", "LIST", "comma-separated modes", "ics_exact,ics_cv,noics_exact,noics_cv");
  cli.addOption("planner", "NAME", "along the lanes: 'lane' (the lane planner; the control planner off them) or 'control' (the control planner everywhere)", "lane");
  cli.addFlag("trace", "the closed loop's progress on stderr (every 2 s, manoeuvres, collisions)");
  cli.addFlag("per-scenario", "a line per scenario on stderr: outcome, time (and on a free road), driving and off-lane time, control-planner cycles");
  if (const auto exit_code = cli.parseForMain(argc, argv)) return *exit_code;
  (void)setupLogging("pmp_scenarios", "error");
  g_trace = cli.flag("trace");
  if (*cli.value("planner") != "lane" && *cli.value("planner") != "control") {
    fmt::print(stderr, "pmp_scenarios: unknown --planner '{}' (lane, control)\n", *cli.value("planner"));
    return 64;
  }
  g_lane_planning = *cli.value("planner") == "lane";
  auto premises = loadPremisesFile(*cli.value("map"));
  if (!premises) {
    fmt::print(stderr, "{}\n", premises.error().format());
    return 2;
  }
  long limit = 0, nodes = 0;
  try {
    limit = valueOrThrow(cli.integer("limit"));
    nodes = valueOrThrow(cli.integer("nodes"));
  } catch (const std::exception& e) {
    fmt::print(stderr, "pmp_scenarios: {}\n", e.what());
    return 64;
  }
  if (limit < 0 || nodes < 1) {
    fmt::print(stderr, "pmp_scenarios: --limit must be >= 0 and --nodes >= 1\n");
    return 64;
  }
  std::vector<std::filesystem::path> files;
  if (const auto one = cli.value("scenario")) {
    files.push_back(*one);
  } else {
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(*cli.value("scenario-dir"), ec)) {
      if (entry.path().extension() == ".textproto") files.push_back(entry.path());
    }
    if (ec) {
      fmt::print(stderr, "pmp_scenarios: cannot read {}: {}\n", *cli.value("scenario-dir"), ec.message());
      return 2;
    }
    std::sort(files.begin(), files.end());
  }
  if (limit > 0 && files.size() > static_cast<std::size_t>(limit)) files.resize(static_cast<std::size_t>(limit));
  std::vector<std::pair<std::string, sim::Scenario>> scenarios;
  for (const auto& f : files) {
    auto s = sim::loadScenarioFile(f, *premises);
    if (!s) {
      fmt::print(stderr, "{}\n", s.error());
      return 2;
    }
    if (!s->ego) {
      fmt::print(stderr, "{}: error: the scenario has no ego task (see simulator/proto/scenario.proto)\n", f.string());
      return 2;
    }
    scenarios.emplace_back(f.filename().string(), std::move(*s));
  }
  if (scenarios.empty()) {
    fmt::print(stderr, "pmp_scenarios: no scenario files\n");
    return 2;
  }
  std::vector<Mode> modes;
  const std::string list = *cli.value("modes");
  for (std::size_t from = 0; from <= list.size();) {
    const std::size_t comma = std::min(list.find(',', from), list.size());
    const std::string name = list.substr(from, comma - from);
    if (name == "ics_exact" || name == "ics_cv" || name == "noics_exact" || name == "noics_cv") {
      modes.push_back({name, name.starts_with("ics"), name.ends_with("exact")});
    } else {
      fmt::print(stderr, "pmp_scenarios: unknown mode '{}' (ics_exact, ics_cv, noics_exact, noics_cv)\n", name);
      return 64;
    }
    from = comma + 1;
  }

  // Each scenario's free road: the same task and closed loop (mode
  // ics_exact: with nothing scripted the modes drive alike), with the
  // scripted actors removed (the map and the parked places stay). What the
  // route itself costs; what the actors add is the rest.
  std::vector<Result> free_road;
  for (const auto& [file, scenario] : scenarios) {
    sim::Scenario alone = scenario;
    alone.actors.clear();
    free_road.push_back(run(*premises, file, alone, Mode{"free_road", true, true}, nodes));
  }

  std::vector<std::string> mode_json;
  for (const Mode& mode : modes) {
    std::vector<Result> results;
    for (const auto& [file, scenario] : scenarios) results.push_back(run(*premises, file, scenario, mode, nodes));
    int collisions = 0, passive = 0, reached = 0, colliding_scenarios = 0;
    double time_sum = 0.0, free_sum = 0.0, min_ped = std::numeric_limits<double>::infinity(), ics_us = 0.0;
    double driving = 0.0, off_lane = 0.0;
    long fallbacks = 0;
    std::vector<double> cycles, timed;
    for (std::size_t i = 0; i < results.size(); ++i) {
      const Result& r = results[i];
      collisions += r.collisions;
      passive += r.passive;
      colliding_scenarios += r.collisions > 0;
      if (r.reached) {
        ++reached;
        time_sum += r.time_to_goal;
        // A scenario whose free road is not reached counts its own time there.
        free_sum += free_road[i].reached ? free_road[i].time_to_goal : r.time_to_goal;
      }
      min_ped = std::min(min_ped, r.min_pedestrian);
      cycles.insert(cycles.end(), r.cycle_ms.begin(), r.cycle_ms.end());
      timed.push_back(static_cast<double>(r.timed_nodes));
      ics_us += r.ics_us / static_cast<double>(results.size());
      if (r.aisle_task) {
        driving += r.driving_s;
        off_lane += r.off_lane_s;
      }
      fallbacks += r.control_fallbacks;
    }
    const double n = static_cast<double>(results.size());
    const double reached_pct = 100.0 * reached / n;
    const double mean_time = reached > 0 ? time_sum / reached : std::numeric_limits<double>::quiet_NaN();
    const double mean_free = reached > 0 ? free_sum / reached : std::numeric_limits<double>::quiet_NaN();
    const double p50 = bench::percentile(cycles, 0.5), p99 = bench::percentile(cycles, 0.99);
    const double nodes_timed = bench::percentile(timed, 0.5);
    mode_json.push_back(fmt::format(
        R"({{"mode": "{}", "scenarios": {}, "collisions": {}, "passive_collisions": {}, "colliding_scenarios_pct": {:.1f}, )"
        R"("goal_reached_pct": {:.1f}, "mean_time_to_goal_s": {}, "mean_free_road_time_s": {}, "min_distance_to_pedestrians_m": {}, )"
        R"("cycle_ms_p50": {:.2f}, "cycle_ms_p99": {:.2f}, "nodes_per_cycle": {:.0f}, "ics_check_us_mean": {:.2f}, )"
        R"("off_lane_pct": {}, "control_fallback_cycles": {}}})",
        mode.name, results.size(), collisions, passive, 100.0 * colliding_scenarios / n, reached_pct,
        jsonNumber(mean_time), jsonNumber(mean_free), jsonNumber(min_ped), p50, p99, nodes_timed, ics_us,
        jsonNumber(driving > 0.0 ? 100.0 * off_lane / driving : std::numeric_limits<double>::quiet_NaN()), fallbacks));
    if (!cli.flag("json")) {
      fmt::print("{:12} {} scenarios: {} collisions ({} passive, {} scenarios), goal {:.1f} %, {:.1f} s to goal ({:.1f} s on a free road), "
                 "min pedestrian distance {:.2f} m, cycle p50 {:.1f} ms p99 {:.1f} ms, {:.0f} nodes per 100 ms, "
                 "ICS check {:.2f} us, off lane {:.1f} %, {} control-planner cycles\n",
                 mode.name, results.size(), collisions, passive, colliding_scenarios, reached_pct, mean_time, mean_free, min_ped, p50,
                 p99, nodes_timed, ics_us, driving > 0.0 ? 100.0 * off_lane / driving : 0.0, fallbacks);
    }
    // The scenarios that failed (or, with --per-scenario, every one), to
    // stderr, whatever the output format.
    const bool every = cli.flag("per-scenario");
    for (std::size_t i = 0; i < results.size(); ++i) {
      const Result& r = results[i];
      if (!every && r.collisions == 0 && r.reached) continue;
      std::string line = fmt::format("  {} {}: {}", mode.name, r.file, r.reached ? "reached" : "not reached");
      if (every) {
        const Result& free = free_road[i];
        line += fmt::format(" {:.1f} s (free road {}), driving {:.1f} s, off lane {:.1f} s, {} control-planner cycles",
                            r.reached ? r.time_to_goal : 0.0,
                            free.reached ? fmt::format("{:.1f} s", free.time_to_goal) : "not reached", r.driving_s,
                            r.off_lane_s, r.control_fallbacks);
      }
      if (r.collisions > 0) line += fmt::format(", {} collisions ({} passive)", r.collisions, r.passive);
      fmt::print(stderr, "{}\n", line);
    }
  }
  if (cli.flag("json")) {
    std::string joined;
    for (const auto& m : mode_json) joined += (joined.empty() ? "" : ", ") + m;
    fmt::print(R"({{"scenarios": {}, "planner": "{}", "nodes_budget_per_cycle": {}, "modes": [{}]}})" "\n", scenarios.size(),
               *cli.value("planner"), nodes, joined);
  }
  return 0;
}

}  // namespace
}  // namespace avp::car

int main(int argc, char** argv) { return avp::car::main(argc, argv); }
