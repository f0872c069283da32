#include "pingpose/estimator/pose_filter.hpp"
#include "pingpose/estimator/estimator_fields.hpp"

#include <cmath>

#include "pingpose/common/transforms.hpp"

namespace pingpose {

std::optional<std::string> PoseFilterConfig::validate() const {
  return checkRanges(*this);
}

PoseFilter::PoseFilter(const PoseFilterConfig& config) : config_(config) {}

void PoseFilter::predictAxis(Axis* a, double dt, double q) const {
  // x' = x + v dt; P' = F P F^T + Q with the discrete white-acceleration Q.
  a->x += a->v * dt;
  const double dt2 = dt * dt, dt3 = dt2 * dt, dt4 = dt3 * dt;
  const double p00 = a->p00 + 2 * dt * a->p01 + dt2 * a->p11 + 0.25 * dt4 * q;
  const double p01 = a->p01 + dt * a->p11 + 0.5 * dt3 * q;
  const double p11 = a->p11 + dt2 * q;
  a->p00 = p00;
  a->p01 = p01;
  a->p11 = p11;
}

double PoseFilter::gateStat(const Axis& a, double z, double r) {
  const double s = a.p00 + r;
  return (z - a.x) * (z - a.x) / s;
}

void PoseFilter::correctAxis(Axis* a, double z, double r) {
  const double s = a->p00 + r;
  const double k0 = a->p00 / s, k1 = a->p01 / s;
  const double y = z - a->x;
  a->x += k0 * y;
  a->v += k1 * y;
  const double p00 = (1 - k0) * a->p00;
  const double p01 = (1 - k0) * a->p01;
  const double p11 = a->p11 - k1 * a->p01;
  a->p00 = p00;
  a->p01 = p01;
  a->p11 = p11;
}

bool PoseFilter::update(double t_s, const Eigen::Isometry3d& T) {
  if (!std::isfinite(t_s) || !T.matrix().allFinite()) return false;
  const Eigen::Vector3d p = T.translation();
  const Eigen::Vector3d rpy = rollPitchYaw(T.linear());
  const double r_pos = config_.position_noise_m * config_.position_noise_m;
  const double r_yaw = config_.yaw_noise_rad * config_.yaw_noise_rad;
  const bool stale = initialised_ && (t_s - t_ > config_.max_gap_s || t_s < t_);
  if (!initialised_ || stale) {
    for (int k = 0; k < 3; ++k) axes_[k] = Axis{p[k], 0.0, r_pos, 0.0, 1.0};
    axes_[3] = Axis{rpy[2], 0.0, r_yaw, 0.0, 1.0};
    roll_ = rpy[0];
    pitch_ = rpy[1];
    t_ = t_s;
    initialised_ = true;
    refused_in_row_ = 0;
    return true;
  }
  const double dt = t_s - t_;
  std::array<Axis, 4> pred = axes_;
  const double q = config_.accel_noise_m_s2 * config_.accel_noise_m_s2;
  const double q_yaw = config_.yaw_accel_noise_rad_s2 * config_.yaw_accel_noise_rad_s2;
  for (int k = 0; k < 3; ++k) predictAxis(&pred[k], dt, q);
  predictAxis(&pred[3], dt, q_yaw);
  // Yaw innovations are wrapped: measure relative to the prediction.
  const double yaw_z = pred[3].x + wrapAngle(rpy[2] - pred[3].x);
  double worst = 0;
  for (int k = 0; k < 3; ++k) worst = std::max(worst, gateStat(pred[k], p[k], r_pos));
  worst = std::max(worst, gateStat(pred[3], yaw_z, r_yaw));
  const double gate = config_.gate_sigma * config_.gate_sigma;
  if (worst > gate && refused_in_row_ < config_.max_refused) {
    ++refused_in_row_;
    ++refused_total_;
    return false;
  }
  if (worst > gate) {
    // The measurements agree with each other, not with the filter: start again from them.
    initialised_ = false;
    return update(t_s, T);
  }
  refused_in_row_ = 0;
  for (int k = 0; k < 3; ++k) correctAxis(&pred[k], p[k], r_pos);
  correctAxis(&pred[3], yaw_z, r_yaw);
  pred[3].x = wrapAngle(pred[3].x);
  axes_ = pred;
  roll_ = rpy[0];
  pitch_ = rpy[1];
  t_ = t_s;
  return true;
}

FilteredPose PoseFilter::predict(double t_s) const {
  FilteredPose out;
  if (!initialised_ || !(t_s - t_ <= config_.max_gap_s)) return out;
  const double dt = std::max(0.0, t_s - t_);
  Eigen::Vector3d p, v;
  for (int k = 0; k < 3; ++k) {
    p[k] = axes_[k].x + axes_[k].v * dt;
    v[k] = axes_[k].v;
  }
  const double yaw = wrapAngle(axes_[3].x + axes_[3].v * dt);
  const double q = config_.accel_noise_m_s2 * config_.accel_noise_m_s2;
  const double q_yaw = config_.yaw_accel_noise_rad_s2 * config_.yaw_accel_noise_rad_s2;
  for (int k = 0; k < 4; ++k) {
    Axis a = axes_[static_cast<std::size_t>(k)];
    predictAxis(&a, dt, k < 3 ? q : q_yaw);
    if (k < 3) {
      out.position_var_m2[k] = a.p00;
      out.velocity_var_m2_s2[k] = a.p11;
    } else {
      out.yaw_var_rad2 = a.p00;
    }
  }
  out.valid = true;
  out.T_world_body = makeT_world_body(p, roll_, pitch_, yaw);
  out.velocity_world_m_s = v;
  out.yaw_rate_rad_s = axes_[3].v;
  return out;
}

}  // namespace pingpose
