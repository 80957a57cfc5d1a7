// motion_eval --json: the growing HMM's goal and position predictions beside
// a constant-velocity baseline, learning and predicting as the trajectories
// come (each is predicted with the model learnt before it; scored after the
// first 100).
//   motion_eval --csv FILE --json       object_id,t,x,y,end (s, m; end = 1 on a trajectory's last row)
//   motion_eval --generate N --seed S   walks of the simulator's pedestrian planner in the default map
// Trajectories are resampled to 0.5 s and fed to a MotionFilter one
// observation at a time, as the server does. At 25, 50 and 75 % of each
// scored trajectory: the most probable goal (correct within 2 m of the true
// end), beside always guessing the most frequent end seen so far; and from
// the same points, the mean displacement over the predicted steps up to 1, 2,
// 3 and 5 s (ADE) and the displacement at 3 s (FDE), for the HMM and for
// constant velocity fitted over the last 1.0 s. `ghmm` is exact forward
// filtering, `ghmm_particles` the particle filter with 1,000 particles; the
// costs are one observation's update plus one prediction, per object.
#include <chrono>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include <fmt/format.h>

#include "avp/parking/growing_hmm.hpp"
#include "avp/parking/motion_filter.hpp"
#include "avp/parking/motion_patterns.hpp"
#include "avp/parking/motion_prediction.hpp"
#include "avp/premises/premises_loader.hpp"
#include "avp/sim/walk_planner.hpp"
#include "avp/util/command_line.hpp"
#include "avp/util/expected.hpp"
#include "avp/util/logging.hpp"

namespace avp::parking {
namespace {

constexpr double kStep = 0.5;  // s

using Trajectory = std::vector<Vec2>;  // every kStep seconds

std::expected<std::vector<Trajectory>, std::string> readCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::unexpected(fmt::format("{}: cannot be read", path));
  std::map<std::string, std::vector<std::pair<double, Vec2>>> open;
  std::vector<Trajectory> out;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line.starts_with("object_id")) continue;
    std::stringstream ss(line);
    std::string id, t, x, y, end;
    if (!std::getline(ss, id, ',') || !std::getline(ss, t, ',') || !std::getline(ss, x, ',') ||
        !std::getline(ss, y, ',') || !std::getline(ss, end, ',')) {
      return std::unexpected(fmt::format("{}:{}: expected object_id,t,x,y,end", path, number));
    }
    double tv = 0, xv = 0, yv = 0;
    try {
      tv = std::stod(t);
      xv = std::stod(x);
      yv = std::stod(y);
    } catch (const std::exception&) {
      return std::unexpected(fmt::format("{}:{}: t, x and y must be numbers", path, number));
    }
    if (!std::isfinite(tv + xv + yv)) return std::unexpected(fmt::format("{}:{}: NaN or infinity", path, number));
    auto& rows = open[id];
    if (!rows.empty() && tv <= rows.back().first) {
      return std::unexpected(fmt::format("{}:{}: times of '{}' must increase", path, number, id));
    }
    rows.emplace_back(tv, Vec2(xv, yv));
    if (end == "1" || end == "1\r") {
      std::vector<TimedPoint> points;
      for (const auto& [when, where] : rows) points.push_back({fromSeconds(when), where});
      Trajectory tr = resample(points, kStep);  // as the server resamples the tracker's trajectories
      if (tr.size() >= 4) out.push_back(std::move(tr));
      open.erase(id);
    }
  }
  if (!open.empty()) {
    fmt::print(stderr, "motion_eval: {}: {} trajectories have no row with end = 1 and are left out (e.g. '{}')\n", path,
               open.size(), open.begin()->first);
  }
  return out;
}

// Walkers between the map's pedestrian goals (exits, beside the zones, the
// doors of a few places), some pairs far more frequent than others, on the
// simulator's walk planner, at 1.0-1.6 m/s, observed with 0.1 m of noise.
std::vector<Trajectory> generate(const Premises& premises, int count, std::uint64_t seed) {
  const sim::WalkPlanner planner(premises, {}, 0.25);
  std::vector<Vec2> goals;
  for (const auto& e : premises.exits) goals.push_back(e.position);
  for (const Zone* z : {&premises.drop_off, &premises.pick_up}) {
    goals.push_back(z->area.pose().transformPoint({0.0, 0.5 * z->area.width() + 0.6}));
  }
  for (std::size_t i = 0; i < premises.places.size(); i += 9) {
    goals.push_back(premises.places[i].pose.transformPoint({0.0, 0.5 * premises.places[i].width + 0.4}));
  }
  std::mt19937_64 rng(seed);
  std::vector<double> weight(goals.size());
  for (std::size_t i = 0; i < goals.size(); ++i) weight[i] = 1.0 / (1.0 + static_cast<double>(i));  // Zipf-like
  std::discrete_distribution<std::size_t> pick(weight.begin(), weight.end());
  std::uniform_real_distribution<double> speed(1.0, 1.6);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::vector<Trajectory> out;
  while (static_cast<int>(out.size()) < count) {
    const std::size_t a = pick(rng), b = pick(rng);
    if (a == b) continue;
    const auto path = planner.plan(goals[a], goals[b]);
    if (!path || path->size() < 2) continue;
    const double v = speed(rng);
    Trajectory tr;
    double carried = 0.0;
    tr.push_back(path->front());
    for (std::size_t i = 1; i < path->size(); ++i) {
      const Vec2 d = (*path)[i] - (*path)[i - 1];
      const double len = d.norm();
      double s = v * kStep - carried;
      for (; s <= len; s += v * kStep) tr.push_back((*path)[i - 1] + (s / len) * d);
      carried = len - (s - v * kStep);
    }
    if (tr.size() < 6) continue;
    for (Vec2& p : tr) p += Vec2(noise(rng), noise(rng));
    out.push_back(std::move(tr));
  }
  return out;
}

