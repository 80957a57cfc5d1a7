// IDL <-> domain for the premises model the server gives every car.
#include <unordered_set>

#include <fmt/format.h>

#include "avp/dds/conversion.hpp"
#include "idl_values.hpp"
#include "message_check.hpp"

namespace avp::dds {

static_assert(avp_msg::PLACE_KIND_EV == static_cast<int>(PlaceKind::kEv));
static_assert(avp_msg::OBSTACLE_KIND_FIXTURE == static_cast<int>(ObstacleKind::kFixture));
static_assert(avp_msg::EXIT_KIND_STAIRS == static_cast<int>(ExitKind::kStairs));

namespace {

avp_msg::Polygon toIdlPolygon(const Polygon& polygon) {
  avp_msg::Polygon out;
  for (const Vec2& v : polygon.vertices()) out.points().push_back(toIdl(v));
  return out;
}

Polygon fromIdlPolygon(const std::vector<avp_msg::Vec2>& points) {
  std::vector<Vec2> out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back(fromIdl(p));
  return Polygon(std::move(out));
}

avp_msg::Zone toIdlZone(const Zone& zone) {
  avp_msg::Zone out;
  out.id(zone.id);
  out.area(toIdl(zone.area));
  out.lane_node(zone.lane_node);
  return out;
}

// Checks of the premises against itself: its own bounds and lane nodes.
class PremisesCheck {
 public:
  PremisesCheck(const avp_msg::Premises& m, MessageCheck& check) : m_(m), check_(check) {
    for (const auto& n : m.lane_nodes()) nodes_.insert(n.id());
  }

  void point(const FieldName& field, const avp_msg::Vec2& p) {
    check_.finite(field.then("x"), p.x()).finite(field.then("y"), p.y());
    inBounds(field, p.x(), p.y());
  }

  void pose(const FieldName& field, const avp_msg::Pose2& p) {
    check_.finite(field.then("x"), p.x()).finite(field.then("y"), p.y()).finite(field.then("heading"), p.heading());
    inBounds(field, p.x(), p.y());
  }

  void box(const FieldName& field, const avp_msg::OrientedBox& b) {
    pose(field.then("pose"), b.pose());
    check_.positive(field.then("length"), b.length()).positive(field.then("width"), b.width());
  }

  void polyline(const FieldName& field, const std::vector<avp_msg::Vec2>& points, std::size_t min_points) {
    check_.size(field, points.size(), avp_msg::MAX_POLYGON_POINTS);
    if (check_.ok() && points.size() < min_points) {
      check_.fail(RejectReason::kInvalidValue,
                  fmt::format("{} has {} points, needs at least {}", field.str(), points.size(), min_points));
    }
    for (std::size_t i = 0; i < points.size() && check_.ok(); ++i) point(field.at(i), points[i]);
  }

  void node(const FieldName& field, const std::string& id) {
    check_.id(field, id);
    if (check_.ok() && !nodes_.contains(id)) {
      check_.fail(RejectReason::kUnknownId, fmt::format("{} '{}' is not a lane node", field.str(), id));
    }
  }

  void nodeIndex(const FieldName& field, std::uint32_t index) {
    if (check_.ok() && index >= m_.lane_nodes().size()) {
      check_.fail(RejectReason::kUnknownId,
                  fmt::format("{} is {}, there are {} lane nodes", field.str(), index, m_.lane_nodes().size()));
    }
  }

  void zone(const FieldName& field, const avp_msg::Zone& z) {
    check_.id(field.then("id"), z.id(), false);
    box(field.then("area"), z.area());
    node(field.then("lane_node"), z.lane_node());
  }

 private:
  void inBounds(const FieldName& field, double x, double y) {
    const auto& lo = m_.bounds_min();
    const auto& hi = m_.bounds_max();
    if (check_.ok() && (x < lo.x() || x > hi.x() || y < lo.y() || y > hi.y())) {
      check_.fail(RejectReason::kOutOfMap, fmt::format("{} ({:.2f}, {:.2f}) is outside the bounds", field.str(), x, y));
    }
  }

