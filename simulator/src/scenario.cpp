#include "avp/sim/scenario.hpp"

#include <cmath>
#include <numbers>
#include <set>

#include <fmt/format.h>

#include "avp/util/text_proto.hpp"
#include "proto/scenario.pb.h"

namespace avp::sim {

namespace {

std::expected<Scenario, std::string> build(std::expected<void, std::string> parsed, const proto::Scenario& s,
                                           const google::protobuf::TextFormat::ParseInfoTree& tree,
                                           std::string_view source, const Premises& premises) {
  if (!parsed) return std::unexpected(parsed.error());
  const TextLocations loc(&tree, proto::Scenario::descriptor());
  std::vector<std::string> errors;
  const auto error = [&](SourceLocation where, const std::string& object, const std::string& message) {
    errors.push_back(fmt::format("{}:{}: error: {}: {}", source, where.line, object, message));
  };
  Scenario out;
  std::set<std::string> ids;
  for (int i = 0; i < s.actor_size(); ++i) {
    const auto& a = s.actor(i);
    const SourceLocation where = loc.of("actor", i);
    const std::string object = a.id().empty() ? fmt::format("actor #{}", i + 1) : fmt::format("actor '{}'", a.id());
    if (a.id().empty()) error(where, object, "has no id");
    if (!ids.insert(a.id()).second) error(where, object, "duplicate id");
    if (a.waypoint_size() == 0) error(where, object, "needs at least one waypoint");
    if (!(a.length() > 0 && a.width() > 0 && a.radius() > 0) || !std::isfinite(a.length() + a.width() + a.radius())) {
      error(where, object, "length, width and radius must be finite and positive");
    }
    std::vector<ScriptedActor::Waypoint> waypoints;
    for (int k = 0; k < a.waypoint_size(); ++k) {
      const auto& w = a.waypoint(k);
      const SourceLocation wl = loc.nested("actor", i).of("waypoint", k);
      const std::string wobject = fmt::format("{} waypoint #{}", object, k + 1);
      if (!w.has_t_s() || !w.has_x() || !w.has_y()) {
        error(wl, wobject, "needs t_s, x and y");
        continue;
      }
      if (!std::isfinite(w.t_s()) || !std::isfinite(w.x()) || !std::isfinite(w.y()) ||
          !std::isfinite(w.heading_deg())) {
        error(wl, wobject, "every number must be finite");
        continue;
      }
      if (!premises.bounds.contains(Vec2(w.x(), w.y()))) {
        error(wl, wobject, fmt::format("({}, {}) is outside the premises", w.x(), w.y()));
      }
      const TimeNs t = fromSeconds(w.t_s());
      if (!waypoints.empty() && t <= waypoints.back().t) error(wl, wobject, "times must increase strictly");
      std::optional<double> heading;
      if (w.has_heading_deg()) heading = w.heading_deg() * std::numbers::pi / 180.0;
      waypoints.push_back({t, Vec2(w.x(), w.y()), heading});
    }
    if (errors.empty()) {
      const auto kind = a.kind() == proto::ACTOR_KIND_CAR ? ScriptedActor::Kind::kCar : ScriptedActor::Kind::kPedestrian;
      out.actors.emplace_back(a.id(), kind, std::move(waypoints), a.length(), a.width(), a.radius());
    }
  }
  for (int i = 0; i < s.parked_place_size(); ++i) {
    if (premises.findPlace(s.parked_place(i)) == nullptr) {
      error(loc.of("parked_place", i), fmt::format("parked_place '{}'", s.parked_place(i)), "no such place in the map");
    }
    out.parked_places.push_back(s.parked_place(i));
  }
  if (s.has_ego()) {
    const auto& e = s.ego();
    const SourceLocation where = loc.of("ego");
    constexpr double kDeg = std::numbers::pi / 180.0;
    if (!e.has_x() || !e.has_y() || !e.has_heading_deg()) error(where, "ego", "needs x, y and heading_deg");
    if (!std::isfinite(e.x() + e.y() + e.heading_deg() + e.speed() + e.goal_x() + e.goal_y() + e.goal_heading_deg() +
                       e.time_limit_s()) ||
        !(e.time_limit_s() > 0.0)) {
      error(where, "ego", "every number must be finite, and the time limit positive");
    } else if (!premises.bounds.contains(Vec2(e.x(), e.y()))) {
      error(where, "ego", fmt::format("start ({}, {}) is outside the premises", e.x(), e.y()));
    }
    EgoTask task{e.description(), {e.x(), e.y(), e.heading_deg() * kDeg, e.speed(), 0.0}, e.goal_place(),
                 Pose2(e.goal_x(), e.goal_y(), e.goal_heading_deg() * kDeg), e.time_limit_s()};
    if (!e.goal_place().empty()) {
      if (premises.findPlace(e.goal_place()) == nullptr) {
        error(where, "ego", fmt::format("goal_place '{}': no such place in the map", e.goal_place()));
      }
    } else if (!e.has_goal_x() || !e.has_goal_y()) {
      error(where, "ego", "needs goal_place, or goal_x and goal_y");
    } else if (!premises.bounds.contains(task.goal_pose.translation())) {
      error(where, "ego", fmt::format("goal ({}, {}) is outside the premises", e.goal_x(), e.goal_y()));
    }
    out.ego = task;
  }
  if (!errors.empty()) {
    std::string all;
    for (const auto& e : errors) all += (all.empty() ? "" : "\n") + e;
    return std::unexpected(all);
  }
  return out;
}

}  // namespace

std::expected<Scenario, std::string> loadScenarioFile(const std::filesystem::path& path, const Premises& premises) {
  proto::Scenario s;
  google::protobuf::TextFormat::ParseInfoTree tree;
  auto parsed = parseTextProtoFile(path, s, &tree);
  return build(std::move(parsed), s, tree, path.string(), premises);
}

std::expected<Scenario, std::string> loadScenarioText(std::string_view text, std::string_view source,
                                                      const Premises& premises) {
  proto::Scenario s;
  google::protobuf::TextFormat::ParseInfoTree tree;
  auto parsed = parseTextProto(text, source, s, &tree);
  return build(std::move(parsed), s, tree, source, premises);
}

}  // namespace avp::sim
