#include "recording_excerpt.hpp"

#include <fmt/format.h>

namespace avp::sim {

std::string excerptHeader() { return "t,kind,source,id,class,x,y,heading,vx,vy"; }

std::vector<std::string> excerpt(const std::vector<proto::RecordFrame>& frames, const ExcerptFilter& filter) {
  std::vector<std::string> rows;
  std::optional<Vec2> reference = filter.near_point;
  const bool everything = !filter.near_id && !filter.near_point;
  const auto near = [&](double x, double y) {
    return everything || (reference && (Vec2(x, y) - *reference).norm() <= filter.radius_m);
  };
  for (const proto::RecordFrame& frame : frames) {
    const double t = static_cast<double>(frame.sim_time_ns()) * 1e-9;
    // The reference moves on even outside the window: the window's first
    // rows are around where the object is then.
    if (frame.has_ground_truth() && filter.near_id) {
      for (const auto& o : frame.ground_truth().object()) {
        if (o.id() == *filter.near_id) reference = Vec2(o.x(), o.y());
      }
    }
    if (t < filter.from_s || t > filter.to_s) continue;
    if (frame.has_ground_truth()) {
      for (const auto& o : frame.ground_truth().object()) {
        if (!near(o.x(), o.y()) && !(filter.near_id && o.id() == *filter.near_id)) continue;
        rows.push_back(fmt::format("{:.2f},truth,,{},{},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f}", t, o.id(), o.object_class(),
                                   o.x(), o.y(), o.heading(), o.vx(), o.vy()));
      }
    } else if (frame.has_detections() && filter.detections) {
      for (const auto& d : frame.detections().detection()) {
        if (!near(d.x(), d.y())) continue;
        rows.push_back(fmt::format("{:.2f},detection,{},,{},{:.3f},{:.3f},,,", t, frame.detections().sensor_id(),
                                   d.object_class(), d.x(), d.y()));
      }
    } else if (frame.has_collision()) {
      const auto& c = frame.collision();
      if (!near(c.x(), c.y()) && !(filter.near_id && c.car_id() == *filter.near_id)) continue;
      rows.push_back(fmt::format("{:.2f},collision,{},{},{},{:.3f},{:.3f},,{:.3f},", t, c.car_id(), c.other_id(),
                                 c.other_kind(), c.x(), c.y(), c.relative_speed()));
    }
  }
  return rows;
}

}  // namespace avp::sim