struct Scores {
  int goal_trials[3] = {0, 0, 0}, goal_hits[3] = {0, 0, 0};
  std::map<int, std::pair<double, int>> ade;  // horizon s -> (sum, count)
  std::pair<double, int> fde3{0.0, 0};
  void displacement(const std::vector<Vec2>& predicted, const Trajectory& truth, std::size_t from) {
    for (int h : {1, 2, 3, 5}) {
      const std::size_t steps = static_cast<std::size_t>(h / kStep);
      if (from + steps >= truth.size() || predicted.size() < steps) continue;
      double sum = 0.0;
      for (std::size_t k = 1; k <= steps; ++k) sum += (predicted[k - 1] - truth[from + k]).norm();
      ade[h].first += sum / static_cast<double>(steps);
      ++ade[h].second;
      if (h == 3) {
        fde3.first += (predicted[steps - 1] - truth[from + steps]).norm();
        ++fde3.second;
      }
    }
  }
  static std::string mean(std::pair<double, int> v) {
    return v.second > 0 ? fmt::format("{:.3f}", v.first / v.second) : "null";
  }
  std::string json(bool goals) const {
    const auto acc = [&](int i) {
      return goals && goal_trials[i] > 0 ? fmt::format("{:.3f}", static_cast<double>(goal_hits[i]) / goal_trials[i])
                                         : std::string("null");
    };
    const auto ade_at = [&](int h) { return ade.contains(h) ? mean(ade.at(h)) : std::string("null"); };
    return fmt::format(
        R"({{"goal_acc_25": {}, "goal_acc_50": {}, "goal_acc_75": {}, "ade_1s": {}, "ade_2s": {}, "ade_3s": {}, "ade_5s": {}, "fde_3s": {}}})",
        acc(0), acc(1), acc(2), ade_at(1), ade_at(2), ade_at(3), ade_at(5), mean(fde3));
  }
};

