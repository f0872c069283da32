#include "pingpose/sim/quadrotor.hpp"
#include "pingpose/sim/dynamics_fields.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace pingpose::sim {

namespace {

double yawOf(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

Eigen::Quaterniond levelWithYaw(double yaw_rad) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()));
}

}  // namespace

std::optional<std::string> QuadrotorParams::validate() const {
  return checkRanges(*this);
}

Eigen::Isometry3d VehicleState::T_world_body() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q_world_body.toRotationMatrix();
  T.translation() = position_world_m;
  return T;
}

double VehicleState::tilt_rad() const {
  const Eigen::Matrix3d R = q_world_body.toRotationMatrix();
  return std::acos(std::clamp(R(2, 2), -1.0, 1.0));
}

Quadrotor::Quadrotor(QuadrotorParams params, WindParams wind_params, uint64_t seed)
    : params_(std::move(params)), wind_(std::move(wind_params), seed) {
  assert(!params_.validate());
  reset(Eigen::Vector3d(0, 0, params_.gear_height_m), 0.0);
}

void Quadrotor::reset(const Eigen::Vector3d& position_world_m, double yaw_rad, double time_s) {
  state_ = VehicleState{};
  state_.time_s = time_s;
  state_.position_world_m = position_world_m;
  state_.q_world_body = levelWithYaw(yaw_rad);
  if (position_world_m.z() <= params_.gear_height_m + 1e-9) {
    state_.position_world_m.z() = params_.gear_height_m;
    state_.on_ground = true;
  } else {
    state_.motor_thrust_n.fill(hoverThrust_n() / 4.0);
  }
  state_.wind_world_m_s = wind_.velocity_world_m_s();
}

