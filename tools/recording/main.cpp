// avp_recording FILE: prints part of a recording of avp_world (--record) as
// CSV, to see who was where: the ground truth, the car park's detections and
// the collisions, in a time window, around a car or a point.
// Exit status: 0 printed, 2 the file cannot be read or the object is not in it, 64 usage.
#include <cstdio>
#include <stdexcept>

#include <fmt/format.h>

#include "avp/sim/recorder.hpp"
#include "avp/util/command_line.hpp"
#include "recording_excerpt.hpp"

int main(int argc, char** argv) {
  avp::CommandLine cli("avp_recording",
                       "Prints the ground truth, detections and collisions of a recording (avp_world --record) as CSV:\n"
                       "t,kind,source,id,class,x,y,heading,vx,vy. Classes are avp::ObjectClass numbers.\n"
                       "e.g. avp_recording run.pb --near car-1 --from 345 --to 356 --radius 6");
  cli.addPositional("FILE", "the recording");
  cli.addOption("from", "S", "from this simulated second");
  cli.addOption("to", "S", "up to this simulated second");
  cli.addOption("near", "ID", "only what is within --radius of this object (a car or pedestrian id of the ground truth)");
  cli.addOption("at", "X,Y", "only what is within --radius of this point (m)");
  cli.addOption("radius", "M", "the radius for --near and --at", "6");
  cli.addFlag("no-detections", "leave the infrastructure sensors' detections out");
  if (const auto exit_code = cli.parseForMain(argc, argv)) return *exit_code;
  avp::sim::ExcerptFilter filter;
  try {
    const auto number = [&](const char* name) {
      const auto v = cli.number(name);
      if (!v) throw std::runtime_error(v.error());
      return *v;
    };
    if (cli.value("from")) filter.from_s = number("from");
    if (cli.value("to")) filter.to_s = number("to");
    filter.radius_m = number("radius");
    if (!(filter.radius_m > 0.0)) throw std::runtime_error("--radius must be positive");
    if (cli.value("near")) filter.near_id = *cli.value("near");
    if (const auto at_value = cli.value("at")) {
      const std::string& at = *at_value;
      double x = 0.0, y = 0.0;
      char tail = 0;
      if (std::sscanf(at.c_str(), "%lf,%lf%c", &x, &y, &tail) != 2) throw std::runtime_error("--at wants X,Y, e.g. 14.5,9.8");
      filter.near_point = avp::Vec2(x, y);
    }
    if (filter.near_id && filter.near_point) throw std::runtime_error("give --near or --at, not both");
  } catch (const std::exception& e) {
    fmt::print(stderr, "avp_recording: {}\n", e.what());
    return 64;
  }
  filter.detections = !cli.flag("no-detections");
  const std::string file = *cli.positional("FILE");
  const auto frames = avp::sim::readRecording(file);
  if (!frames) {
    fmt::print(stderr, "avp_recording: {}\n", frames.error());
    return 2;
  }
  const auto rows = avp::sim::excerpt(*frames, filter);
  if (filter.near_id && rows.empty()) {
    fmt::print(stderr, "avp_recording: {}: '{}' is not in the ground truth between {} and {} s\n", file, *filter.near_id,
               filter.from_s, filter.to_s);
    return 2;
  }
  fmt::print("{}\n", avp::sim::excerptHeader());
  for (const std::string& row : rows) fmt::print("{}\n", row);
  return 0;
}
