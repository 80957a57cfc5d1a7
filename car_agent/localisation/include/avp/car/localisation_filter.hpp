#pragma once

#include <deque>
#include <map>
#include <string>

#include <Eigen/Core>

#include "avp/geometry/pose2.hpp"
#include "avp/time/clock.hpp"

namespace avp::car {

struct LocalisationConfig {
  // Odometry noise: speed (m/s) as a floor plus a share of the speed, yaw rate (rad/s).
  double speed_sigma = 0.02;
  double speed_sigma_rel = 0.02;
  double yaw_rate_sigma = 0.01;
  // Chi-square gates at 99.9 %: 2 degrees of freedom (position) and 3 (pose).
  double gate_position = 13.82;
  double gate_pose = 16.27;
  // A fix whose heading variance exceeds this carries position only.
  double heading_unknown_var = 1.0;
  // A source is unreliable after `unreliable_after` rejections in a row; it
  // is believed again after `reliable_after` consistent fixes in a row,
  // consistency then judged against at most `nominal_sigma_m` of our own
  // position uncertainty, so that a filter drifting on odometry does not
  // let a biased source back in.
  int unreliable_after = 5;
  int reliable_after = 10;
  double nominal_sigma_m = 0.1;
  // Fixes older than this (relative to the newest odometry) are dropped.
  double max_delay_s = 2.0;
};

// An odometry sample: the car's speed and yaw rate, measured at `stamp`.
struct OdometryInput {
  TimeNs stamp = 0;
  double speed = 0.0;
  double yaw_rate = 0.0;
};

// An absolute pose measurement (the car park's fix), at the time it was measured.
struct PoseFix {
  TimeNs measured = 0;
  // Of the point `lever_m` ahead of the filter's state along its heading
  // (the car park sees the body's middle; the state is the rear axle), and
  // a heading where its variance says it has one.
  Pose2 pose;
  double lever_m = 0.0;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  std::string source;
};

enum class FixOutcome { kFused, kRejected, kIgnoredUnreliable, kTooOld, kInvalid };

struct SourceHealth {
  bool reliable = true;
  int consecutive_rejections = 0;
  int consecutive_consistent = 0;
  std::uint64_t fused = 0;
  std::uint64_t rejected = 0;
};

// The localisation EKF of docs/design.md, Localisation, over (x, y, heading):
// odometry predicts, the car park's fixes correct. A fix measured in the
// past (it travelled over the network) is fused where it belongs: the filter
// keeps its recent history, rewinds to the fix's time, corrects, and replays
// the odometry since. Every fix passes a Mahalanobis gate; a source that
// keeps failing it is flagged unreliable and no longer fused.
class LocalisationFilter {
 public:
  explicit LocalisationFilter(LocalisationConfig config = {});

  void reset(const Pose2& pose, const Eigen::Matrix3d& covariance, TimeNs stamp);
  bool initialised() const { return initialised_; }

  void predict(const OdometryInput& odometry);
  FixOutcome correct(const PoseFix& fix);

  Pose2 pose() const { return Pose2(x_(0), x_(1), x_(2)); }
  const Eigen::Matrix3d& covariance() const { return P_; }
  TimeNs stamp() const { return stamp_; }
  // The standard deviation of the position along its worst direction.
  double positionSigma() const;

  const std::map<std::string, SourceHealth>& sources() const { return sources_; }
  bool anyUnreliable() const;

 private:
  struct Entry {
    OdometryInput odometry;  // the input that brought the filter to this entry
    Eigen::Vector3d x;
    Eigen::Matrix3d P;
  };
  void propagate(const OdometryInput& odometry);
  // The gated correction of the current estimate; d2 is the squared
  // Mahalanobis distance, against `P` (or the nominal uncertainty).
  bool update(const PoseFix& fix, bool apply, double* d2, bool nominal) ;

  LocalisationConfig config_;
  bool initialised_ = false;
  Eigen::Vector3d x_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d P_ = Eigen::Matrix3d::Identity();
  TimeNs stamp_ = 0;
  double last_speed_ = 0.0, last_yaw_rate_ = 0.0;
  std::deque<Entry> history_;
  std::map<std::string, SourceHealth> sources_;
};

}  // namespace avp::car
