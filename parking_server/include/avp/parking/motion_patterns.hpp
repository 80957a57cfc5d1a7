#pragma once

#include <cstdint>
#include <expected>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "avp/parking/growing_hmm.hpp"
#include "avp/parking/motion_filter.hpp"
#include "avp/parking/motion_prediction.hpp"
#include "avp/parking/multi_target_tracker.hpp"

namespace avp::parking {

struct MotionPatternsConfig {
  GrowingHmmConfig model;
  MotionFilterConfig filter;
  MotionPredictionConfig prediction;
  // Below this many learnt trajectories of a class its objects get
  // constant-velocity predictions: a handful of walks is no pattern.
  std::size_t min_learnt = 20;
  std::size_t min_points = 4;  // shorter finished trajectories (at the model's step) are not learnt
};

// What the server predicts of one tracked object.
struct MotionForecast {
  std::vector<PredictedSample> prediction;               // every step from the track's time
  std::vector<std::pair<std::uint32_t, double>> goals;   // goal id (of the object's class), probability; heaviest first
};

// The server's motion patterns (docs/design.md, Growing HMM): one growing
// HMM per object class (pedestrians; cars), learning the tracker's finished
// trajectories as they end, and one MotionFilter per confirmed track fed at
// the model's step from the track's estimate; learn and predict at once,
// each trajectory predicted with what was learnt before it.
class MotionPatterns {
 public:
  explicit MotionPatterns(MotionPatternsConfig config = {});

  // A finished trajectory of the tracker, resampled to the model's step.
  // Returns whether it was learnt (a class with a model, long enough).
  bool learn(const FinishedTrajectory& finished);
  // Feeds every confirmed track's filter when its next step is due; drops
  // the filters of tracks that are gone.
  void observe(const std::vector<Track>& tracks);
  // The forecast of a confirmed track, or nothing when its class has no
  // model yet (the caller falls back on constant velocity).
  std::optional<MotionForecast> forecast(const Track& track) const;

  const GrowingHmm* model(ObjectClass object_class) const;
  GrowingHmm* model(ObjectClass object_class);
  std::size_t filters() const { return filters_.size(); }

  // The learnt models, saved so that a restart keeps them.
  std::expected<void, std::string> save(const std::filesystem::path& file) const;
  // Errors name the file and what is wrong; the models are unchanged then.
  std::expected<void, std::string> load(const std::filesystem::path& file);

 private:
  struct Follow {
    ObjectClass object_class;
    TimeNs trajectory_start;
    TimeNs next_step;
    TimeNs last_step = 0;  // of the filter's last observation
    std::unique_ptr<MotionFilter> filter;
    std::vector<PredictedPoint> ahead;  // predictMotion of the filter as it is now
  };
  bool usable(const GrowingHmm* hmm) const { return hmm != nullptr && hmm->learnt() >= config_.min_learnt; }

  MotionPatternsConfig config_;
  GrowingHmm pedestrians_, vehicles_;
  std::map<std::uint32_t, Follow> filters_;  // by track id
};

// Resamples timed points to a fixed step by linear interpolation, from the
// first point on.
std::vector<Vec2> resample(const std::vector<TimedPoint>& points, double step_s);

}  // namespace avp::parking
