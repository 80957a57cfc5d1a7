#pragma once

#include <expected>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "avp/protocol/messages.hpp"
#include "avp/sim/collision_monitor.hpp"
#include "proto/recording.pb.h"

namespace avp::sim {

// Writes a recording (simulator/proto/recording.proto): length-delimited
// RecordFrame messages, for replay and pictures.
class Recorder {
 public:
  static std::expected<Recorder, std::string> open(const std::filesystem::path& path);

  void groundTruth(const GroundTruth& truth);
  void laserScan(const LaserScan& scan);
  void detections(const Detections& detections);
  void collision(const Collision& collision);
  bool good() const { return out_->good(); }

 private:
  explicit Recorder(std::unique_ptr<std::ofstream> out) : out_(std::move(out)) {}
  void write(const proto::RecordFrame& frame);

  std::unique_ptr<std::ofstream> out_;
};

// Reads a whole recording back.
std::expected<std::vector<proto::RecordFrame>, std::string> readRecording(const std::filesystem::path& path);

}  // namespace avp::sim
