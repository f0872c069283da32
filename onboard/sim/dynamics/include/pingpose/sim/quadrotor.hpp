#pragma once
// 6-DOF quadrotor simulator close to an AscTec Hummingbird, driven by the same
// VehicleCommand the real low-level board takes. World W: Z up; body B: FLU, origin at the
// centre of gravity (docs/frames.md). Pure class, explicit time steps, no clock, no threads:
// step(cmd, dt) advances exactly dt and is deterministic given the seed and the calls.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "pingpose/common/vehicle.hpp"
#include "pingpose/sim/wind.hpp"

namespace pingpose::sim {

struct QuadrotorParams {
  double mass_kg = 0.57;
  Eigen::Vector3d inertia_kg_m2{0.007, 0.007, 0.012};  // diagonal, body axes
  double gravity_m_s2 = 9.81;
  // "+" configuration: motor 0 on body +x (front), 1 on +y (left), 2 on -x, 3 on -y.
  double arm_length_m = 0.17;
  // Rotor yaw reaction torque per newton of thrust, m (N m / N). Motors 0 and 2 turn one
  // way (their reaction torque is +z), 1 and 3 the other.
  double yaw_torque_per_thrust_m = 0.016;
  // Sum of the four motors' maximum thrust over the weight.
  double thrust_to_weight = 2.5;
  // First-order motor lag, asymmetric: spinning up is faster than braking, s.
  double motor_tau_up_s = 0.0125;
  double motor_tau_down_s = 0.025;
  // Linear drag on the air-relative velocity, expressed per body axis (F_body = -D v_air_body),
  // N/(m/s). Horizontal is larger: it stands for rotor drag (blade flapping).
  Eigen::Vector3d drag_body_n_s_m{0.20, 0.20, 0.10};

  // Emulated AscTec inner loop (runs at integration_rate_hz): roll/pitch PD on the attitude
  // error, torque = J (kp e - kd w), and a P loop on the yaw rate, torque_z = J_z k (r* - r).
  // Defaults give a ~0.04 s (63 %) small-signal roll/pitch step response with the motor lag;
  // large steps are slower because the motors saturate.
  double attitude_kp_1_s2 = 3000.0;
  double attitude_kd_1_s = 130.0;
  double yaw_rate_k_1_s = 20.0;
  // The low-level board clamps commanded roll and pitch to this, rad.
  double max_angle_command_rad = 0.8;

  // Ground contact: height of the body origin above the floor when the vehicle rests on its
  // landing gear, m. The floor is Z = 0.
  double gear_height_m = 0.05;
  // Crash: touching the floor with a downward speed above this, m/s ...
  double crash_touchdown_speed_m_s = 1.0;
  // ... or a tilt (angle between body z and world Z) above this at any time, rad.
  double crash_tilt_rad = 60.0 * 3.14159265358979323846 / 180.0;

  // RK4 rate; step(cmd, dt) subdivides dt into ceil(dt * rate) equal sub-steps, Hz.
  double integration_rate_hz = 1000.0;

  // Empty when valid, else a message naming the key (sim.vehicle.*).
  std::optional<std::string> validate() const;
  double maxMotorThrust_n() const { return thrust_to_weight * mass_kg * gravity_m_s2 / 4.0; }
};

struct VehicleState {
  Eigen::Vector3d position_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_world_m_s = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d rate_body_rad_s = Eigen::Vector3d::Zero();
  std::array<double, 4> motor_thrust_n{0, 0, 0, 0};
  bool on_ground = false;
  bool crashed = false;
  const char* crash_reason = "";  // static string; "" unless crashed
  double crash_time_s = 0;
  double time_s = 0;
  // Extras for logging and a future IMU model.
  Eigen::Vector3d acceleration_world_m_s2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d wind_world_m_s = Eigen::Vector3d::Zero();

  Eigen::Isometry3d T_world_body() const;
  // Angle between body z and world Z, rad.
  double tilt_rad() const;
};

class Quadrotor {
 public:
  // Both params must validate(). The seed drives the wind only.
  Quadrotor(QuadrotorParams params, WindParams wind_params, uint64_t seed);

  // Puts the vehicle at rest at position_world_m with the given yaw, level, at time_s, no
  // crash. At or below gear_height_m it rests on the floor with the motors stopped;
  // above, it starts in trimmed hover (motors at hover thrust). The wind keeps its state.
  // time_s: the simulated time to carry on from (a reset mid-run keeps the clock going).
  void reset(const Eigen::Vector3d& position_world_m, double yaw_rad, double time_s = 0.0);

  // Advances by dt_s (> 0; otherwise nothing happens) holding cmd. Non-finite command
  // fields are treated as motors off. After a crash the motors stop and the vehicle falls
  // to the floor; the crash flags stay until reset(). No heap allocation.
  void step(const VehicleCommand& cmd, double dt_s);

  const VehicleState& state() const { return state_; }
  const QuadrotorParams& params() const { return params_; }
  const Wind& wind() const { return wind_; }
  // The wind, to change its parameters or start a gust (the simulator's operator controls).
  Wind& wind() { return wind_; }
  // Collective thrust that balances gravity, N.
  double hoverThrust_n() const { return params_.mass_kg * params_.gravity_m_s2; }

 private:
  // Integrated state: p(3) v(3) q(4, w x y z) w(3) motors(4).
  using Vec17 = Eigen::Matrix<double, 17, 1>;
  Vec17 derivative(const Vec17& x, const std::array<double, 4>& motor_cmd_n,
                   const Eigen::Vector3d& wind_world_m_s) const;
  std::array<double, 4> innerLoop(const VehicleCommand& cmd) const;
  void subStep(const VehicleCommand& cmd, double h_s);
  void handleContact(double h_s);
  void markCrash(const char* reason);

  QuadrotorParams params_;
  Wind wind_;
  VehicleState state_;
};

}  // namespace pingpose::sim
