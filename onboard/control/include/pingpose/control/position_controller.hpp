#pragma once
// The paper's four independent PID loops: position and yaw from the estimated pose to the
// AscTec command (roll angle, pitch angle, yaw rate, collective thrust).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "pingpose/common/axis.hpp"
#include "pingpose/common/vehicle.hpp"
#include "pingpose/control/pid.hpp"

namespace pingpose {

struct PositionSetpoint {
  Eigen::Vector3d position_world_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0;
};

struct PositionControllerConfig {
  // Units: roll, pitch: rad per m of error (kd: rad per m/s); yaw: rad/s per rad; thrust:
  // N per m (kd: N per m/s) on top of the hover feed-forward. The output_min/output_max of
  // these gains are ignored: the limits below set them.
  // Defaults tuned on the default simulator at 60 Hz with 2 frames of latency and up to
  // 1 cm of position noise; the 2 Hz derivative low-pass is what makes differenced noisy
  // positions usable.
  PidGains roll{
      .kp = 1.0, .ki = 0.4, .kd = 0.6, .integral_limit = 0.1, .derivative_cutoff_hz = 2.0};
  PidGains pitch{
      .kp = 1.0, .ki = 0.4, .kd = 0.6, .integral_limit = 0.1, .derivative_cutoff_hz = 2.0};
  PidGains yaw{.kp = 2.5, .ki = 0.2, .kd = 0.0, .integral_limit = 0.3, .wrap_angle = true};
  PidGains thrust{
      .kp = 6.0, .ki = 3.0, .kd = 3.5, .integral_limit = 2.0, .derivative_cutoff_hz = 2.0};
  // Hover feed-forward mass * gravity, N.
  double mass_kg = 0.57;
  double gravity_m_s2 = 9.81;
  double max_tilt_rad = 0.35;       // |roll|, |pitch| command limit (20 deg)
  double max_yaw_rate_rad_s = 1.0;  // |yaw rate| command limit
  double thrust_min_n = 1.0;        // collective thrust command limits, N
  double thrust_max_n = 11.0;
  // The tilt compensation 1/(cos roll cos pitch) is capped at 1/this.
  double min_tilt_compensation_cos = 0.7;

  // Empty when valid, else a message naming the key (control.*).
  std::optional<std::string> validate() const;
  double hoverThrust_n() const { return mass_kg * gravity_m_s2; }
};

struct PositionControlStatus {
  PidStatus roll, pitch, yaw, thrust;
  // Setpoint minus position in the yaw-aligned frame (x forward, y left, z up), m.
  Eigen::Vector3d error_yaw_frame_m = Eigen::Vector3d::Zero();
  double yaw_error_rad = 0;  // wrapped to (-pi, pi]
  VehicleCommand command;
};

class PositionController {
 public:
  // config must validate().
  explicit PositionController(const PositionControllerConfig& config = {});

  // One control step. T_world_body: the estimated body pose (position and attitude; roll
  // and pitch are used only for the tilt compensation). velocity_world_m_s: the state
  // estimate's velocity in W (state_estimate.hpp); without one the position loops have no
  // velocity (D) term. Returns motors_on = true and every field within the limits.
  // Non-finite input or dt_s <= 0: returns the last command unchanged (the PIDs count the
  // rejection). No heap allocation.
  VehicleCommand update(const Eigen::Isometry3d& T_world_body, const PositionSetpoint& setpoint,
                        double dt_s,
                        const std::optional<Eigen::Vector3d>& velocity_world_m_s = std::nullopt);

  // Live changes, bumpless for ki (see Pid::setGains). gains must validate().
  void setGains(Axis axis, const PidGains& gains);
  // Replaces gains and limits; config must validate().
  void setConfig(const PositionControllerConfig& config);
  const PositionControllerConfig& config() const { return config_; }

  // Clears integrals and derivative memory (e.g. before take-off).
  void reset();
  // Forgets the derivative memory of every loop and the last position (keeps integrals),
  // e.g. when the pose comes back after a gap.
  void resetDerivatives();
  // Thrust that currently holds the height by the integrator's learning: mass * g plus the
  // thrust loop's integral, N. A trim for open-loop phases.
  double hoverThrustEstimate_n() const;

  const PositionControlStatus& status() const { return status_; }
  const Pid& pid(Axis axis) const { return pids_[static_cast<int>(axis)]; }

 private:
  void applyLimits();
  Pid& pidRef(Axis axis) { return pids_[static_cast<int>(axis)]; }

  PositionControllerConfig config_;
  Pid pids_[4];
  PositionControlStatus status_;
  VehicleCommand last_command_;
};

}  // namespace pingpose
