#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "avp/premises/premises_loader.hpp"
#include "map_summary.hpp"

namespace avp {
namespace {

const std::string kBadMaps = std::string(AVP_TEST_DATA_DIR) + "/maps/";
const std::string kMaps = std::string(AVP_MAPS_DIR) + "/";

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(DefaultMap, LoadsAndMeetsTheBrief) {
  const auto premises = loadPremisesFile(kMaps + "default.textproto");
  ASSERT_TRUE(premises.has_value()) << premises.error().format();
  const Premises& p = *premises;
  const auto size = p.bounds.sizes();
  EXPECT_NEAR(size.x(), 60.0, 5.0);
  EXPECT_NEAR(size.y(), 40.0, 5.0);
  EXPECT_GE(p.places.size(), 60u);
  std::set<double> rows;
  for (const Place& place : p.places) {
    EXPECT_DOUBLE_EQ(place.length, 5.0);
    EXPECT_DOUBLE_EQ(place.width, 2.5);
    rows.insert(place.pose.y());
  }
  EXPECT_GE(rows.size(), 4u);
  std::set<ExitKind> exits;
  for (const auto& e : p.exits) exits.insert(e.kind);
  EXPECT_TRUE(exits.contains(ExitKind::kLift));
  EXPECT_TRUE(exits.contains(ExitKind::kStairs));
  EXPECT_GE(p.sensors.size(), 4u);
  EXPECT_TRUE(std::any_of(p.obstacles.begin(), p.obstacles.end(),
                          [](const Obstacle& o) { return o.kind == ObstacleKind::kPillar; }));

  const MapSummary summary = summarise(p);
  EXPECT_GT(summary.one_way_edges, 0u);
  EXPECT_LT(summary.one_way_edges, summary.lane_edges);  // two-way aisles too
  EXPECT_GT(summary.sensor_coverage, 0.99);
}

TEST(DefaultMap, EveryPlaceIsReachableAndCanLeave) {
  const auto premises = loadPremisesFile(kMaps + "default.textproto");
  ASSERT_TRUE(premises.has_value());
  const LaneGraph& g = premises->lane_graph;
  const auto from_drop_off = g.reachableFrom(*g.nodeIndex(premises->drop_off.lane_node));
  const std::size_t pick_up = *g.nodeIndex(premises->pick_up.lane_node);
  for (const Place& place : premises->places) {
    const std::size_t node = *g.nodeIndex(place.approach_node);
    EXPECT_TRUE(from_drop_off[node]) << place.id;
    EXPECT_TRUE(g.reachableFrom(node)[pick_up]) << place.id;
  }
}

TEST(SmallMap, LoadsWithDefaultsApplied) {
  const auto premises = loadPremisesFile(kMaps + "small.textproto");
  ASSERT_TRUE(premises.has_value()) << premises.error().format();
  ASSERT_EQ(premises->places.size(), 4u);
  const Place* p1 = premises->findPlace("P1");
  ASSERT_NE(p1, nullptr);
  EXPECT_DOUBLE_EQ(p1->width, 2.5);  // the schema's default
  EXPECT_NEAR(p1->pose.heading(), -std::numbers::pi / 2, 1e-12);  // degrees in the file
  EXPECT_EQ(premises->findPlace("P4")->kind, PlaceKind::kEv);
  EXPECT_EQ(premises->findPlace("P9"), nullptr);
  // bidirectional: true stands for two directed edges: 10 lines, 11 edges.
  EXPECT_EQ(premises->lane_graph.edges().size(), 11u);
}

TEST(MapFormatDoc, ExampleIsAValidMap) {
  // docs/map-format.md's "small complete example" must stay a map that loads.
  const std::string doc = readFile(AVP_MAP_FORMAT_DOC);
  const auto intro = doc.find("A small complete example");
  ASSERT_NE(intro, std::string::npos);
  const auto begin = doc.find("```\n", intro);
  ASSERT_NE(begin, std::string::npos);
  const auto end = doc.find("```", begin + 4);
  ASSERT_NE(end, std::string::npos);
  const auto premises = loadPremisesText(doc.substr(begin + 4, end - begin - 4), "docs/map-format.md example");
  ASSERT_TRUE(premises.has_value()) << premises.error().format();
  EXPECT_EQ(premises->places.size(), 4u);
}

struct BadMapCase {
  std::string file;
  int line;               // where the first problem must be reported
  std::string object;     // the object it names
  std::string message;    // a phrase of the message
};

void PrintTo(const BadMapCase& c, std::ostream* os) { *os << c.file; }

class BadMap : public ::testing::TestWithParam<BadMapCase> {};

TEST_P(BadMap, IsRejectedNamingTheObjectAndTheLine) {
  const BadMapCase& c = GetParam();
  const auto premises = loadPremisesFile(kBadMaps + c.file);
  ASSERT_FALSE(premises.has_value());
  const MapError& error = premises.error();
  EXPECT_TRUE(error.parse_error.empty()) << error.parse_error;
  ASSERT_FALSE(error.diagnostics.empty());
  const MapDiagnostic& d = error.diagnostics.front();
  EXPECT_EQ(d.location.line, c.line) << error.format();
  EXPECT_EQ(d.object, c.object) << error.format();
  EXPECT_NE(d.message.find(c.message), std::string::npos) << error.format();
  // The formatted text, as avp_mapcheck prints it, starts FILE:LINE.
  const std::string prefix = kBadMaps + c.file + ":" + std::to_string(c.line) + ": error: " + c.object;
  EXPECT_EQ(error.format().rfind(prefix, 0), 0u) << error.format();
}

INSTANTIATE_TEST_SUITE_P(
    Validation, BadMap,
    ::testing::Values(
        BadMapCase{"overlapping_places.textproto", 5, "place 'P2'", "overlaps place 'P1' (line 4)"},
        BadMapCase{"place_overlaps_obstacle.textproto", 4, "place 'P1'", "overlaps obstacle 'pillar' (line 17)"},
        BadMapCase{"unreachable_place.textproto", 4, "place 'P1'", "pick-up zone's lane node 'p' cannot be reached"},
        BadMapCase{"unknown_edge_node.textproto", 13, "lane_edge #3 (b -> cc)", "'cc' is not a lane_node"},
        BadMapCase{"outside_bounds.textproto", 5, "place 'P2'", "outside the bounds"},
        BadMapCase{"non_finite.textproto", 4, "place 'P1'", "pose.x is nan"},
        BadMapCase{"infinite.textproto", 8, "lane_node 'b'", "position.x is inf"},
        BadMapCase{"duplicate_ids.textproto", 5, "place 'P1'", "duplicate id: already used by the place on line 4"},
        BadMapCase{"bad_turn_restriction.textproto", 17, "turn_restriction #1 (a -> b -> d)", "no pair of lane edges"}),
    [](const auto& param_info) { return param_info.param.file.substr(0, param_info.param.file.find('.')); });

TEST(BadMap, UnreachablePlaceFromDropOffIsReportedToo) {
  const auto premises = loadPremisesFile(kBadMaps + "unreachable_place.textproto");
  ASSERT_FALSE(premises.has_value());
  ASSERT_EQ(premises.error().diagnostics.size(), 2u) << premises.error().format();
  const MapDiagnostic& d = premises.error().diagnostics[1];
  EXPECT_EQ(d.location.line, 5);
  EXPECT_EQ(d.object, "place 'P2'");
  EXPECT_NE(d.message.find("cannot be reached from the drop-off"), std::string::npos);
}

TEST(BadMap, MissingZoneIsNamed) {
  const auto premises = loadPremisesFile(kBadMaps + "missing_drop_off.textproto");
  ASSERT_FALSE(premises.has_value());
  ASSERT_EQ(premises.error().diagnostics.size(), 1u) << premises.error().format();
  EXPECT_EQ(premises.error().diagnostics[0].object, "drop_off");
}

TEST(BadMap, SyntaxErrorGivesLineAndColumn) {
  const auto premises = loadPremisesFile(kBadMaps + "syntax_error.textproto");
  ASSERT_FALSE(premises.has_value());
  const std::string& e = premises.error().parse_error;
  EXPECT_NE(e.find("syntax_error.textproto:9:"), std::string::npos) << e;
  EXPECT_NE(e.find("positon"), std::string::npos) << e;
}

TEST(BadMap, MissingFileIsAnErrorNotACrash) {
  const auto premises = loadPremisesFile("/nonexistent/dir/map.textproto");
  ASSERT_FALSE(premises.has_value());
  EXPECT_NE(premises.error().format().find("no such file"), std::string::npos);
}

TEST(BadMap, BaseOfTheBadFilesIsValid) {
  // Each bad file is this one with one change: it must load, or the cases
  // above would test the wrong thing.
  const auto premises = loadPremisesFile(kBadMaps + "base_valid.textproto");
  EXPECT_TRUE(premises.has_value()) << premises.error().format();
}

// Checks that have no file of their own: edited copies of the base map.
std::vector<MapDiagnostic> diagnosticsOf(const std::string& from, const std::string& to) {
  std::string text = readFile(kBadMaps + "base_valid.textproto");
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  const auto premises = loadPremisesText(text, "edited.textproto");
  return premises.has_value() ? std::vector<MapDiagnostic>{} : premises.error().diagnostics;
}

TEST(Validation, MoreChecks) {
  const auto one = [](const std::vector<MapDiagnostic>& d, const std::string& phrase) {
    ASSERT_FALSE(d.empty()) << phrase;
    EXPECT_NE(d.front().message.find(phrase), std::string::npos) << d.front().message;
  };
  one(diagnosticsOf("approach_node: \"a\" }\nplace", "approach_node: \"zz\" }\nplace"), "'zz' is not a lane_node");
  one(diagnosticsOf("lane_edge { from: \"d\" to: \"a\" }", "lane_edge { from: \"d\" to: \"a\" speed_limit_mps: 0 }"),
      "speed_limit_mps must be positive");
  one(diagnosticsOf("lane_edge { from: \"b\" to: \"c\" }",
                    "lane_edge { from: \"b\" to: \"c\" }\nlane_edge { from: \"b\" to: \"c\" }"),
      "duplicates another lane_edge");
  one(diagnosticsOf("id: \"test-base\"", ""), "has no id");
  one(diagnosticsOf("id: \"test-base\"",
                    "id: \"t\"\nwalkable { id: \"w\" area { point { x: 1 y: 1 } point { x: 2 y: 2 } "
                    "point { x: 2 y: 1 } point { x: 1 y: 2 } } }"),
      "not a simple polygon");
  one(diagnosticsOf("id: \"test-base\"",
                    "id: \"t\"\nsensor { id: \"s\" pose { x: 1 y: 1 } detection_probability: 1.5 coverage { "
                    "point { x: 1 y: 1 } point { x: 2 y: 1 } point { x: 2 y: 2 } } }"),
      "detection_probability must be in (0, 1]");
  one(diagnosticsOf("id: \"test-base\"", "id: \"t\"\nobstacle { id: \"o\" }"), "needs a box or a polygon");
  one(diagnosticsOf("id: \"test-base\"",
                    "id: \"t\"\nwall { id: \"w\" line { point { x: 1 y: 0.5 } point { x: 19 y: 0.5 } } }"),
      "overlaps wall 'w'");
}

TEST(Validation, PlacesSideBySideMayTouch) {
  // P1 and P2 of the base map share the line x = 7.25.
  EXPECT_TRUE(diagnosticsOf("x: 8.5 y: 2.5", "x: 8.5 y: 2.5").empty());
  // 2 cm of overlap is more than rounding.
  EXPECT_FALSE(diagnosticsOf("x: 8.5 y: 2.5", "x: 8.48 y: 2.5").empty());
}

}  // namespace
}  // namespace avp
