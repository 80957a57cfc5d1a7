// Semantic checks of a parsed map. Each finding names the object and the line
// it was written on, so that the author can go straight to it.
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <set>

#include "avp/premises/premises_loader.hpp"
#include "premises_conversion.hpp"
#include "proto/premises.pb.h"

namespace avp {

namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;

// Shapes may touch (places side by side share a line); less than this much
// interpenetration is taken as rounding in the file.
constexpr double kOverlapTolerance = 0.01;  // m

std::string describe(std::string_view kind, const std::string& id, int index) {
  if (id.empty()) return fmt::format("{} #{}", kind, index + 1);
  return fmt::format("{} '{}'", kind, id);
}

class Validator {
 public:
  Validator(const proto::Premises& map, const TextLocations& locations) : map_(map), loc_(locations) {}

  std::vector<MapDiagnostic> run() {
    checkAllFinite();
    if (!diagnostics_.empty()) return std::move(diagnostics_);  // geometry on NaN only adds noise
    checkHeader();
    checkDuplicateIds();
    checkLaneGraph();
    checkPlaces();
    checkObstaclesAndWalls();
    checkZones();
    checkPedestrianSpace();
    checkSensors();
    if (diagnostics_.empty()) checkOverlaps();
    if (diagnostics_.empty()) checkReachability();
    return std::move(diagnostics_);
  }

 private:
  void error(SourceLocation where, std::string object, std::string message) {
    diagnostics_.push_back({where, std::move(object), std::move(message)});
  }

  // ------------------------------------------------------------ finiteness
  void checkAllFinite() {
    const auto* reflection = map_.GetReflection();
    std::vector<const FieldDescriptor*> fields;
    reflection->ListFields(map_, &fields);
    for (const FieldDescriptor* field : fields) {
      if (field->message_type() == nullptr) continue;
      const int count = field->is_repeated() ? reflection->FieldSize(map_, field) : 1;
      for (int i = 0; i < count; ++i) {
        const Message& item =
            field->is_repeated() ? reflection->GetRepeatedMessage(map_, field, i) : reflection->GetMessage(map_, field);
        const auto* id_field = item.GetDescriptor()->FindFieldByName("id");
        const std::string id = id_field != nullptr ? item.GetReflection()->GetString(item, id_field) : "";
        const int index = field->is_repeated() ? i : -1;
        walkFinite(item, loc_.nested(field->name(), index), describe(field->name(), id, i), "");
      }
    }
  }

  void walkFinite(const Message& message, const TextLocations& locations, const std::string& object,
                  const std::string& path) {
    const auto* reflection = message.GetReflection();
    std::vector<const FieldDescriptor*> fields;
    reflection->ListFields(message, &fields);
    for (const FieldDescriptor* field : fields) {
      const std::string name = path.empty() ? field->name() : path + "." + field->name();
      const int count = field->is_repeated() ? reflection->FieldSize(message, field) : 1;
      for (int i = 0; i < count; ++i) {
        const int index = field->is_repeated() ? i : -1;
        if (field->cpp_type() == FieldDescriptor::CPPTYPE_DOUBLE) {
          const double v = field->is_repeated() ? reflection->GetRepeatedDouble(message, field, i)
                                                : reflection->GetDouble(message, field);
          if (!std::isfinite(v)) error(locations.of(field->name(), index), object, fmt::format("{} is {}, must be a finite number", name, v));
        } else if (field->message_type() != nullptr) {
          const Message& child = field->is_repeated() ? reflection->GetRepeatedMessage(message, field, i)
                                                      : reflection->GetMessage(message, field);
          const std::string child_path = field->is_repeated() ? fmt::format("{}[{}]", name, i) : name;
          walkFinite(child, locations.nested(field->name(), index), object, child_path);
        }
      }
    }
  }

  // ------------------------------------------------------------ helpers
  bool inBounds(const Vec2& p) const {
    constexpr double kEps = 1e-9;
    return p.x() >= bounds_.min().x() - kEps && p.x() <= bounds_.max().x() + kEps &&
           p.y() >= bounds_.min().y() - kEps && p.y() <= bounds_.max().y() + kEps;
  }

  std::string boundsText() const {
    return fmt::format("[{}, {}] x [{}, {}]", bounds_.min().x(), bounds_.max().x(), bounds_.min().y(),
                       bounds_.max().y());
  }

  // Reports the first vertex outside the bounds; true when all are inside.
  template <typename Points>
  bool requireInBounds(const Points& points, SourceLocation where, const std::string& object,
                       std::string_view what) {
    if (!has_bounds_) return true;
    for (const Vec2& p : points) {
      if (!inBounds(p)) {
        error(where, object,
              fmt::format("{} reaches ({:.3f}, {:.3f}), outside the bounds {}", what, p.x(), p.y(), boundsText()));
        return false;
      }
    }
    return true;
  }

