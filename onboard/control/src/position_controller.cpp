#include "pingpose/control/position_controller.hpp"
#include "pingpose/control/control_fields.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "pingpose/common/transforms.hpp"

namespace pingpose {

std::optional<std::string> PositionControllerConfig::validate() const {
  if (auto e = roll.validate("roll")) return e;
  if (auto e = pitch.validate("pitch")) return e;
  if (auto e = yaw.validate("yaw")) return e;
  if (auto e = thrust.validate("thrust")) return e;
  if (auto e = checkRanges(*this)) return e;
  if (!(thrust_max_n > hoverThrust_n()))
    return std::string("thrust_max_n: must exceed the hover thrust mass_kg * gravity_m_s2");
  if (!(thrust_min_n < hoverThrust_n()))
    return std::string("thrust_min_n: must be below the hover thrust mass_kg * gravity_m_s2");
  return std::nullopt;
}

PositionController::PositionController(const PositionControllerConfig& config) {
  setConfig(config);
}

void PositionController::setConfig(const PositionControllerConfig& config) {
  assert(!config.validate());
  config_ = config;
  pidRef(Axis::kRoll).setGains(config_.roll);
  pidRef(Axis::kPitch).setGains(config_.pitch);
  pidRef(Axis::kYaw).setGains(config_.yaw);
  pidRef(Axis::kThrust).setGains(config_.thrust);
  applyLimits();
}

void PositionController::setGains(Axis axis, const PidGains& gains) {
  switch (axis) {
    case Axis::kRoll:
      config_.roll = gains;
      break;
    case Axis::kPitch:
      config_.pitch = gains;
      break;
    case Axis::kYaw:
      config_.yaw = gains;
      break;
    case Axis::kThrust:
      config_.thrust = gains;
      break;
  }
  pidRef(axis).setGains(gains);
  applyLimits();
}

void PositionController::applyLimits() {
  auto limited = [](PidGains g, double lo, double hi) {
    g.output_min = lo;
    g.output_max = hi;
    return g;
  };
  const double tilt = config_.max_tilt_rad;
  const double hover = config_.hoverThrust_n();
  config_.roll = limited(config_.roll, -tilt, tilt);
  config_.pitch = limited(config_.pitch, -tilt, tilt);
  config_.yaw = limited(config_.yaw, -config_.max_yaw_rate_rad_s, config_.max_yaw_rate_rad_s);
  config_.yaw.wrap_angle = true;
  config_.thrust =
      limited(config_.thrust, config_.thrust_min_n - hover, config_.thrust_max_n - hover);
  pidRef(Axis::kRoll).setGains(config_.roll);
  pidRef(Axis::kPitch).setGains(config_.pitch);
  pidRef(Axis::kYaw).setGains(config_.yaw);
  pidRef(Axis::kThrust).setGains(config_.thrust);
}

void PositionController::reset() {
  for (Pid& p : pids_) p.reset();
  status_ = PositionControlStatus{};
  last_command_ = VehicleCommand{};
}

void PositionController::resetDerivatives() {
  for (Pid& p : pids_) p.resetDerivative();
}

double PositionController::hoverThrustEstimate_n() const {
  return config_.hoverThrust_n() + pid(Axis::kThrust).status().i;
}

VehicleCommand PositionController::update(
    const Eigen::Isometry3d& T_world_body, const PositionSetpoint& setpoint, double dt_s,
    const std::optional<Eigen::Vector3d>& velocity_world_m_s) {
  const Eigen::Vector3d p = T_world_body.translation();
  const bool finite = p.allFinite() && T_world_body.linear().allFinite() &&
                      setpoint.position_world_m.allFinite() && std::isfinite(setpoint.yaw_rad) &&
                      std::isfinite(dt_s) && dt_s > 0 &&
                      (!velocity_world_m_s || velocity_world_m_s->allFinite());
  if (!finite) {
    // Let every PID count the rejection, then hold.
    for (Pid& pid : pids_) pid.update(0, 0, std::nan(""));
    status_.roll = pid(Axis::kRoll).status();
    status_.pitch = pid(Axis::kPitch).status();
    status_.yaw = pid(Axis::kYaw).status();
    status_.thrust = pid(Axis::kThrust).status();
    return last_command_;
  }

  const Eigen::Vector3d rpy = rollPitchYaw(T_world_body.linear());
  const double yaw = rpy.z();
  const bool have_velocity = velocity_world_m_s.has_value();
  const Eigen::Vector3d velocity =
      have_velocity ? *velocity_world_m_s : Eigen::Vector3d(Eigen::Vector3d::Zero());

  // Differencing the rotated position would turn yaw motion into fake velocity; so rotate
  // the world position, setpoint and velocity into the yaw frame and give the rate to the PID.
  const Eigen::Matrix3d R_yaw_world =
      Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d p_y = R_yaw_world * p;
  const Eigen::Vector3d sp_y = R_yaw_world * setpoint.position_world_m;
  const Eigen::Vector3d v_y = R_yaw_world * velocity;
  // No velocity: no velocity term (a PID differencing its yaw-frame input would read yaw
  // motion as velocity).
  auto rate = [&](int k) { return have_velocity ? v_y[k] : 0.0; };

  // Positive pitch (nose down in FLU) accelerates towards +x; positive roll towards -y.
  const double pitch_cmd = pidRef(Axis::kPitch).update(sp_y.x(), p_y.x(), dt_s, rate(0));
  const double roll_cmd = -pidRef(Axis::kRoll).update(sp_y.y(), p_y.y(), dt_s, rate(1));
  const double yaw_rate_cmd = pidRef(Axis::kYaw).update(setpoint.yaw_rad, yaw, dt_s);
  const double dthrust = pidRef(Axis::kThrust).update(sp_y.z(), p_y.z(), dt_s, rate(2));
  const double cos_tilt =
      std::max(std::cos(rpy.x()) * std::cos(rpy.y()), config_.min_tilt_compensation_cos);
  const double thrust = std::clamp((config_.hoverThrust_n() + dthrust) / cos_tilt,
                                   config_.thrust_min_n, config_.thrust_max_n);

  VehicleCommand cmd;
  cmd.roll_rad = roll_cmd;
  cmd.pitch_rad = pitch_cmd;
  cmd.yaw_rate_rad_s = yaw_rate_cmd;
  cmd.thrust_n = thrust;
  cmd.motors_on = true;
  last_command_ = cmd;

  status_.roll = pid(Axis::kRoll).status();
  status_.pitch = pid(Axis::kPitch).status();
  status_.yaw = pid(Axis::kYaw).status();
  status_.thrust = pid(Axis::kThrust).status();
  status_.error_yaw_frame_m = sp_y - p_y;
  status_.yaw_error_rad = wrapAngle(setpoint.yaw_rad - yaw);
  status_.command = cmd;
  return cmd;
}

}  // namespace pingpose