std::array<double, 4> Quadrotor::innerLoop(const VehicleCommand& cmd) const {
  std::array<double, 4> out{0, 0, 0, 0};
  const bool finite = std::isfinite(cmd.roll_rad) && std::isfinite(cmd.pitch_rad) &&
                      std::isfinite(cmd.yaw_rate_rad_s) && std::isfinite(cmd.thrust_n);
  if (!cmd.motors_on || !finite || state_.crashed) return out;

  const double max_angle = params_.max_angle_command_rad;
  const double roll = std::clamp(cmd.roll_rad, -max_angle, max_angle);
  const double pitch = std::clamp(cmd.pitch_rad, -max_angle, max_angle);
  const Eigen::Quaterniond& q = state_.q_world_body;
  // The board holds roll and pitch relative to the current heading; yaw is rate-controlled.
  const Eigen::Quaterniond q_des = Eigen::AngleAxisd(yawOf(q), Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  Eigen::Quaterniond q_err = q.conjugate() * q_des;
  if (q_err.w() < 0) q_err.coeffs() = -q_err.coeffs();
  const Eigen::Vector3d e_body = 2.0 * q_err.vec();
  const Eigen::Vector3d& w = state_.rate_body_rad_s;
  const Eigen::Vector3d& J = params_.inertia_kg_m2;
  const double R22 = q.toRotationMatrix()(2, 2);

  Eigen::Vector3d tau;
  tau.x() = J.x() * (params_.attitude_kp_1_s2 * e_body.x() - params_.attitude_kd_1_s * w.x());
  tau.y() = J.y() * (params_.attitude_kp_1_s2 * e_body.y() - params_.attitude_kd_1_s * w.y());
  tau.z() = J.z() * params_.yaw_rate_k_1_s * (cmd.yaw_rate_rad_s * R22 - w.z());
  tau += w.cross(J.cwiseProduct(w));

  const double t_max = params_.maxMotorThrust_n();
  const double base = std::clamp(cmd.thrust_n, 0.0, 4.0 * t_max) / 4.0;
  const double L = params_.arm_length_m;
  const double k = params_.yaw_torque_per_thrust_m;
  // Per-motor contributions of roll/pitch torque and of yaw torque ("+" mixer).
  const std::array<double, 4> rp{-tau.y() / (2 * L), tau.x() / (2 * L), tau.y() / (2 * L),
                                 -tau.x() / (2 * L)};
  const std::array<double, 4> yw{tau.z() / (4 * k), -tau.z() / (4 * k), tau.z() / (4 * k),
                                 -tau.z() / (4 * k)};
  // Like the real board without "air mode": the collective is kept; roll/pitch torque is
  // scaled down to fit the motors' range first, then yaw gets what is left.
  auto fit = [t_max](const std::array<double, 4>& from, const std::array<double, 4>& add) {
    double scale = 1.0;
    for (int i = 0; i < 4; ++i) {
      if (add[i] > 0) scale = std::min(scale, std::max(0.0, t_max - from[i]) / add[i]);
      if (add[i] < 0) scale = std::min(scale, std::max(0.0, from[i]) / -add[i]);
    }
    return scale;
  };
  const std::array<double, 4> b{base, base, base, base};
  const double s_rp = fit(b, rp);
  std::array<double, 4> with_rp;
  for (int i = 0; i < 4; ++i) with_rp[i] = base + s_rp * rp[i];
  const double s_yaw = fit(with_rp, yw);
  for (int i = 0; i < 4; ++i) out[i] = std::clamp(with_rp[i] + s_yaw * yw[i], 0.0, t_max);
  return out;
}

Quadrotor::Vec17 Quadrotor::derivative(const Vec17& x, const std::array<double, 4>& motor_cmd_n,
                                       const Eigen::Vector3d& wind_world_m_s) const {
  const Eigen::Vector3d v = x.segment<3>(3);
  const Eigen::Quaterniond q = Eigen::Quaterniond(x[6], x[7], x[8], x[9]).normalized();
  const Eigen::Vector3d w = x.segment<3>(10);
  const Eigen::Matrix3d R = q.toRotationMatrix();
  const Eigen::Vector3d& J = params_.inertia_kg_m2;
  const double L = params_.arm_length_m;
  const double k = params_.yaw_torque_per_thrust_m;
  const double m0 = x[13], m1 = x[14], m2 = x[15], m3 = x[16];

  const Eigen::Vector3d v_air_body = R.transpose() * (v - wind_world_m_s);
  Eigen::Vector3d force_body = -params_.drag_body_n_s_m.cwiseProduct(v_air_body);
  force_body.z() += m0 + m1 + m2 + m3;
  const Eigen::Vector3d tau(L * (m1 - m3), L * (m2 - m0), k * (m0 - m1 + m2 - m3));

  Vec17 dx;
  dx.segment<3>(0) = v;
  dx.segment<3>(3) = R * force_body / params_.mass_kg - Eigen::Vector3d(0, 0, params_.gravity_m_s2);
  const Eigen::Quaterniond qdot = q * Eigen::Quaterniond(0, w.x(), w.y(), w.z());
  dx[6] = 0.5 * qdot.w();
  dx[7] = 0.5 * qdot.x();
  dx[8] = 0.5 * qdot.y();
  dx[9] = 0.5 * qdot.z();
  dx.segment<3>(10) = (tau - w.cross(J.cwiseProduct(w))).cwiseQuotient(J);
  for (int i = 0; i < 4; ++i) {
    const double m = x[13 + i];
    const double tau_m = motor_cmd_n[i] > m ? params_.motor_tau_up_s : params_.motor_tau_down_s;
    dx[13 + i] = (motor_cmd_n[i] - m) / tau_m;
  }
  return dx;
}

void Quadrotor::markCrash(const char* reason) {
  if (state_.crashed) return;
  state_.crashed = true;
  state_.crash_reason = reason;
  state_.crash_time_s = state_.time_s;
}

void Quadrotor::subStep(const VehicleCommand& cmd, double h) {
  const std::array<double, 4> motor_cmd = innerLoop(cmd);
  const Eigen::Vector3d wind = wind_.velocity_world_m_s();
  VehicleState& s = state_;

  if (s.on_ground) {
    // Friction and the landing gear hold the vehicle: it neither slides nor tips. Only the
    // motors evolve, until their thrust exceeds the weight.
    double total = 0;
    for (int i = 0; i < 4; ++i) {
      const double tau_m =
          motor_cmd[i] > s.motor_thrust_n[i] ? params_.motor_tau_up_s : params_.motor_tau_down_s;
      s.motor_thrust_n[i] += (motor_cmd[i] - s.motor_thrust_n[i]) * (1.0 - std::exp(-h / tau_m));
      total += s.motor_thrust_n[i];
    }
    s.acceleration_world_m_s2.setZero();
    if (total > hoverThrust_n() && !s.crashed) s.on_ground = false;
  } else {
    Vec17 x;
    x.segment<3>(0) = s.position_world_m;
    x.segment<3>(3) = s.velocity_world_m_s;
    x[6] = s.q_world_body.w();
    x[7] = s.q_world_body.x();
    x[8] = s.q_world_body.y();
    x[9] = s.q_world_body.z();
    x.segment<3>(10) = s.rate_body_rad_s;
    for (int i = 0; i < 4; ++i) x[13 + i] = s.motor_thrust_n[i];

    const Vec17 k1 = derivative(x, motor_cmd, wind);
    const Vec17 k2 = derivative(x + 0.5 * h * k1, motor_cmd, wind);
    const Vec17 k3 = derivative(x + 0.5 * h * k2, motor_cmd, wind);
    const Vec17 k4 = derivative(x + h * k3, motor_cmd, wind);
    const Vec17 xn = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);

    const Eigen::Vector3d v_old = s.velocity_world_m_s;
    s.position_world_m = xn.segment<3>(0);
    s.velocity_world_m_s = xn.segment<3>(3);
    s.q_world_body = Eigen::Quaterniond(xn[6], xn[7], xn[8], xn[9]).normalized();
    s.rate_body_rad_s = xn.segment<3>(10);
    for (int i = 0; i < 4; ++i) s.motor_thrust_n[i] = std::max(0.0, xn[13 + i]);
    s.acceleration_world_m_s2 = (s.velocity_world_m_s - v_old) / h;

    if (s.tilt_rad() > params_.crash_tilt_rad) markCrash("tilt over sim.vehicle.crash_tilt");
    if (s.position_world_m.z() <= params_.gear_height_m) {
      if (-s.velocity_world_m_s.z() > params_.crash_touchdown_speed_m_s)
        markCrash("touchdown faster than sim.vehicle.crash_touchdown_speed");
      s.position_world_m.z() = params_.gear_height_m;
      s.velocity_world_m_s.setZero();
      s.rate_body_rad_s.setZero();
      s.q_world_body = levelWithYaw(yawOf(s.q_world_body));
      s.acceleration_world_m_s2.setZero();
      s.on_ground = true;
    }
  }
  wind_.step(h);
  s.time_s += h;
  s.wind_world_m_s = wind_.velocity_world_m_s();
}

void Quadrotor::step(const VehicleCommand& cmd, double dt_s) {
  if (!(std::isfinite(dt_s) && dt_s > 0)) return;
  const int n = std::max(1, static_cast<int>(std::ceil(dt_s * params_.integration_rate_hz - 1e-9)));
  const double h = dt_s / n;
  for (int i = 0; i < n; ++i) subStep(cmd, h);
}

}  // namespace pingpose::sim