  bool requirePositive(double value, SourceLocation where, const std::string& object, std::string_view field) {
    if (value > 0.0) return true;
    error(where, object, fmt::format("{} must be positive, got {}", field, value));
    return false;
  }

  bool requireBox(const proto::Box& box, const TextLocations& locations, const std::string& object,
                  std::string_view what) {
    bool ok = true;
    if (!box.has_pose()) {
      error(locations.of("pose"), object, fmt::format("{} has no pose", what));
      ok = false;
    }
    if (!box.has_length() || !box.has_width()) {
      error(locations.of(box.has_length() ? "width" : "length"), object,
            fmt::format("{} needs both length and width", what));
      return false;
    }
    ok = requirePositive(box.length(), locations.of("length"), object, fmt::format("{} length", what)) && ok;
    ok = requirePositive(box.width(), locations.of("width"), object, fmt::format("{} width", what)) && ok;
    return ok;
  }

  bool requirePolygon(const proto::Polygon& polygon, SourceLocation where, const std::string& object,
                      std::string_view what) {
    if (polygon.point_size() < 3) {
      error(where, object, fmt::format("{} needs at least 3 points, has {}", what, polygon.point_size()));
      return false;
    }
    if (!toPolygon(polygon).isSimple()) {
      error(where, object, fmt::format("{} is not a simple polygon (its edges cross or it has no area)", what));
      return false;
    }
    return true;
  }

  void requireKnownNode(const std::string& node, SourceLocation where, const std::string& object,
                        std::string_view role) {
    if (node.empty()) {
      error(where, object, fmt::format("has no {}", role));
    } else if (!node_ids_.contains(node)) {
      error(where, object, fmt::format("{} '{}' is not a lane_node of this map", role, node));
    }
  }

  // ------------------------------------------------------------ checks
  void checkHeader() {
    if (map_.id().empty()) error(loc_.of("id"), "premises", "has no id (the parking_id of the protocol)");
    if (!map_.has_bounds()) {
      error({}, "premises", "has no bounds");
      return;
    }
    const auto& b = map_.bounds();
    if (!b.has_min_x() || !b.has_min_y() || !b.has_max_x() || !b.has_max_y()) {
      error(loc_.of("bounds"), "bounds", "needs min_x, min_y, max_x and max_y");
      return;
    }
    if (b.min_x() >= b.max_x() || b.min_y() >= b.max_y()) {
      error(loc_.of("bounds"), "bounds", "min_x must be below max_x and min_y below max_y");
      return;
    }
    bounds_ = Eigen::AlignedBox2d(Vec2(b.min_x(), b.min_y()), Vec2(b.max_x(), b.max_y()));
    has_bounds_ = true;
  }

  template <typename Repeated>
  void checkUnique(const Repeated& items, std::string_view kind) {
    std::map<std::string, int> first_line;
    for (int i = 0; i < items.size(); ++i) {
      const std::string& id = items.Get(i).id();
      const SourceLocation where = loc_.of(kind, i);
      if (id.empty()) {
        error(where, describe(kind, id, i), "has no id");
        continue;
      }
      const auto [it, inserted] = first_line.emplace(id, where.line);
      if (!inserted) {
        error(where, describe(kind, id, i), fmt::format("duplicate id: already used by the {} on line {}", kind, it->second));
      }
    }
  }

  void checkDuplicateIds() {
    checkUnique(map_.place(), "place");
    checkUnique(map_.lane_node(), "lane_node");
    checkUnique(map_.obstacle(), "obstacle");
    checkUnique(map_.wall(), "wall");
    checkUnique(map_.pedestrian_exit(), "pedestrian_exit");
    checkUnique(map_.walkable(), "walkable");
    checkUnique(map_.crossing(), "crossing");
    checkUnique(map_.sensor(), "sensor");
    for (const auto& n : map_.lane_node()) node_ids_.insert(n.id());
  }

