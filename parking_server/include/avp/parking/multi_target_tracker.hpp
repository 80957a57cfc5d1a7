#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "avp/protocol/messages.hpp"

namespace avp::parking {

struct MultiTargetTrackerConfig {
  double acceleration_sigma = 1.0;  // m/s^2: the constant-velocity model's white acceleration
  double initial_speed_sigma = 2.0; // m/s: a new track's velocity is unknown
  double gate = 9.21;               // squared Mahalanobis distance: chi^2, 2 dof, 99 %
  int confirm_hits = 3;             // M of N: confirmed after M detections in the last N chances
  int confirm_window = 5;
  double coast_s = 2.0;             // a confirmed track without a detection this long is deleted
  double stopped_speed = 0.2;       // m/s
  double stopped_s = 5.0;           // standing this long ends its trajectory (for learning)
};

struct TimedPoint {
  TimeNs t;
  Vec2 position;
};

struct Track {
  std::uint32_t id = 0;
  bool confirmed = false;
  Eigen::Vector4d x = Eigen::Vector4d::Zero();  // px, py, vx, vy
  Eigen::Matrix4d P = Eigen::Matrix4d::Identity();
  TimeNs time = 0;                 // of x
  TimeNs last_detection = 0;
  std::vector<bool> chances;       // the last confirm_window chances: detected or not
  std::map<ObjectClass, int> votes;
  std::vector<TimedPoint> trajectory;  // detections-time positions since its trajectory began
  TimeNs stopped_since = -1;
  bool standing = false;           // its trajectory ended by stopping; a new one begins when it moves

  Vec2 position() const { return x.head<2>(); }
  Vec2 velocity() const { return x.tail<2>(); }
  ObjectClass objectClass() const;
};

enum class TrajectoryEnd { kStopped, kLeftPremises, kLost };

struct FinishedTrajectory {
  std::uint32_t track_id;
  ObjectClass object_class;
  TrajectoryEnd end;
  std::vector<TimedPoint> points;
};

// The server's tracker of moving objects (docs/design.md, Tracking): a
// constant-velocity Kalman filter per track, Mahalanobis gating, the global
// nearest-neighbour association (the optimal assignment of each frame's
// detections to tracks), confirmation after M of N chances, coasting through
// short occlusions, deletion, the class by vote; and the trajectories that
// end (stopped, left the premises, lost), for learning motion patterns.
class MultiTargetTracker {
 public:
  // `covers(sensor, position)`: whether a sensor sees a position (a track out
  // of a frame's coverage has no chance in it). Default: every sensor sees all.
  using Coverage = std::function<bool(const std::string&, const Vec2&)>;
  MultiTargetTracker(MultiTargetTrackerConfig config, Eigen::AlignedBox2d premises, Coverage covers = {});

  // One sensor's frame; frames older than a track's state update it from
  // where it is (they are late by a latency, not by seconds).
  void update(const Detections& frame);
  // Tracks that coast too long are deleted; call with the current time.
  void advanceTo(TimeNs t);

  const std::vector<Track>& tracks() const { return tracks_; }
  std::vector<FinishedTrajectory> takeFinished();

  // Squared Mahalanobis distance of a detection from a track (predicted to the track's time).
  double distance2(const Track& track, const Detection& detection) const;

 private:
  void predict(Track& track, TimeNs t) const;
  void correct(Track& track, const Detection& detection) const;
  void chance(Track& track, bool detected) const;
  void finish(Track& track, TrajectoryEnd end);

  MultiTargetTrackerConfig config_;
  Eigen::AlignedBox2d premises_;
  Coverage covers_;
  std::vector<Track> tracks_;
  std::vector<FinishedTrajectory> finished_;
  std::uint32_t next_id_ = 1;
};

}  // namespace avp::parking
