#include "avp/sim/run_picture.hpp"

#include <array>
#include <fstream>

#include <fmt/format.h>

namespace avp::sim {
namespace {

constexpr double kPixelsPerMetre = 20.0;
constexpr double kMargin = 1.0;  // m around the premises
constexpr double kLegendHeight = 3.0;  // m below the drawing

// Distinct colours for the AVP cars (Okabe-Ito, readable by most colour-blind eyes).
constexpr std::array<const char*, 7> kCarColours = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                                    "#E69F00", "#56B4E9", "#000000"};

std::string escaped(std::string_view text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

class Canvas {
 public:
  explicit Canvas(const Eigen::AlignedBox2d& bounds) : bounds_(bounds) {}

  double width() const { return (bounds_.sizes().x() + 2 * kMargin) * kPixelsPerMetre; }
  double height() const { return (bounds_.sizes().y() + 2 * kMargin + kLegendHeight) * kPixelsPerMetre; }
  // Map metres to pixels, y flipped so that the picture looks like the map.
  double x(double metres) const { return (metres - bounds_.min().x() + kMargin) * kPixelsPerMetre; }
  double y(double metres) const { return (bounds_.max().y() - metres + kMargin) * kPixelsPerMetre; }

  std::string points(const std::vector<Vec2>& vertices) const {
    std::string out;
    for (const Vec2& v : vertices) out += fmt::format("{:.1f},{:.1f} ", x(v.x()), y(v.y()));
    if (!out.empty()) out.pop_back();
    return out;
  }
  std::string polygon(const std::vector<Vec2>& vertices, std::string_view style) const {
    return fmt::format("<polygon points=\"{}\" {}/>\n", points(vertices), style);
  }
  std::string box(const OrientedBox& b, std::string_view style) const {
    const auto c = b.corners();
    return polygon({c.begin(), c.end()}, style);
  }
  std::string polyline(const std::vector<Vec2>& vertices, std::string_view style) const {
    return fmt::format("<polyline points=\"{}\" fill=\"none\" {}/>\n", points(vertices), style);
  }
  std::string text(double mx, double my, std::string_view content, std::string_view style) const {
    return fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" {}>{}</text>\n", x(mx), y(my), style, escaped(content));
  }

 private:
  Eigen::AlignedBox2d bounds_;
};

}  // namespace

std::string renderRunPicture(const Premises& premises, const RunPictureContent& content) {
  const Canvas canvas(premises.bounds);
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0f}\" height=\"{:.0f}\" "
      "font-family=\"sans-serif\" font-size=\"14\">\n<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n",
      canvas.width(), canvas.height());
  svg += fmt::format("<title>{}</title>\n", escaped(content.title));
  const Eigen::AlignedBox2d& b = premises.bounds;
  svg += canvas.polygon({b.min(), {b.max().x(), b.min().y()}, b.max(), {b.min().x(), b.max().y()}},
                        "fill=\"#f4f4f4\" stroke=\"#bbbbbb\"");
  for (const WalkableArea& w : premises.walkable) svg += canvas.polygon(w.area.vertices(), "fill=\"#e8f0e0\"");
  for (const Crossing& c : premises.crossings) svg += canvas.polygon(c.area.vertices(), "fill=\"#fff3c4\"");
  for (const Zone* zone : {&premises.drop_off, &premises.pick_up}) {
    svg += canvas.box(zone->area, "fill=\"#d8e8ff\" stroke=\"#5580bb\" stroke-dasharray=\"6 4\"");
    svg += canvas.text(zone->area.pose().x() - 2.5, zone->area.pose().y() - 0.4, zone->id, "fill=\"#335588\"");
  }
  for (const LaneGraph::Edge& e : premises.lane_graph.edges()) {
    const auto& nodes = premises.lane_graph.nodes();
    svg += canvas.polyline({nodes[e.from].position, nodes[e.to].position},
                           "stroke=\"#cccccc\" stroke-width=\"2\" stroke-dasharray=\"8 6\"");
  }
  for (const Place& place : premises.places) {
    const auto it = content.occupied_places.find(place.id);
    const bool taken = it != content.occupied_places.end();
    const bool by_avp = taken && !it->second.starts_with("parked-");
    const char* fill = !taken ? "#ffffff" : by_avp ? "#9ad19a" : "#b0b0b0";
    svg += canvas.box(place.footprint(), fmt::format("fill=\"{}\" stroke=\"#888888\"", fill));
    if (by_avp) {
      svg += canvas.text(place.pose.x() - 1.0, place.pose.y(), it->second, "font-size=\"11\" fill=\"#1a4d1a\"");
    }
  }
  for (const Obstacle& o : premises.obstacles) svg += canvas.polygon(o.shape.vertices(), "fill=\"#555555\"");
  for (const Wall& w : premises.walls) {
    svg += canvas.polyline(w.line.points(), fmt::format("stroke=\"#222222\" stroke-width=\"{:.1f}\"",
                                                        std::max(2.0, w.thickness * kPixelsPerMetre)));
  }
  for (const auto& [id, trace] : content.pedestrian_paths) {
    svg += canvas.polyline(trace.points, "stroke=\"#999999\" stroke-width=\"1\" stroke-opacity=\"0.7\"");
  }
  std::size_t colour = 0;
  std::string legend;
  double legend_x = b.min().x();
  const double legend_y = b.min().y() - 2.0;
  for (const auto& [id, trace] : content.car_paths) {
    const char* c = kCarColours[colour++ % kCarColours.size()];
    svg += canvas.polyline(trace.points, fmt::format("stroke=\"{}\" stroke-width=\"3\"", c));
    legend += canvas.polyline({{legend_x, legend_y + 0.2}, {legend_x + 1.5, legend_y + 0.2}},
                              fmt::format("stroke=\"{}\" stroke-width=\"4\"", c));
    legend += canvas.text(legend_x + 1.8, legend_y, id, "");
    legend_x += 6.0;
  }
  for (const Collision& c : content.collisions) {
    const double r = 0.6;
    const Vec2 p = c.position;
    svg += canvas.polyline({p + Vec2(-r, -r), p + Vec2(r, r)}, "stroke=\"#e00000\" stroke-width=\"4\"");
    svg += canvas.polyline({p + Vec2(-r, r), p + Vec2(r, -r)}, "stroke=\"#e00000\" stroke-width=\"4\"");
  }
  svg += legend;
  svg += canvas.text(legend_x, legend_y, "grey: pedestrians; green place: parked AVP car; red x: collision", "");
  svg += canvas.text(b.min().x(), b.min().y() - kLegendHeight + 0.2, content.title, "font-size=\"16\"");
  svg += "</svg>\n";
  return svg;
}

std::expected<void, std::string> writeRunPicture(const std::filesystem::path& path, const Premises& premises,
                                                 const RunPictureContent& content) {
  std::ofstream out(path);
  if (!out) return std::unexpected(fmt::format("cannot write the picture {}", path.string()));
  out << renderRunPicture(premises, content);
  if (!out.good()) return std::unexpected(fmt::format("writing the picture {} failed", path.string()));
  return {};
}

}  // namespace avp::sim