  void checkLaneGraph() {
    for (int i = 0; i < map_.lane_node_size(); ++i) {
      const auto& n = map_.lane_node(i);
      const std::string object = describe("lane_node", n.id(), i);
      if (!n.has_position()) {
        error(loc_.of("lane_node", i), object, "has no position");
        continue;
      }
      requireInBounds(std::array{toVec2(n.position())}, loc_.of("lane_node", i), object, "position");
    }
    std::set<std::pair<std::string, std::string>> directed;
    for (int i = 0; i < map_.lane_edge_size(); ++i) {
      const auto& e = map_.lane_edge(i);
      const SourceLocation where = loc_.of("lane_edge", i);
      const std::string object = fmt::format("lane_edge #{} ({} -> {})", i + 1, e.from(), e.to());
      requireKnownNode(e.from(), where, object, "from node");
      requireKnownNode(e.to(), where, object, "to node");
      if (!e.from().empty() && e.from() == e.to()) error(where, object, "starts and ends at the same node");
      requirePositive(e.speed_limit_mps(), where, object, "speed_limit_mps");
      requirePositive(e.width(), where, object, "width");
      const bool fresh = directed.emplace(e.from(), e.to()).second;
      const bool fresh_back = !e.bidirectional() || directed.emplace(e.to(), e.from()).second;
      if (!fresh || !fresh_back) error(where, object, "duplicates another lane_edge between the same nodes");
    }
    for (int i = 0; i < map_.turn_restriction_size(); ++i) {
      const auto& r = map_.turn_restriction(i);
      const SourceLocation where = loc_.of("turn_restriction", i);
      const std::string object = fmt::format("turn_restriction #{} ({} -> {} -> {})", i + 1, r.from(), r.via(), r.to());
      requireKnownNode(r.from(), where, object, "from node");
      requireKnownNode(r.via(), where, object, "via node");
      requireKnownNode(r.to(), where, object, "to node");
      if (!directed.contains({r.from(), r.via()}) || !directed.contains({r.via(), r.to()})) {
        error(where, object, "names a manoeuvre that no pair of lane edges allows");
      }
    }
  }

  void checkPlaces() {
    for (int i = 0; i < map_.place_size(); ++i) {
      const auto& p = map_.place(i);
      const SourceLocation where = loc_.of("place", i);
      const std::string object = describe("place", p.id(), i);
      requireKnownNode(p.approach_node(), where, object, "approach_node");
      bool ok = requirePositive(p.length(), where, object, "length");
      ok = requirePositive(p.width(), where, object, "width") && ok;
      if (!p.has_pose()) {
        error(where, object, "has no pose");
        continue;
      }
      if (ok) requireInBounds(toPlace(p).footprint().corners(), where, object, "footprint");
    }
  }

  void checkObstaclesAndWalls() {
    for (int i = 0; i < map_.obstacle_size(); ++i) {
      const auto& o = map_.obstacle(i);
      const SourceLocation where = loc_.of("obstacle", i);
      const std::string object = describe("obstacle", o.id(), i);
      bool ok = false;
      if (o.has_box()) {
        ok = requireBox(o.box(), loc_.nested("obstacle", i).nested("box"), object, "box");
      } else if (o.has_polygon()) {
        ok = requirePolygon(o.polygon(), where, object, "polygon");
      } else {
        error(where, object, "needs a box or a polygon");
      }
      if (ok) requireInBounds(toObstacle(o).shape.vertices(), where, object, "shape");
    }
    for (int i = 0; i < map_.wall_size(); ++i) {
      const auto& w = map_.wall(i);
      const SourceLocation where = loc_.of("wall", i);
      const std::string object = describe("wall", w.id(), i);
      if (w.line().point_size() < 2) {
        error(where, object, fmt::format("line needs at least 2 points, has {}", w.line().point_size()));
        continue;
      }
      if (!requirePositive(w.thickness(), where, object, "thickness")) continue;
      std::vector<Vec2> points;
      for (const auto& p : w.line().point()) points.push_back(toVec2(p));
      requireInBounds(points, where, object, "line");
    }
  }

  void checkZone(bool present, const proto::Zone& zone, std::string_view kind) {
    const SourceLocation where = loc_.of(kind);
    const std::string object = describe(kind, zone.id(), 0);
    if (!present) {
      error({}, std::string(kind), "is missing: every car park needs a drop-off and a pick-up zone");
      return;
    }
    requireKnownNode(zone.lane_node(), where, object, "lane_node");
    if (!zone.has_area()) {
      error(where, object, "has no area");
      return;
    }
    if (requireBox(zone.area(), loc_.nested(kind).nested("area"), object, "area")) {
      requireInBounds(toBox(zone.area()).corners(), where, object, "area");
    }
  }

  void checkZones() {
    checkZone(map_.has_drop_off(), map_.drop_off(), "drop_off");
    checkZone(map_.has_pick_up(), map_.pick_up(), "pick_up");
  }

  void checkPedestrianSpace() {
    for (int i = 0; i < map_.pedestrian_exit_size(); ++i) {
      const auto& e = map_.pedestrian_exit(i);
      const SourceLocation where = loc_.of("pedestrian_exit", i);
      const std::string object = describe("pedestrian_exit", e.id(), i);
      if (!e.has_position()) {
        error(where, object, "has no position");
        continue;
      }
      requireInBounds(std::array{toVec2(e.position())}, where, object, "position");
    }
    const auto areas = [&](const auto& items, std::string_view kind) {
      for (int i = 0; i < items.size(); ++i) {
        const SourceLocation where = loc_.of(kind, i);
        const std::string object = describe(kind, items.Get(i).id(), i);
        if (requirePolygon(items.Get(i).area(), where, object, "area")) {
          requireInBounds(toPolygon(items.Get(i).area()).vertices(), where, object, "area");
        }
      }
    };
    areas(map_.walkable(), "walkable");
    areas(map_.crossing(), "crossing");
  }

