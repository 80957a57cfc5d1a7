#include "avp/parking/multi_target_tracker.hpp"

#include <algorithm>

#include <Eigen/Cholesky>

#include "avp/parking/assignment.hpp"

namespace avp::parking {

ObjectClass Track::objectClass() const {
  ObjectClass best = ObjectClass::kUnknown;
  int most = 0;
  for (const auto& [c, n] : votes) {
    if (c != ObjectClass::kUnknown && n > most) {
      most = n;
      best = c;
    }
  }
  return best;
}

MultiTargetTracker::MultiTargetTracker(MultiTargetTrackerConfig config, Eigen::AlignedBox2d premises, Coverage covers)
    : config_(config), premises_(premises), covers_(std::move(covers)) {}

void MultiTargetTracker::predict(Track& track, TimeNs t) const {
  const double dt = toSeconds(t - track.time);
  if (dt <= 0.0) return;
  Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
  F(0, 2) = F(1, 3) = dt;
  // Continuous white acceleration: Q = q [dt^3/3 dt^2/2; dt^2/2 dt] per axis.
  const double q = config_.acceleration_sigma * config_.acceleration_sigma;
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  for (int a = 0; a < 2; ++a) {
    Q(a, a) = q * dt * dt * dt / 3.0;
    Q(a, a + 2) = Q(a + 2, a) = q * dt * dt / 2.0;
    Q(a + 2, a + 2) = q * dt;
  }
  track.x = F * track.x;
  track.P = F * track.P * F.transpose() + Q;
  track.time = t;
}

double MultiTargetTracker::distance2(const Track& track, const Detection& d) const {
  const Eigen::Vector2d innovation = d.position - track.x.head<2>();
  const Eigen::Matrix2d S = track.P.topLeftCorner<2, 2>() + d.covariance;
  return innovation.dot(S.ldlt().solve(innovation));
}

void MultiTargetTracker::correct(Track& track, const Detection& d) const {
  Eigen::Matrix<double, 2, 4> H = Eigen::Matrix<double, 2, 4>::Zero();
  H(0, 0) = H(1, 1) = 1.0;
  const Eigen::Matrix2d S = H * track.P * H.transpose() + d.covariance;
  const Eigen::Matrix<double, 4, 2> K = track.P * H.transpose() * S.inverse();
  track.x += K * (d.position - H * track.x);
  // Joseph form: stays symmetric and positive definite.
  const Eigen::Matrix4d I_KH = Eigen::Matrix4d::Identity() - K * H;
  track.P = I_KH * track.P * I_KH.transpose() + K * d.covariance * K.transpose();
  ++track.votes[d.object_class];
}

void MultiTargetTracker::chance(Track& track, bool detected) const {
  track.chances.push_back(detected);
  if (static_cast<int>(track.chances.size()) > config_.confirm_window) track.chances.erase(track.chances.begin());
  const int hits = static_cast<int>(std::count(track.chances.begin(), track.chances.end(), true));
  if (!track.confirmed && hits >= config_.confirm_hits) track.confirmed = true;
}

void MultiTargetTracker::finish(Track& track, TrajectoryEnd end) {
  if (track.confirmed && track.trajectory.size() >= 2) {
    finished_.push_back({track.id, track.objectClass(), end, std::move(track.trajectory)});
  }
  track.trajectory.clear();
}

void MultiTargetTracker::update(const Detections& frame) {
  const TimeNs t = frame.measured;
  std::vector<std::size_t> seen;  // tracks this sensor could see
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    predict(tracks_[i], t);
    if (!covers_ || covers_(frame.sensor_id, tracks_[i].position())) seen.push_back(i);
  }
  std::vector<std::vector<double>> cost(seen.size(), std::vector<double>(frame.detections.size()));
  for (std::size_t r = 0; r < seen.size(); ++r) {
    for (std::size_t c = 0; c < frame.detections.size(); ++c) cost[r][c] = distance2(tracks_[seen[r]], frame.detections[c]);
  }
  const std::vector<int> assigned = optimalAssignment(cost, config_.gate);
  std::vector<bool> used(frame.detections.size(), false);
  for (std::size_t r = 0; r < seen.size(); ++r) {
    Track& track = tracks_[seen[r]];
    const bool hit = assigned[r] >= 0;
    if (hit) {
      const Detection& d = frame.detections[static_cast<std::size_t>(assigned[r])];
      used[static_cast<std::size_t>(assigned[r])] = true;
      correct(track, d);
      track.last_detection = t;
      track.trajectory.push_back({t, track.position()});
    }
    chance(track, hit);
  }
  // Detections nobody explains start tentative tracks.
  const double v2 = config_.initial_speed_sigma * config_.initial_speed_sigma;
  for (std::size_t c = 0; c < frame.detections.size(); ++c) {
    if (used[c]) continue;
    const Detection& d = frame.detections[c];
    Track track;
    track.id = next_id_++;
    track.x << d.position, 0.0, 0.0;
    track.P.setZero();
    track.P.topLeftCorner<2, 2>() = d.covariance;
    track.P(2, 2) = track.P(3, 3) = v2;
    track.time = track.last_detection = t;
    ++track.votes[d.object_class];
    track.trajectory.push_back({t, d.position});
    chance(track, true);
    tracks_.push_back(std::move(track));
  }
  advanceTo(t);
}

void MultiTargetTracker::advanceTo(TimeNs t) {
  for (Track& track : tracks_) {
    const Vec2 p = track.position();
    // End of a trajectory by standing still (it begins again when it moves).
    const bool slow = track.velocity().norm() < config_.stopped_speed;
    if (track.confirmed && slow) {
      if (track.stopped_since < 0) track.stopped_since = track.time;
      if (!track.standing && toSeconds(track.time - track.stopped_since) >= config_.stopped_s) {
        finish(track, TrajectoryEnd::kStopped);
        track.standing = true;
      }
    } else if (!slow) {
      track.stopped_since = -1;
      if (track.standing) {
        track.standing = false;
        track.trajectory.assign(1, TimedPoint{track.time, p});
      }
    }
    if (track.standing) track.trajectory.clear();
  }
  std::vector<Track> kept;
  for (Track& track : tracks_) {
    const double silent = toSeconds(t - track.last_detection);
    const bool out = !premises_.contains(track.position());
    const bool failed_start = !track.confirmed && static_cast<int>(track.chances.size()) >= config_.confirm_window;
    const bool lost = track.confirmed ? silent > config_.coast_s : silent > config_.coast_s / 2.0;
    if (out || lost || failed_start) {
      finish(track, out ? TrajectoryEnd::kLeftPremises : TrajectoryEnd::kLost);
      continue;
    }
    kept.push_back(std::move(track));
  }
  tracks_ = std::move(kept);
}

std::vector<FinishedTrajectory> MultiTargetTracker::takeFinished() {
  std::vector<FinishedTrajectory> out;
  out.swap(finished_);
  return out;
}

}  // namespace avp::parking
