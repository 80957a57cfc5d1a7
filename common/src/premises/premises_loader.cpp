#include "avp/premises/premises_loader.hpp"

#include <fmt/format.h>

#include "premises_conversion.hpp"

namespace avp {

std::string MapError::format() const {
  if (!parse_error.empty()) return parse_error;
  std::string out;
  for (const auto& d : diagnostics) {
    if (d.location.line > 0) {
      out += fmt::format("{}:{}: error: {}: {}\n", source, d.location.line, d.object, d.message);
    } else {
      out += fmt::format("{}: error: {}: {}\n", source, d.object, d.message);
    }
  }
  if (!out.empty()) out.pop_back();
  return out;
}

Premises toPremises(const proto::Premises& map) {
  Premises out;
  out.id = map.id();
  out.name = map.name();
  const auto& b = map.bounds();
  out.bounds = Eigen::AlignedBox2d(Vec2(b.min_x(), b.min_y()), Vec2(b.max_x(), b.max_y()));
  for (const auto& p : map.place()) out.places.push_back(toPlace(p));
  out.lane_graph = toLaneGraph(map);
  for (const auto& o : map.obstacle()) out.obstacles.push_back(toObstacle(o));
  for (const auto& w : map.wall()) out.walls.push_back(toWall(w));
  out.drop_off = toZone(map.drop_off());
  out.pick_up = toZone(map.pick_up());
  for (const auto& e : map.pedestrian_exit()) {
    out.exits.push_back({e.id(), static_cast<ExitKind>(e.kind()), toVec2(e.position())});
  }
  for (const auto& w : map.walkable()) out.walkable.push_back({w.id(), toPolygon(w.area())});
  for (const auto& c : map.crossing()) out.crossings.push_back({c.id(), toPolygon(c.area())});
  for (const auto& s : map.sensor()) {
    out.sensors.push_back({s.id(), toPose2(s.pose()), toPolygon(s.coverage()), s.rate_hz(), s.position_sigma_m(),
                           s.detection_probability(), s.false_alarm_rate_hz(), s.latency_s()});
  }
  return out;
}

namespace {

std::expected<Premises, MapError> finishLoad(std::expected<void, std::string> parsed, const proto::Premises& map,
                                             const google::protobuf::TextFormat::ParseInfoTree& tree,
                                             std::string_view source_name) {
  MapError error{std::string(source_name), {}, {}};
  if (!parsed) {
    error.parse_error = parsed.error();
    return std::unexpected(std::move(error));
  }
  error.diagnostics = validatePremises(map, TextLocations(&tree, proto::Premises::descriptor()));
  if (!error.diagnostics.empty()) return std::unexpected(std::move(error));
  return toPremises(map);
}

}  // namespace

std::expected<Premises, MapError> loadPremisesFile(const std::filesystem::path& path) {
  proto::Premises map;
  google::protobuf::TextFormat::ParseInfoTree tree;
  auto parsed = parseTextProtoFile(path, map, &tree);
  return finishLoad(std::move(parsed), map, tree, path.string());
}

std::expected<Premises, MapError> loadPremisesText(std::string_view text, std::string_view source_name) {
  proto::Premises map;
  google::protobuf::TextFormat::ParseInfoTree tree;
  auto parsed = parseTextProto(text, source_name, map, &tree);
  return finishLoad(std::move(parsed), map, tree, source_name);
}

}  // namespace avp
