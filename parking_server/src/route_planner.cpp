#include "avp/parking/route_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include <fmt/format.h>

namespace avp::parking {

void TrafficLoad::add(const Route& route) {
  for (std::size_t e : route.edges) {
    if (e >= cars_.size()) cars_.resize(e + 1, 0);
    ++cars_[e];
  }
}

void TrafficLoad::remove(const Route& route) {
  for (std::size_t e : route.edges) {
    if (e < cars_.size() && cars_[e] > 0) --cars_[e];
  }
}

RoutePlanner::RoutePlanner(const LaneGraph& graph, double traffic_penalty_s)
    : graph_(graph), traffic_penalty_s_(traffic_penalty_s), max_speed_(0.0) {
  for (const auto& e : graph_.edges()) max_speed_ = std::max(max_speed_, e.speed_limit_mps);
  if (max_speed_ <= 0.0) max_speed_ = 1.0;
}

double RoutePlanner::edgeCost(std::size_t e, const TrafficLoad* traffic) const {
  const auto& edge = graph_.edges()[e];
  const double load = traffic != nullptr ? traffic->carsOn(e) : 0;
  return edge.length / edge.speed_limit_mps + traffic_penalty_s_ * load;
}

std::vector<double> RoutePlanner::costsFrom(std::size_t from, const TrafficLoad* traffic) const {
  const auto& edges = graph_.edges();
  std::vector<double> node_cost(graph_.nodes().size(), std::numeric_limits<double>::infinity());
  if (from >= node_cost.size()) return node_cost;
  node_cost[from] = 0.0;
  std::vector<double> cost(edges.size(), std::numeric_limits<double>::infinity());
  using Entry = std::pair<double, std::size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  for (std::size_t e : graph_.outgoing(from)) {
    cost[e] = edgeCost(e, traffic);
    open.emplace(cost[e], e);
  }
  while (!open.empty()) {
    const auto [c, e] = open.top();
    open.pop();
    if (c > cost[e]) continue;
    node_cost[edges[e].to] = std::min(node_cost[edges[e].to], c);
    for (std::size_t next : graph_.outgoing(edges[e].to)) {
      if (!graph_.turnAllowed(e, next)) continue;
      const double nc = c + edgeCost(next, traffic);
      if (nc < cost[next]) {
        cost[next] = nc;
        open.emplace(nc, next);
      }
    }
  }
  return node_cost;
}

std::expected<Route, std::string> RoutePlanner::plan(std::size_t from, std::size_t to, const TrafficLoad* traffic) const {
  const auto& nodes = graph_.nodes();
  const auto& edges = graph_.edges();
  if (from >= nodes.size() || to >= nodes.size()) return std::unexpected("unknown lane node");
  if (from == to) return Route{{from}, {}, 0.0, 0.0};
  const auto heuristic = [&](std::size_t n) { return (nodes[n].position - nodes[to].position).norm() / max_speed_; };
  const auto cost_of = [&](std::size_t e) { return edgeCost(e, traffic); };
  // Search states are edges: "arrived at edges[e].to by e".
  std::vector<double> cost(edges.size(), std::numeric_limits<double>::infinity());
  std::vector<std::ptrdiff_t> parent(edges.size(), -1);
  using Entry = std::pair<double, std::size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  for (std::size_t e : graph_.outgoing(from)) {
    cost[e] = cost_of(e);
    open.emplace(cost[e] + heuristic(edges[e].to), e);
  }
  std::ptrdiff_t best = -1;
  while (!open.empty()) {
    const auto [f, e] = open.top();
    open.pop();
    if (f - heuristic(edges[e].to) > cost[e] + 1e-9) continue;  // stale
    if (edges[e].to == to) {
      best = static_cast<std::ptrdiff_t>(e);
      break;
    }
    for (std::size_t next : graph_.outgoing(edges[e].to)) {
      if (!graph_.turnAllowed(e, next)) continue;
      const double c = cost[e] + cost_of(next);
      if (c < cost[next]) {
        cost[next] = c;
        parent[next] = static_cast<std::ptrdiff_t>(e);
        open.emplace(c + heuristic(edges[next].to), next);
      }
    }
  }
  if (best < 0) {
    return std::unexpected(fmt::format("no route from lane node '{}' to '{}' (one-way aisles and turn restrictions)",
                                       nodes[from].id, nodes[to].id));
  }
  Route route;
  route.cost_s = cost[best];
  for (std::ptrdiff_t e = best; e >= 0; e = parent[e]) route.edges.push_back(static_cast<std::size_t>(e));
  std::reverse(route.edges.begin(), route.edges.end());
  route.nodes.push_back(from);
  for (std::size_t e : route.edges) {
    route.nodes.push_back(edges[e].to);
    route.length_m += edges[e].length;
  }
  return route;
}

std::vector<Waypoint> RoutePlanner::itinerary(const Route& route, double radius, double spacing) const {
  const auto& nodes = graph_.nodes();
  const auto& edges = graph_.edges();
  std::vector<Waypoint> out;
  if (route.nodes.empty()) return out;
  if (route.edges.empty()) {
    // Already there: one waypoint, at walking pace (a speed limit is never 0).
    out.push_back({Pose2(nodes[route.nodes[0]].position, 0.0), 1.0});
    return out;
  }
  const auto point = [&](std::size_t i) { return nodes[route.nodes[i]].position; };
  const auto emitLine = [&](const Vec2& a, const Vec2& b, double speed) {
    const Vec2 d = b - a;
    const double len = d.norm();
    const double heading = std::atan2(d.y(), d.x());
    const int n = std::max(1, static_cast<int>(std::ceil(len / spacing)));
    for (int k = out.empty() ? 0 : 1; k <= n; ++k) out.push_back({Pose2(a + d * (double(k) / n), heading), speed});
  };
  Vec2 cursor = point(0);
  for (std::size_t i = 0; i < route.edges.size(); ++i) {
    const double speed = edges[route.edges[i]].speed_limit_mps;
    const Vec2 corner = point(i + 1);
    if (i + 1 == route.edges.size()) {
      emitLine(cursor, corner, speed);
      break;
    }
    // Fillet at the corner: tangent length t = r tan(turn / 2) on both sides.
    const Vec2 in = (corner - point(i)).normalized();
    const Vec2 out_dir = (point(i + 2) - corner).normalized();
    const double turn = std::acos(std::clamp(in.dot(out_dir), -1.0, 1.0));
    const double tangent = radius * std::tan(0.5 * turn);
    const double room_in = (corner - cursor).norm();
    const double room_out = 0.5 * (point(i + 2) - corner).norm();
    if (turn < 1e-3 || tangent > room_in || tangent > room_out) {
      emitLine(cursor, corner, speed);  // straight on, or no room for the arc: a sharp corner
      cursor = corner;
      continue;
    }
    const Vec2 start = corner - in * tangent;
    const Vec2 end = corner + out_dir * tangent;
    emitLine(cursor, start, speed);
    const double side = in.x() * out_dir.y() - in.y() * out_dir.x() > 0 ? 1.0 : -1.0;  // left turn: +1
    const Vec2 centre = start + side * radius * Vec2(-in.y(), in.x());
    const double a0 = std::atan2(start.y() - centre.y(), start.x() - centre.x());
    const int n = std::max(2, static_cast<int>(std::ceil(radius * turn / spacing)));
    const double heading0 = std::atan2(in.y(), in.x());
    for (int k = 1; k <= n; ++k) {
      const double a = a0 + side * turn * k / n;
      out.push_back({Pose2(centre + radius * Vec2(std::cos(a), std::sin(a)), heading0 + side * turn * k / n), speed});
    }
    cursor = end;
  }
  return out;
}

}  // namespace avp::parking
