#include "avp/car/localisation_filter.hpp"

#include <cmath>
#include <vector>

#include <Eigen/Dense>
#include <spdlog/spdlog.h>


namespace avp::car {

LocalisationFilter::LocalisationFilter(LocalisationConfig config) : config_(config) {}

void LocalisationFilter::reset(const Pose2& pose, const Eigen::Matrix3d& covariance, TimeNs stamp) {
  x_ = Eigen::Vector3d(pose.x(), pose.y(), pose.heading());
  P_ = covariance;
  stamp_ = stamp;
  history_.clear();
  history_.push_back({{stamp, 0.0, 0.0}, x_, P_});
  initialised_ = true;
}

double LocalisationFilter::positionSigma() const {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(P_.topLeftCorner<2, 2>());
  return std::sqrt(std::max(0.0, eig.eigenvalues().maxCoeff()));
}

bool LocalisationFilter::anyUnreliable() const {
  for (const auto& [name, health] : sources_) {
    if (!health.reliable) return true;
  }
  return false;
}

void LocalisationFilter::propagate(const OdometryInput& o) {
  const double dt = toSeconds(o.stamp - stamp_);
  if (dt <= 0.0) return;
  const double v = o.speed, w = o.yaw_rate;
  const double mid = x_(2) + 0.5 * w * dt;
  const double c = std::cos(mid), s = std::sin(mid);
  x_(0) += v * c * dt;
  x_(1) += v * s * dt;
  x_(2) = normalizeAngle(x_(2) + w * dt);
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F(0, 2) = -v * s * dt;
  F(1, 2) = v * c * dt;
  // Noise densities (variance per second): the error of dead reckoning
  // grows with the time driven, whatever the odometry's rate.
  Eigen::Matrix<double, 3, 2> G;
  G << c, -0.5 * v * s * dt, s, 0.5 * v * c * dt, 0.0, 1.0;
  const double sv = config_.speed_sigma + config_.speed_sigma_rel * std::abs(v);
  const Eigen::Vector2d q(sv * sv, config_.yaw_rate_sigma * config_.yaw_rate_sigma);
  P_ = F * P_ * F.transpose() + dt * G * q.asDiagonal() * G.transpose();
  stamp_ = o.stamp;
}

void LocalisationFilter::predict(const OdometryInput& o) {
  if (!initialised_ || o.stamp <= stamp_) return;
  if (!std::isfinite(o.speed) || !std::isfinite(o.yaw_rate)) return;
  propagate(o);
  history_.push_back({o, x_, P_});
  while (history_.size() > 2 && history_[1].odometry.stamp < stamp_ - fromSeconds(config_.max_delay_s)) {
    history_.pop_front();
  }
}

bool LocalisationFilter::update(const PoseFix& fix, bool apply, double* d2, bool nominal) {
  const bool with_heading = fix.covariance(2, 2) <= config_.heading_unknown_var;
  const int m = with_heading ? 3 : 2;
  Eigen::Matrix3d P = P_;
  if (nominal) {
    const double cap = config_.nominal_sigma_m * config_.nominal_sigma_m;
    // Our own uncertainty, at most nominal: the scale of the position block
    // shrunk to it (the shape kept).
    const double worst = std::max(1e-12, P.topLeftCorner<2, 2>().trace());
    if (worst > 2.0 * cap) P *= 2.0 * cap / worst;
  }
  // The measured point depends on the heading: its Jacobian says so. (Moved
  // to the state with our own heading instead, a fix's error goes into the
  // heading and back, and a car at rest turns on unbiased fixes.) Pinned by
  // LocalisationFilter.AtRestOnNoisyFixesOfItsMiddleTheHeadingHolds.
  const double a = fix.lever_m, c = std::cos(x_(2)), s = std::sin(x_(2));
  Eigen::Vector3d y(fix.pose.x() - (x_(0) + a * c), fix.pose.y() - (x_(1) + a * s),
                    normalizeAngle(fix.pose.heading() - x_(2)));
  Eigen::MatrixXd H = Eigen::MatrixXd::Identity(m, 3);
  H(0, 2) = -a * s;
  H(1, 2) = a * c;
  const Eigen::VectorXd innovation = y.head(m);
  const Eigen::MatrixXd S = H * P * H.transpose() + fix.covariance.topLeftCorner(m, m);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(S);
  *d2 = innovation.dot(ldlt.solve(innovation));
  const double gate = with_heading ? config_.gate_pose : config_.gate_position;
  if (!(*d2 <= gate)) return false;
  if (!apply) return true;
  const Eigen::MatrixXd K = P_ * H.transpose() * S.inverse();
  x_ += K * innovation;
  x_(2) = normalizeAngle(x_(2));
  // Joseph form: stays symmetric and positive definite.
  const Eigen::Matrix3d IKH = Eigen::Matrix3d::Identity() - K * H;
  P_ = IKH * P_ * IKH.transpose() + K * fix.covariance.topLeftCorner(m, m) * K.transpose();
  return true;
}

FixOutcome LocalisationFilter::correct(const PoseFix& fix) {
  if (!initialised_) return FixOutcome::kInvalid;
  if (!fix.pose.translation().allFinite() || !std::isfinite(fix.pose.heading()) || !fix.covariance.allFinite() ||
      !(fix.covariance(0, 0) > 0.0) || !(fix.covariance(1, 1) > 0.0) || !(fix.covariance(2, 2) > 0.0)) {
    return FixOutcome::kInvalid;
  }
  if (fix.measured < history_.front().odometry.stamp || fix.measured < stamp_ - fromSeconds(config_.max_delay_s)) {
    return FixOutcome::kTooOld;
  }
  SourceHealth& health = sources_[fix.source];
  // Rewind to the fix's time: the last entry at or before it, then the
  // part of the next odometry interval up to it.
  const Eigen::Vector3d x_now = x_;
  const Eigen::Matrix3d P_now = P_;
  const TimeNs stamp_now = stamp_;
  std::size_t k = history_.size() - 1;
  while (k > 0 && history_[k].odometry.stamp > fix.measured) --k;
  x_ = history_[k].x;
  P_ = history_[k].P;
  stamp_ = history_[k].odometry.stamp;
  if (k + 1 < history_.size()) {
    OdometryInput partial = history_[k + 1].odometry;
    partial.stamp = fix.measured;
    propagate(partial);
  }
  double d2 = 0.0;
  bool fuse = false;
  FixOutcome outcome = FixOutcome::kRejected;
  if (health.reliable) {
    fuse = update(fix, true, &d2, false);
    if (fuse) {
      health.consecutive_rejections = 0;
      outcome = FixOutcome::kFused;
    } else if (++health.consecutive_rejections >= config_.unreliable_after) {
      health.reliable = false;
      health.consecutive_consistent = 0;
      spdlog::warn("localisation: fixes from '{}' keep disagreeing with odometry (Mahalanobis d^2 {:.1f}): "
                   "flagged unreliable, no longer fused",
                   fix.source, d2);
    }
  } else {
    outcome = FixOutcome::kIgnoredUnreliable;
    if (update(fix, false, &d2, true)) {
      if (++health.consecutive_consistent >= config_.reliable_after) {
        health.reliable = true;
        health.consecutive_rejections = 0;
        spdlog::info("localisation: fixes from '{}' agree again: fused again", fix.source);
        fuse = update(fix, true, &d2, false);
        outcome = fuse ? FixOutcome::kFused : FixOutcome::kRejected;
      }
    } else {
      health.consecutive_consistent = 0;
    }
  }
  if (!fuse) {
    x_ = x_now;
    P_ = P_now;
    stamp_ = stamp_now;
    ++health.rejected;
    return outcome;
  }
  ++health.fused;
  // Replay the odometry since the fix; the history then holds the corrected past.
  std::vector<OdometryInput> later;
  for (std::size_t i = k + 1; i < history_.size(); ++i) later.push_back(history_[i].odometry);
  history_.resize(k + 1);
  history_.push_back({{fix.measured, later.empty() ? 0.0 : later.front().speed,
                       later.empty() ? 0.0 : later.front().yaw_rate}, x_, P_});
  for (const OdometryInput& o : later) {
    propagate(o);
    history_.push_back({o, x_, P_});
  }
  return outcome;
}

}  // namespace avp::car