int run(int argc, char** argv) {
  CommandLine cli("motion_eval", "The growing HMM's predictions beside constant velocity, learning as it predicts.");
  cli.addFlag("json", "print one JSON object");
  cli.addOption("csv", "FILE", "trajectories: object_id,t,x,y,end");
  cli.addOption("generate", "N", "generate N walks with the simulator's pedestrian planner", "600");
  cli.addOption("seed", "S", "seed of the generated walks", "1");
  cli.addOption("map", "FILE", "premises for --generate", AVP_DEFAULT_MAP);
  cli.addOption("warmup", "N", "trajectories learnt before scoring starts", "100");
  if (const auto exit_code = cli.parseForMain(argc, argv)) return *exit_code;
  (void)setupLogging("motion_eval", "error");
  std::vector<Trajectory> trajectories;
  long warmup = 100;
  try {
    warmup = valueOrThrow(cli.integer("warmup"));
    if (const auto csv = cli.value("csv")) {
      trajectories = valueOrThrow(readCsv(*csv));
    } else {
      const auto premises = loadPremisesFile(*cli.value("map"));
      if (!premises) throw std::runtime_error(premises.error().format());
      trajectories = generate(*premises, static_cast<int>(valueOrThrow(cli.integer("generate"))),
                              static_cast<std::uint64_t>(valueOrThrow(cli.integer("seed"))));
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "motion_eval: {}\n", e.what());
    return 64;
  }
  GrowingHmm hmm;
  // Both filters on every scored trajectory: the exact one is scored as
  // `ghmm`, the particle filter as `ghmm_particles`.
  struct Method {
    MotionFilterConfig config;
    Scores scores;
    double observe_us = 0.0, predict_us = 0.0;
    long observations = 0, predictions = 0;
    double costUs() const {
      return (observations > 0 ? observe_us / static_cast<double>(observations) : 0.0) +
             (predictions > 0 ? predict_us / static_cast<double>(predictions) : 0.0);
    }
  };
  Method exact, particles;
  particles.config.method = MotionFilterConfig::Method::kParticles;
  particles.config.particles = 1000;
  Scores cv;
  int majority_trials = 0, majority_hits = 0;
  std::vector<std::pair<Vec2, int>> ends;  // end points seen, clustered within 2 m, with counts
  double learn_s = 0.0;
  long learnt_observations = 0;
  using Clock = std::chrono::steady_clock;
  const MotionPredictionConfig prediction{kStep, static_cast<int>(5.0 / kStep)};
  for (std::size_t n = 0; n < trajectories.size(); ++n) {
    const Trajectory& tr = trajectories[n];
    if (static_cast<long>(n) >= warmup) {
      const Vec2 end = tr.back();
      std::size_t checkpoints[3];
      for (int f = 0; f < 3; ++f) checkpoints[f] = std::max<std::size_t>(2, tr.size() * (f + 1) / 4);
      const auto model = hmm.model();
      for (Method* method : {&exact, &particles}) {
        method->config.seed = n + 1;
        MotionFilter filter(model, method->config);
        int f = 0;
        for (std::size_t seen = 1; seen <= checkpoints[2]; ++seen) {
          auto start = Clock::now();
          filter.observe(tr[seen - 1]);
          method->observe_us += std::chrono::duration<double, std::micro>(Clock::now() - start).count();
          ++method->observations;
          if (seen != checkpoints[f]) continue;
          start = Clock::now();
          const auto ahead = predictMotion(filter, prediction);
          method->predict_us += std::chrono::duration<double, std::micro>(Clock::now() - start).count();
          ++method->predictions;
          const auto goals = filter.goalProbabilities();
          const auto best = std::max_element(goals.begin(), goals.end());
          ++method->scores.goal_trials[f];
          method->scores.goal_hits[f] +=
              best != goals.end() && (model->goal_centre[static_cast<std::size_t>(best - goals.begin())] - end).norm() <= 2.0;
          std::vector<Vec2> mean;
          for (const auto& p : ahead) mean.push_back(p.mean);
          method->scores.displacement(mean, tr, seen - 1);
          ++f;
        }
      }
      for (int f = 0; f < 3; ++f) {
        const std::size_t seen = checkpoints[f];
        // Constant velocity over the last 1.0 s (two steps).
        const std::size_t back = std::min<std::size_t>(seen - 1, 2);
        const Vec2 v = (tr[seen - 1] - tr[seen - 1 - back]) / (kStep * static_cast<double>(back));
        std::vector<Vec2> line;
        for (int k = 1; k <= static_cast<int>(5.0 / kStep); ++k) line.push_back(tr[seen - 1] + k * kStep * v);
        cv.displacement(line, tr, seen - 1);
        if (f == 1) {
          ++majority_trials;
          const auto most = std::max_element(ends.begin(), ends.end(),
                                             [](const auto& a, const auto& b) { return a.second < b.second; });
          majority_hits += most != ends.end() && (most->first - end).norm() <= 2.0;
        }
      }
    }
    const auto start = Clock::now();
    hmm.learn(tr);
    (void)hmm.model();  // the frozen copy predictions run on is part of learning's cost
    learn_s += std::chrono::duration<double>(Clock::now() - start).count();
    learnt_observations += static_cast<long>(tr.size());
    auto near = std::find_if(ends.begin(), ends.end(), [&](const auto& e) { return (e.first - tr.back()).norm() <= 2.0; });
    if (near == ends.end()) {
      ends.emplace_back(tr.back(), 1);
    } else {
      ++near->second;
    }
  }
  const std::string majority = majority_trials > 0 ? fmt::format("{:.3f}", static_cast<double>(majority_hits) / majority_trials)
                                                   : "null";
  const double obs_per_s = learn_s > 0 ? static_cast<double>(learnt_observations) / learn_s : 0.0;
  if (cli.flag("json")) {
    fmt::print(
        R"({{"trajectories": {}, "scored": {}, "ghmm": {}, "ghmm_particles": {}, "cv": {}, "majority_goal_acc_50": {}, )"
        R"("states": {}, "goals": {}, "edges": {}, "learn_obs_per_s": {:.0f}, "predict_us_1000_particles": {:.1f}, )"
        R"("predict_us_exact": {:.1f}}})"
        "\n",
        trajectories.size(), majority_trials, exact.scores.json(true), particles.scores.json(true), cv.json(false), majority,
        hmm.states().nodes().size(), hmm.goals().nodes().size(), hmm.states().edgeCount(), obs_per_s, particles.costUs(),
        exact.costUs());
  } else {
    fmt::print("{} trajectories, {} scored; {} states, {} goals, {} edges\n", trajectories.size(), majority_trials,
               hmm.states().nodes().size(), hmm.goals().nodes().size(), hmm.states().edgeCount());
    fmt::print(
        "ghmm (exact)     {}\nghmm (particles) {}\ncv               {}\nmajority goal accuracy at 50 %: {}\n"
        "learning {:.0f} observations/s; one update and prediction: {:.1f} us exact, {:.1f} us with 1000 particles\n",
        exact.scores.json(true), particles.scores.json(true), cv.json(false), majority, obs_per_s, exact.costUs(),
        particles.costUs());
  }
  return 0;
}

}  // namespace
}  // namespace avp::parking

int main(int argc, char** argv) { return avp::parking::run(argc, argv); }
