#include "premises_conversion.hpp"

#include <numbers>

namespace avp {

namespace {

double degreesToRadians(double degrees) { return degrees * std::numbers::pi / 180.0; }

}  // namespace

Vec2 toVec2(const proto::Vec2& v) { return {v.x(), v.y()}; }

Pose2 toPose2(const proto::Pose2& p) { return {p.x(), p.y(), degreesToRadians(p.heading_deg())}; }

OrientedBox toBox(const proto::Box& b) { return {toPose2(b.pose()), b.length(), b.width()}; }

Polygon toPolygon(const proto::Polygon& p) {
  std::vector<Vec2> points;
  points.reserve(p.point_size());
  for (const auto& v : p.point()) points.push_back(toVec2(v));
  return Polygon(std::move(points));
}

Place toPlace(const proto::Place& p) {
  return {p.id(),        toPose2(p.pose()),         p.length(), p.width(), static_cast<PlaceKind>(p.kind()),
          p.approach_node(), p.out_of_service()};
}

Obstacle toObstacle(const proto::Obstacle& o) {
  Obstacle out{o.id(), static_cast<ObstacleKind>(o.kind()), {}, std::nullopt};
  if (o.has_box()) {
    out.box = toBox(o.box());
    out.shape = out.box->toPolygon();
  } else {
    out.shape = toPolygon(o.polygon());
  }
  return out;
}

Wall toWall(const proto::Wall& w) {
  std::vector<Vec2> points;
  for (const auto& p : w.line().point()) points.push_back(toVec2(p));
  return {w.id(), Polyline(std::move(points)), w.thickness()};
}

Zone toZone(const proto::Zone& z) { return {z.id(), toBox(z.area()), z.lane_node()}; }

LaneGraph toLaneGraph(const proto::Premises& map) {
  std::vector<LaneGraph::Node> nodes;
  std::unordered_map<std::string, std::size_t> index;
  for (const auto& n : map.lane_node()) {
    index.emplace(n.id(), nodes.size());
    nodes.push_back({n.id(), toVec2(n.position())});
  }
  std::vector<LaneGraph::Edge> edges;
  for (const auto& e : map.lane_edge()) {
    const std::size_t from = index.at(e.from());
    const std::size_t to = index.at(e.to());
    const double length = (nodes[to].position - nodes[from].position).norm();
    const LaneGraph::Edge edge{
        .from = from, .to = to, .speed_limit_mps = e.speed_limit_mps(), .width = e.width(), .length = length};
    edges.push_back(edge);
    if (e.bidirectional()) edges.push_back({.from = to, .to = from, .speed_limit_mps = edge.speed_limit_mps,
                                            .width = edge.width, .length = length});
  }
  std::vector<LaneGraph::TurnRestriction> restrictions;
  for (const auto& r : map.turn_restriction()) {
    restrictions.push_back({index.at(r.from()), index.at(r.via()), index.at(r.to())});
  }
  return LaneGraph(std::move(nodes), std::move(edges), std::move(restrictions));
}

}  // namespace avp
