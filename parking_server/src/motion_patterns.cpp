#include "avp/parking/motion_patterns.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "avp/parking/durable_file.hpp"
#include "avp/parking/growing_hmm_record.hpp"

namespace avp::parking {

std::vector<Vec2> resample(const std::vector<TimedPoint>& points, double step_s) {
  std::vector<Vec2> out;
  if (points.empty()) return out;
  const TimeNs step = fromSeconds(step_s);
  std::size_t k = 1;
  for (TimeNs t = points.front().t; t <= points.back().t; t += step) {
    while (k < points.size() && points[k].t < t) ++k;
    if (k >= points.size() || points[k].t == t || k == 0) {
      out.push_back(points[std::min(k, points.size() - 1)].position);
      continue;
    }
    const TimedPoint& a = points[k - 1];
    const TimedPoint& b = points[k];
    const double f = static_cast<double>(t - a.t) / static_cast<double>(b.t - a.t);
    out.push_back(a.position + f * (b.position - a.position));
  }
  return out;
}

MotionPatterns::MotionPatterns(MotionPatternsConfig config)
    : config_(config), pedestrians_(config.model), vehicles_(config.model) {}

const GrowingHmm* MotionPatterns::model(ObjectClass c) const {
  switch (c) {
    case ObjectClass::kPedestrian:
      return &pedestrians_;
    case ObjectClass::kCar:
    case ObjectClass::kAvpCar:
      return &vehicles_;
    case ObjectClass::kUnknown:
      break;
  }
  return nullptr;
}

GrowingHmm* MotionPatterns::model(ObjectClass c) {
  return const_cast<GrowingHmm*>(static_cast<const MotionPatterns*>(this)->model(c));
}

bool MotionPatterns::learn(const FinishedTrajectory& finished) {
  GrowingHmm* hmm = model(finished.object_class);
  if (hmm == nullptr) return false;
  const auto points = resample(finished.points, config_.prediction.step_s);
  if (points.size() < config_.min_points) return false;
  hmm->learn(points);
  return true;
}

void MotionPatterns::observe(const std::vector<Track>& tracks) {
  std::erase_if(filters_, [&](const auto& kv) {
    return std::none_of(tracks.begin(), tracks.end(), [&](const Track& t) { return t.id == kv.first && t.confirmed; });
  });
  const TimeNs step = fromSeconds(config_.prediction.step_s);
  for (const Track& t : tracks) {
    if (!t.confirmed) continue;
    const ObjectClass c = t.objectClass();
    const GrowingHmm* hmm = model(c);
    if (!usable(hmm) || t.trajectory.empty()) {
      filters_.erase(t.id);  // standing, or nothing to filter with
      continue;
    }
    auto it = filters_.find(t.id);
    if (it == filters_.end() || it->second.object_class != c || it->second.trajectory_start != t.trajectory.front().t) {
      // A new object, or a new trajectory of it: a fresh belief.
      MotionFilterConfig fc = config_.filter;
      fc.seed = config_.filter.seed + t.id;
      Follow f{c, t.trajectory.front().t, t.time, 0, std::make_unique<MotionFilter>(hmm->model(), fc), {}};
      it = filters_.insert_or_assign(t.id, std::move(f)).first;
    }
    Follow& f = it->second;
    bool changed = false;
    if (f.filter->sharedModel() != hmm->model()) {
      f.filter->rebase(hmm->model());  // learnt meanwhile
      changed = true;
    }
    if (t.time >= f.next_step) {
      f.filter->observe(t.position());
      f.last_step = t.time;
      // Steps stay on their grid unless the track fell a whole step behind.
      f.next_step = t.time - f.next_step < step ? f.next_step + step : t.time + step;
      changed = true;
    }
    // Forecasts go out ten times a second, the belief changes twice: the
    // prediction is made when it does.
    if (changed) f.ahead = predictMotion(*f.filter, config_.prediction);
  }
}

std::optional<MotionForecast> MotionPatterns::forecast(const Track& track) const {
  const auto it = filters_.find(track.id);
  if (it == filters_.end() || it->second.filter->observations().empty()) return std::nullopt;
  const Follow& f = it->second;
  MotionForecast out;
  const double track_spread2 = track.P.topLeftCorner<2, 2>().trace();
  const auto& ahead = f.ahead;
  for (std::size_t k = 0; k < ahead.size(); ++k) {
    out.prediction.push_back({f.last_step + fromSeconds(config_.prediction.step_s * static_cast<double>(k + 1)),
                              ahead[k].mean, std::sqrt(ahead[k].spread * ahead[k].spread + track_spread2)});
  }
  const auto p = f.filter->goalProbabilities();
  const MotionModel& m = f.filter->model();
  for (std::size_t g = 0; g < p.size(); ++g) {
    if (p[g] >= 0.01) out.goals.emplace_back(m.goal_ids[g], std::min(1.0, p[g]));  // sums of shares can overshoot by an ulp
  }
  std::sort(out.goals.begin(), out.goals.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  return out;
}

std::expected<void, std::string> MotionPatterns::save(const std::filesystem::path& file) const {
  proto::MotionPatternsRecord r;
  r.set_version(1);
  *r.mutable_pedestrians() = toRecord(pedestrians_);
  *r.mutable_vehicles() = toRecord(vehicles_);
  return writeDurably(file, r.SerializeAsString());
}

std::expected<void, std::string> MotionPatterns::load(const std::filesystem::path& file) {
  const auto bytes = readAll(file);
  if (!bytes) return std::unexpected(bytes.error());
  proto::MotionPatternsRecord r;
  if (!r.ParseFromString(*bytes)) return std::unexpected(fmt::format("{}: not a MotionPatternsRecord (corrupt?)", file.string()));
  if (r.version() != 1) return std::unexpected(fmt::format("{}: version {}, this server reads version 1", file.string(), r.version()));
  GrowingHmm pedestrians(config_.model), vehicles(config_.model);
  if (auto ok = restoreFromRecord(r.pedestrians(), pedestrians); !ok) {
    return std::unexpected(fmt::format("{}: pedestrians: {}", file.string(), ok.error()));
  }
  if (auto ok = restoreFromRecord(r.vehicles(), vehicles); !ok) {
    return std::unexpected(fmt::format("{}: vehicles: {}", file.string(), ok.error()));
  }
  pedestrians_ = std::move(pedestrians);
  vehicles_ = std::move(vehicles);
  filters_.clear();
  return {};
}

}  // namespace avp::parking