  void checkSensors() {
    for (int i = 0; i < map_.sensor_size(); ++i) {
      const auto& s = map_.sensor(i);
      const SourceLocation where = loc_.of("sensor", i);
      const std::string object = describe("sensor", s.id(), i);
      if (!s.has_pose()) error(where, object, "has no pose");
      if (requirePolygon(s.coverage(), where, object, "coverage")) {
        requireInBounds(toPolygon(s.coverage()).vertices(), where, object, "coverage");
      }
      requirePositive(s.rate_hz(), where, object, "rate_hz");
      requirePositive(s.position_sigma_m(), where, object, "position_sigma_m");
      if (!(s.detection_probability() > 0.0 && s.detection_probability() <= 1.0)) {
        error(where, object, fmt::format("detection_probability must be in (0, 1], got {}", s.detection_probability()));
      }
      if (s.false_alarm_rate_hz() < 0.0) error(where, object, "false_alarm_rate_hz must not be negative");
      if (s.latency_s() < 0.0) error(where, object, "latency_s must not be negative");
    }
  }

  void checkOverlaps() {
    struct Solid {
      std::string object;
      SourceLocation where;
      Polygon shape;
    };
    std::vector<Solid> places;
    for (int i = 0; i < map_.place_size(); ++i) {
      const auto& p = map_.place(i);
      places.push_back({describe("place", p.id(), i), loc_.of("place", i),
                        toPlace(p).footprint().shrunk(kOverlapTolerance).toPolygon()});
    }
    std::vector<Solid> solids;
    for (int i = 0; i < map_.obstacle_size(); ++i) {
      solids.push_back({describe("obstacle", map_.obstacle(i).id(), i), loc_.of("obstacle", i),
                        toObstacle(map_.obstacle(i)).shape});
    }
    for (int i = 0; i < map_.wall_size(); ++i) {
      for (const OrientedBox& segment : toWall(map_.wall(i)).segments()) {
        solids.push_back({describe("wall", map_.wall(i).id(), i), loc_.of("wall", i), segment.toPolygon()});
      }
    }
    for (std::size_t a = 0; a < places.size(); ++a) {
      for (std::size_t b = a + 1; b < places.size(); ++b) {
        if (places[a].shape.intersects(places[b].shape)) {
          error(places[b].where, places[b].object,
                fmt::format("overlaps {} (line {})", places[a].object, places[a].where.line));
        }
      }
      for (const Solid& s : solids) {
        if (places[a].shape.intersects(s.shape)) {
          error(places[a].where, places[a].object, fmt::format("overlaps {} (line {})", s.object, s.where.line));
          break;
        }
      }
    }
  }

  void checkReachability() {
    const LaneGraph graph = toLaneGraph(map_);
    const auto drop_off = graph.nodeIndex(map_.drop_off().lane_node());
    const auto pick_up = graph.nodeIndex(map_.pick_up().lane_node());
    const std::vector<bool> from_drop_off = graph.reachableFrom(*drop_off);
    std::map<std::size_t, bool> pick_up_reachable;  // per approach node, computed once
    for (int i = 0; i < map_.place_size(); ++i) {
      const auto& p = map_.place(i);
      const std::size_t node = *graph.nodeIndex(p.approach_node());
      const std::string object = describe("place", p.id(), i);
      if (!from_drop_off[node]) {
        error(loc_.of("place", i), object,
              fmt::format("its approach_node '{}' cannot be reached from the drop-off zone's lane node '{}' "
                          "(check edge directions and turn restrictions)",
                          p.approach_node(), map_.drop_off().lane_node()));
        continue;
      }
      auto [it, fresh] = pick_up_reachable.emplace(node, false);
      if (fresh) it->second = graph.reachableFrom(node)[*pick_up];
      if (!it->second) {
        error(loc_.of("place", i), object,
              fmt::format("the pick-up zone's lane node '{}' cannot be reached from its approach_node '{}'",
                          map_.pick_up().lane_node(), p.approach_node()));
      }
    }
  }

  const proto::Premises& map_;
  const TextLocations& loc_;
  std::vector<MapDiagnostic> diagnostics_;
  std::set<std::string> node_ids_;
  Eigen::AlignedBox2d bounds_;
  bool has_bounds_ = false;
};

}  // namespace

std::vector<MapDiagnostic> validatePremises(const proto::Premises& map, const TextLocations& locations) {
  return Validator(map, locations).run();
}

}  // namespace avp
