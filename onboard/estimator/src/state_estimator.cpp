#include "pingpose/estimator/state_estimator.hpp"

#include <cmath>
#include <limits>

namespace pingpose {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

StateEstimator::StateEstimator(const StateEstimatorConfig& config)
    : config_(config), filter_(config.filter) {}

void StateEstimator::reset() {
  filter_.reset();
  out_ = StateEstimate{};
  accepted_ = false;
  accepted_exposure_s_.reset();
  have_previous_ = false;
  differenced_velocity_.reset();
  inertial_vz_m_s_.reset();
  last_update_s_.reset();
}

void StateEstimator::differencedVelocity(double now_s, const PoseMeasurement& pose) {
  const Eigen::Vector3d p = pose.T_world_body.translation();
  if (have_previous_ && now_s - previous_time_s_ <= config_.max_difference_gap_s &&
      now_s > previous_time_s_) {
    const double gap = now_s - previous_time_s_;
    const Eigen::Vector3d raw = (p - previous_position_m_) / gap;
    if (!differenced_velocity_) {
      differenced_velocity_ = raw;
    } else {
      const double alpha = 1.0 - std::exp(-2.0 * kPi * config_.velocity_filter_hz * gap);
      *differenced_velocity_ += alpha * (raw - *differenced_velocity_);
    }
  } else {
    differenced_velocity_.reset();
  }
  previous_position_m_ = p;
  previous_time_s_ = now_s;
  have_previous_ = true;
}

const StateEstimate& StateEstimator::update(
    double now_s, const PoseMeasurement& pose,
    const std::optional<Eigen::Vector3d>& acceleration_world_m_s2) {
  StateEstimate& s = out_;
  s.confidence = pose.confidence;
  if (config_.filter.enabled) {
    accepted_ = pose.found && filter_.update(pose.exposure_time_s, pose.T_world_body);
    const FilteredPose fp = filter_.predict(now_s);
    s.valid = accepted_ && fp.valid;
    s.T_world_body = fp.T_world_body;
    s.velocity_world_m_s = fp.velocity_world_m_s;
    s.yaw_rate_rad_s = fp.yaw_rate_rad_s;
    s.position_var_m2 = fp.position_var_m2;
    s.velocity_var_m2_s2 = fp.velocity_var_m2_s2;
    s.yaw_var_rad2 = fp.yaw_var_rad2;
  } else {
    accepted_ = pose.found;
    s.valid = pose.found;
    s.T_world_body = pose.T_world_body;
    if (pose.found) differencedVelocity(now_s, pose);
    s.velocity_world_m_s = differenced_velocity_;
    s.yaw_rate_rad_s = 0;
    s.position_var_m2.setZero();
    s.velocity_var_m2_s2.setZero();
    s.yaw_var_rad2 = 0;
  }
  if (accepted_) accepted_exposure_s_ = pose.exposure_time_s;
  s.age_s = accepted_exposure_s_ ? now_s - *accepted_exposure_s_
                                 : std::numeric_limits<double>::infinity();

  // Vertical speed for the pose-loss failsafe: the state's while there is a pose, then
  // dead-reckoned from the accelerometer over the measured tick intervals.
  if (acceleration_world_m_s2) {
    if (s.valid && s.velocity_world_m_s) {
      inertial_vz_m_s_ = s.velocity_world_m_s->z();
    } else if (inertial_vz_m_s_ && last_update_s_ && now_s > *last_update_s_) {
      *inertial_vz_m_s_ += acceleration_world_m_s2->z() * (now_s - *last_update_s_);
    }
    s.inertial_vertical_velocity_m_s = inertial_vz_m_s_;
  } else {
    s.inertial_vertical_velocity_m_s.reset();
  }
  last_update_s_ = now_s;
  return s;
}

}  // namespace pingpose