  const avp_msg::Premises& m_;
  MessageCheck& check_;
  std::unordered_set<std::string> nodes_;
};

}  // namespace

avp_msg::Premises toIdl(const Premises& p, TimeNs stamp) {
  avp_msg::Premises out;
  out.header(header(stamp));
  out.parking_id(p.id);
  out.name(p.name);
  out.bounds_min(toIdl(Vec2(p.bounds.min())));
  out.bounds_max(toIdl(Vec2(p.bounds.max())));
  for (const Place& place : p.places) {
    avp_msg::PlaceInfo info;
    info.id(place.id);
    info.pose(toIdl(place.pose));
    info.length(place.length);
    info.width(place.width);
    info.kind(enumCast<avp_msg::PlaceKind>(place.kind));
    info.approach_node(place.approach_node);
    out.places().push_back(std::move(info));
  }
  const LaneGraph& g = p.lane_graph;
  for (const auto& n : g.nodes()) {
    avp_msg::LaneNode node;
    node.id(n.id);
    node.position(toIdl(n.position));
    out.lane_nodes().push_back(std::move(node));
  }
  for (const auto& e : g.edges()) {
    avp_msg::LaneEdge edge;
    edge.from_node(static_cast<std::uint32_t>(e.from));
    edge.to_node(static_cast<std::uint32_t>(e.to));
    edge.speed_limit(e.speed_limit_mps);
    edge.width(e.width);
    out.lane_edges().push_back(edge);
  }
  for (const auto& r : g.turnRestrictions()) {
    avp_msg::TurnRestriction tr;
    tr.from_node(static_cast<std::uint32_t>(r.from));
    tr.via_node(static_cast<std::uint32_t>(r.via));
    tr.to_node(static_cast<std::uint32_t>(r.to));
    out.turn_restrictions().push_back(tr);
  }
  for (const Obstacle& o : p.obstacles) {
    avp_msg::StaticObstacle so;
    so.id(o.id);
    so.kind(enumCast<avp_msg::ObstacleKind>(o.kind));
    so.shape(toIdlPolygon(o.shape));
    so.is_box(o.box.has_value());
    if (o.box) so.box(toIdl(*o.box));
    out.obstacles().push_back(std::move(so));
  }
  for (const Wall& w : p.walls) {
    avp_msg::WallInfo wi;
    wi.id(w.id);
    for (const Vec2& v : w.line.points()) wi.line().push_back(toIdl(v));
    wi.thickness(w.thickness);
    out.walls().push_back(std::move(wi));
  }
  out.drop_off(toIdlZone(p.drop_off));
  out.pick_up(toIdlZone(p.pick_up));
  for (const auto& e : p.exits) {
    avp_msg::PedestrianExit pe;
    pe.id(e.id);
    pe.kind(enumCast<avp_msg::ExitKind>(e.kind));
    pe.position(toIdl(e.position));
    out.exits().push_back(std::move(pe));
  }
  const auto area = [&](const std::string& id, avp_msg::AreaKind kind, const Polygon& shape) {
    avp_msg::Area a;
    a.id(id);
    a.kind(kind);
    a.shape(toIdlPolygon(shape));
    out.areas().push_back(std::move(a));
  };
  for (const auto& w : p.walkable) area(w.id, avp_msg::AREA_KIND_WALKABLE, w.area);
  for (const auto& c : p.crossings) area(c.id, avp_msg::AREA_KIND_CROSSING, c.area);
  for (const auto& s : p.sensors) {
    avp_msg::SensorInfo si;
    si.id(s.id);
    si.pose(toIdl(s.pose));
    si.coverage(toIdlPolygon(s.coverage));
    si.rate_hz(s.rate_hz);
    si.position_sigma(s.position_sigma_m);
    si.detection_probability(s.detection_probability);
    si.false_alarm_rate_hz(s.false_alarm_rate_hz);
    si.latency(s.latency_s);
    out.sensors().push_back(std::move(si));
  }
  return out;
}

Validated<Premises> fromIdl(const avp_msg::Premises& m, const ValidationContext& context) {
  MessageCheck check("Premises", context);
  check.version(m.header())
      .id("parking_id", m.parking_id())
      .text("name", m.name())
      .finite("bounds_min.x", m.bounds_min().x())
      .finite("bounds_min.y", m.bounds_min().y())
      .finite("bounds_max.x", m.bounds_max().x())
      .finite("bounds_max.y", m.bounds_max().y())
      .size("places", m.places().size(), avp_msg::MAX_PLACES)
      .size("lane_nodes", m.lane_nodes().size(), avp_msg::MAX_LANE_NODES)
      .size("lane_edges", m.lane_edges().size(), avp_msg::MAX_LANE_EDGES)
      .size("turn_restrictions", m.turn_restrictions().size(), avp_msg::MAX_TURN_RESTRICTIONS)
      .size("obstacles", m.obstacles().size(), avp_msg::MAX_OBSTACLES)
      .size("walls", m.walls().size(), avp_msg::MAX_OBSTACLES)
      .size("exits", m.exits().size(), avp_msg::MAX_AREAS)
      .size("areas", m.areas().size(), avp_msg::MAX_AREAS)
      .size("sensors", m.sensors().size(), avp_msg::MAX_SENSORS);
  if (check.ok() && (m.bounds_min().x() >= m.bounds_max().x() || m.bounds_min().y() >= m.bounds_max().y())) {
    check.fail(RejectReason::kInvalidValue, "bounds_min is not below bounds_max");
  }
  PremisesCheck premises(m, check);
  for (std::size_t i = 0; i < m.lane_nodes().size() && check.ok(); ++i) {
    check.id(FieldName("lane_nodes", i).then("id"), m.lane_nodes()[i].id());
    premises.point(FieldName("lane_nodes", i).then("position"), m.lane_nodes()[i].position());
  }
  for (std::size_t i = 0; i < m.places().size() && check.ok(); ++i) {
    const auto& p = m.places()[i];
    const FieldName f("places", i);
    check.id(f.then("id"), p.id()).enumeration(f.then("kind"), p.kind(), avp_msg::PLACE_KIND_EV);
    premises.pose(f.then("pose"), p.pose());
    check.positive(f.then("length"), p.length()).positive(f.then("width"), p.width());
    premises.node(f.then("approach_node"), p.approach_node());
  }
  for (std::size_t i = 0; i < m.lane_edges().size() && check.ok(); ++i) {
    const auto& e = m.lane_edges()[i];
    const FieldName f("lane_edges", i);
    premises.nodeIndex(f.then("from_node"), e.from_node());
    premises.nodeIndex(f.then("to_node"), e.to_node());
    check.positive(f.then("speed_limit"), e.speed_limit()).positive(f.then("width"), e.width());
  }
  for (std::size_t i = 0; i < m.turn_restrictions().size() && check.ok(); ++i) {
    const auto& r = m.turn_restrictions()[i];
    const FieldName f("turn_restrictions", i);
    premises.nodeIndex(f.then("from_node"), r.from_node());
    premises.nodeIndex(f.then("via_node"), r.via_node());
    premises.nodeIndex(f.then("to_node"), r.to_node());
  }
  for (std::size_t i = 0; i < m.obstacles().size() && check.ok(); ++i) {
    const auto& o = m.obstacles()[i];
    const FieldName f("obstacles", i);
    check.id(f.then("id"), o.id()).enumeration(f.then("kind"), o.kind(), avp_msg::OBSTACLE_KIND_FIXTURE);
    premises.polyline(f.then("shape"), o.shape().points(), 3);
    if (o.is_box()) premises.box(f.then("box"), o.box());
  }
  for (std::size_t i = 0; i < m.walls().size() && check.ok(); ++i) {
    const auto& w = m.walls()[i];
    const FieldName f("walls", i);
    check.id(f.then("id"), w.id());
    premises.polyline(f.then("line"), w.line(), 2);
    check.positive(f.then("thickness"), w.thickness());
  }
  premises.zone("drop_off", m.drop_off());
  premises.zone("pick_up", m.pick_up());
  for (std::size_t i = 0; i < m.exits().size() && check.ok(); ++i) {
    const auto& e = m.exits()[i];
    check.id(FieldName("exits", i).then("id"), e.id())
        .enumeration(FieldName("exits", i).then("kind"), e.kind(), avp_msg::EXIT_KIND_STAIRS);
    premises.point(FieldName("exits", i).then("position"), e.position());
  }
  for (std::size_t i = 0; i < m.areas().size() && check.ok(); ++i) {
    const auto& a = m.areas()[i];
    check.id(FieldName("areas", i).then("id"), a.id())
        .enumeration(FieldName("areas", i).then("kind"), a.kind(), avp_msg::AREA_KIND_CROSSING);
    premises.polyline(FieldName("areas", i).then("shape"), a.shape().points(), 3);
  }
  for (std::size_t i = 0; i < m.sensors().size() && check.ok(); ++i) {
    const auto& s = m.sensors()[i];
    const FieldName f("sensors", i);
    check.id(f.then("id"), s.id());
    premises.pose(f.then("pose"), s.pose());
    premises.polyline(f.then("coverage"), s.coverage().points(), 3);
    check.positive(f.then("rate_hz"), s.rate_hz())
        .positive(f.then("position_sigma"), s.position_sigma())
        .probability(f.then("detection_probability"), s.detection_probability())
        .nonNegative(f.then("false_alarm_rate_hz"), s.false_alarm_rate_hz())
        .nonNegative(f.then("latency"), s.latency());
  }
  if (!check.ok()) return std::unexpected(check.rejection());

  Premises out;
  out.id = m.parking_id();
  out.name = m.name();
  out.bounds = Eigen::AlignedBox2d(fromIdl(m.bounds_min()), fromIdl(m.bounds_max()));
  for (const auto& p : m.places()) {
    out.places.push_back({.id = p.id(),
                          .pose = fromIdl(p.pose()),
                          .length = p.length(),
                          .width = p.width(),
                          .kind = enumCast<PlaceKind>(p.kind()),
                          .approach_node = p.approach_node(),
                          .out_of_service = false});
  }
  std::vector<LaneGraph::Node> nodes;
  for (const auto& n : m.lane_nodes()) nodes.push_back({n.id(), fromIdl(n.position())});
  std::vector<LaneGraph::Edge> edges;
  for (const auto& e : m.lane_edges()) {
    const double length = (nodes[e.to_node()].position - nodes[e.from_node()].position).norm();
    edges.push_back(
        {.from = e.from_node(), .to = e.to_node(), .speed_limit_mps = e.speed_limit(), .width = e.width(), .length = length});
  }
  std::vector<LaneGraph::TurnRestriction> restrictions;
  for (const auto& r : m.turn_restrictions()) restrictions.push_back({r.from_node(), r.via_node(), r.to_node()});
  out.lane_graph = LaneGraph(std::move(nodes), std::move(edges), std::move(restrictions));
  for (const auto& o : m.obstacles()) {
    out.obstacles.push_back({o.id(), enumCast<ObstacleKind>(o.kind()), fromIdlPolygon(o.shape().points()),
                             o.is_box() ? std::optional<OrientedBox>(fromIdl(o.box())) : std::nullopt});
  }
  for (const auto& w : m.walls()) {
    std::vector<Vec2> line;
    for (const auto& v : w.line()) line.push_back(fromIdl(v));
    out.walls.push_back({w.id(), Polyline(std::move(line)), w.thickness()});
  }
  out.drop_off = {m.drop_off().id(), fromIdl(m.drop_off().area()), m.drop_off().lane_node()};
  out.pick_up = {m.pick_up().id(), fromIdl(m.pick_up().area()), m.pick_up().lane_node()};
  for (const auto& e : m.exits()) out.exits.push_back({e.id(), enumCast<ExitKind>(e.kind()), fromIdl(e.position())});
  for (const auto& a : m.areas()) {
    if (a.kind() == avp_msg::AREA_KIND_WALKABLE) {
      out.walkable.push_back({a.id(), fromIdlPolygon(a.shape().points())});
    } else {
      out.crossings.push_back({a.id(), fromIdlPolygon(a.shape().points())});
    }
  }
  for (const auto& s : m.sensors()) {
    out.sensors.push_back({s.id(), fromIdl(s.pose()), fromIdlPolygon(s.coverage().points()), s.rate_hz(),
                           s.position_sigma(), s.detection_probability(), s.false_alarm_rate_hz(), s.latency()});
  }
  return out;
}

}  // namespace avp::dds
