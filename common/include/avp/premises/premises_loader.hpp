#pragma once

#include <expected>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "avp/premises/premises.hpp"
#include "avp/util/text_proto.hpp"

namespace avp {

namespace proto {
class Premises;
}

// One problem found in a map file.
struct MapDiagnostic {
  SourceLocation location;  // line 0 when the problem has no single place in the file
  std::string object;       // e.g. "place 'P-12'"
  std::string message;
};

struct MapError {
  std::string source;  // the file name
  std::string parse_error;  // "FILE:LINE:COLUMN: what", set when the text itself does not parse
  std::vector<MapDiagnostic> diagnostics;

  // One line per problem: "FILE:LINE: error: OBJECT: MESSAGE".
  std::string format() const;
};

// Every semantic check of a parsed map (docs/map-format.md): missing and
// non-finite values, duplicate ids, unknown references, coordinates outside
// the bounds, overlapping places and obstacles, unreachable places.
std::vector<MapDiagnostic> validatePremises(const proto::Premises& map, const TextLocations& locations = {});

// Builds the domain model of a map that validatePremises accepted.
Premises toPremises(const proto::Premises& map);

std::expected<Premises, MapError> loadPremisesFile(const std::filesystem::path& path);
std::expected<Premises, MapError> loadPremisesText(std::string_view text, std::string_view source_name);

}  // namespace avp
