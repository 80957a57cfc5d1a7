// avp_mapcheck FILE: says whether a premises map is valid, and summarises it.
// Exit status: 0 valid, 2 invalid (every problem listed with its line), 64 usage.
#include <cstdio>
#include <fmt/format.h>

#include "avp/premises/premises_loader.hpp"
#include "avp/util/command_line.hpp"
#include "map_summary.hpp"

int main(int argc, char** argv) {
  avp::CommandLine cli("avp_mapcheck", "Checks a premises map (.textproto) and prints a summary of a valid one.");
  cli.addPositional("FILE", "the map to check, e.g. deploy/maps/default.textproto");
  cli.addFlag("quiet", "print only the verdict");
  if (const auto exit_code = cli.parseForMain(argc, argv)) return *exit_code;
  const std::string file = *cli.positional("FILE");
  auto premises = avp::loadPremisesFile(file);
  if (!premises) {
    fmt::print(stderr, "{}\n", premises.error().format());
    const auto count = premises.error().diagnostics.size();
    fmt::print(stderr, "{}: INVALID ({} problem{})\n", file, count == 0 ? 1 : count, count > 1 ? "s" : "");
    return 2;
  }
  fmt::print("{}: OK\n", file);
  if (!cli.flag("quiet")) fmt::print("{}\n", avp::format(*premises, avp::summarise(*premises)));
  return 0;
}
