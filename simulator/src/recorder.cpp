#include "avp/sim/recorder.hpp"

#include <fmt/format.h>
#include <google/protobuf/io/zero_copy_stream_impl.h>
#include <google/protobuf/util/delimited_message_util.h>

namespace avp::sim {

std::expected<Recorder, std::string> Recorder::open(const std::filesystem::path& path) {
  auto out = std::make_unique<std::ofstream>(path, std::ios::binary | std::ios::trunc);
  if (!*out) return std::unexpected(fmt::format("cannot write the recording {}", path.string()));
  return Recorder(std::move(out));
}

void Recorder::write(const proto::RecordFrame& frame) {
  google::protobuf::util::SerializeDelimitedToOstream(frame, out_.get());
}

void Recorder::groundTruth(const GroundTruth& truth) {
  proto::RecordFrame frame;
  frame.set_sim_time_ns(truth.stamp);
  frame.set_tick(truth.tick);
  auto* g = frame.mutable_ground_truth();
  for (const TruthObject& o : truth.objects) {
    auto* r = g->add_object();
    r->set_id(o.id);
    r->set_object_class(static_cast<std::uint32_t>(o.object_class));
    r->set_x(o.pose.x());
    r->set_y(o.pose.y());
    r->set_heading(o.pose.heading());
    r->set_vx(o.velocity.x());
    r->set_vy(o.velocity.y());
    r->set_length(o.footprint.length());
    r->set_width(o.footprint.width());
  }
  write(frame);
}

void Recorder::laserScan(const LaserScan& scan) {
  proto::RecordFrame frame;
  frame.set_sim_time_ns(scan.stamp);
  frame.set_tick(scan.tick);
  auto* r = frame.mutable_laser_scan();
  r->set_car_id(scan.car_id);
  r->set_angle_min(scan.angle_min);
  r->set_angle_increment(scan.angle_increment);
  r->set_range_max(scan.range_max);
  for (float v : scan.ranges) r->add_range(v);
  write(frame);
}

void Recorder::detections(const Detections& detections) {
  proto::RecordFrame frame;
  frame.set_sim_time_ns(detections.stamp);
  frame.set_tick(detections.tick);
  auto* r = frame.mutable_detections();
  r->set_sensor_id(detections.sensor_id);
  for (const Detection& d : detections.detections) {
    auto* dr = r->add_detection();
    dr->set_object_class(static_cast<std::uint32_t>(d.object_class));
    dr->set_x(d.position.x());
    dr->set_y(d.position.y());
  }
  write(frame);
}

void Recorder::collision(const Collision& c) {
  proto::RecordFrame frame;
  frame.set_sim_time_ns(c.onset);
  auto* r = frame.mutable_collision();
  r->set_car_id(c.car_id);
  r->set_other_id(c.other_id);
  r->set_other_kind(std::string(toString(c.other_kind)));
  r->set_x(c.position.x());
  r->set_y(c.position.y());
  r->set_relative_speed(c.relative_speed);
  r->set_passive(c.passive);
  write(frame);
}

std::expected<std::vector<proto::RecordFrame>, std::string> readRecording(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::unexpected(fmt::format("cannot read {}", path.string()));
  google::protobuf::io::IstreamInputStream stream(&in);
  std::vector<proto::RecordFrame> frames;
  while (true) {
    proto::RecordFrame frame;
    bool clean_eof = false;
    if (!google::protobuf::util::ParseDelimitedFromZeroCopyStream(&frame, &stream, &clean_eof)) {
      if (clean_eof) break;
      return std::unexpected(fmt::format("{}: corrupt frame after {} frames", path.string(), frames.size()));
    }
    frames.push_back(std::move(frame));
  }
  return frames;
}

}  // namespace avp::sim
