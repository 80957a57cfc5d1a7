#include "avp/car/blind_spot_memory.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace avp::car {

bool seenFree(const LaserObservation& scan, const Vec2& q, double beyond_m) {
  if (scan.ranges.empty() || !(scan.angle_increment > 0.0)) return false;
  const Vec2 local = scan.sensor.inverseTransformPoint(q);
  const double range = local.norm();
  if (range + beyond_m >= scan.range_max) return false;
  const double at = (std::atan2(local.y(), local.x()) - scan.angle_min) / scan.angle_increment;
  const long last = static_cast<long>(scan.ranges.size()) - 1;
  if (at < -0.5 || at > static_cast<double>(last) + 0.5) return false;  // outside the field of view
  const long lo = std::clamp(static_cast<long>(std::floor(at)), 0L, last), hi = std::min(lo + 1, last);
  for (const long i : {lo, hi}) {
    const double r = scan.ranges[static_cast<std::size_t>(i)];
    if (!(r > range + beyond_m)) return false;  // NaN or short: not seen through
  }
  return true;
}

bool BlindSpotMemory::wasPerson(const std::string& id, double t) const {
  const auto it = persons_.find(id);
  return it != persons_.end() && t - it->second <= config_.person_memory_s;
}

std::vector<PredictedObstacle> BlindSpotMemory::update(double t, const std::vector<Sighting>& people,
                                                       const std::vector<Vec2>& others, const OrientedBox& body,
                                                       const LaserObservation* scan) {
  // Where a coasting track puts a person is a guess, not a sighting.
  std::vector<Sighting> seen;
  std::copy_if(people.begin(), people.end(), std::back_inserter(seen),
               [&](const Sighting& s) { return s.spread <= config_.seen_spread_m; });
  const auto seen_near = [&](const Vec2& p) {
    const auto within = [&](const Vec2& q) { return (q - p).norm() < config_.rematch_m; };
    return std::any_of(seen.begin(), seen.end(), [&](const Sighting& s) { return within(s.position); }) ||
           std::any_of(others.begin(), others.end(), within);
  };
  // (Track ids are unique: at most one sighting each.)
  const auto sighting_of = [&](const std::string& id) -> const Sighting* {
    const auto it = std::find_if(seen.begin(), seen.end(), [&](const Sighting& s) { return s.id == id; });
    return it == seen.end() ? nullptr : &*it;
  };
  const auto seen_gone = [&](const Vec2& p) { return scan != nullptr && seenFree(*scan, p, config_.seen_free_beyond_m); };
  // Their own track seen again where they could have walked to since: a
  // coasting track's gate is metres wide, and one that took another
  // walker's detection is seen far from where this one stands.
  const auto walked_on = [&](const Held& h) {
    const Sighting* s = sighting_of(h.id);
    const double reach = config_.rematch_m + config_.walking_speed_mps * (t - h.since);
    return s != nullptr && (s->position - h.position).norm() <= reach;
  };
  std::erase_if(held_, [&](const Held& h) {
    return t - h.since > config_.hold_s || walked_on(h) || seen_near(h.position) || seen_gone(h.position);
  });
  for (const Sighting& before : near_) {
    if (sighting_of(before.id) == nullptr && !seen_near(before.position) && !seen_gone(before.position)) {
      held_.push_back({before.id, before.position, t});
    }
  }
  near_.clear();
  std::erase_if(persons_, [&](const auto& kv) { return t - kv.second > config_.person_memory_s; });
  for (const Sighting& s : people) {
    if (s.by_vote) persons_[s.id] = t;
  }
  const OrientedBox near_body = body.shrunk(-config_.near_m);
  for (const Sighting& s : seen) {
    if (near_body.contains(s.position)) near_.push_back(s);
  }
  std::vector<PredictedObstacle> out;
  for (const Held& h : held_) {
    PredictedObstacle p;
    p.id = "remembered-" + h.id;
    p.body = DiscCover::ofDisc(config_.radius_m);
    p.since = t;
    p.spread = config_.spread_m;
    p.path.push_back({t, Pose2(h.position.x(), h.position.y(), 0.0)});
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace avp::car
