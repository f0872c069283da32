#pragma once
// The simulated vehicle's and wind's configuration fields with their allowed values (YAML
// sections sim.vehicle and sim.wind): the one list the config reader and validate() use.
#include <numbers>

#include "pingpose/common/config_range.hpp"
#include "pingpose/sim/quadrotor.hpp"
#include "pingpose/sim/wind.hpp"

namespace pingpose::sim {

template <class V>
void visitFields(V& v, QuadrotorParams& q) {
  constexpr Range kPositive = Range::above(0.0);
  constexpr Range kNonNegative = Range::atLeast(0.0);
  v.number("mass_kg", q.mass_kg, kPositive);
  v.vec3("inertia_kg_m2", q.inertia_kg_m2, kPositive);
  v.number("gravity_m_s2", q.gravity_m_s2, kPositive);
  v.number("arm_length_m", q.arm_length_m, kPositive);
  v.number("yaw_torque_per_thrust_m", q.yaw_torque_per_thrust_m, kPositive);
  // Above 1, else it cannot hover.
  v.number("thrust_to_weight", q.thrust_to_weight, Range::above(1.0));
  v.number("motor_tau_up_s", q.motor_tau_up_s, kPositive);
  v.number("motor_tau_down_s", q.motor_tau_down_s, kPositive);
  v.vec3("drag_body_n_s_m", q.drag_body_n_s_m, kNonNegative);
  v.number("attitude_kp_1_s2", q.attitude_kp_1_s2, kPositive);
  v.number("attitude_kd_1_s", q.attitude_kd_1_s, kNonNegative);
  v.number("yaw_rate_k_1_s", q.yaw_rate_k_1_s, kPositive);
  v.number("max_angle_command_rad", q.max_angle_command_rad, Range::open(0.0, 1.5));
  v.number("gear_height_m", q.gear_height_m, kNonNegative);
  v.number("crash_touchdown_speed_m_s", q.crash_touchdown_speed_m_s, kPositive);
  v.number("crash_tilt_rad", q.crash_tilt_rad, Range::openClosed(0.0, std::numbers::pi));
  v.number("integration_rate_hz", q.integration_rate_hz, Range::atLeast(500.0));
}

template <class V>
void visitFields(V& v, WindParams& w) {
  v.vec3("mean_world_m_s", w.mean_world_m_s);
  v.vec3("turbulence_sigma_m_s", w.turbulence_sigma_m_s, Range::atLeast(0.0));
  v.number("turbulence_tau_s", w.turbulence_tau_s, Range::above(0.0));
  v.number("gust_rate_hz", w.gust_rate_hz, Range::atLeast(0.0));
  v.number("gust_max_m_s", w.gust_max_m_s, Range::atLeast(0.0));
  v.number("gust_min_duration_s", w.gust_min_duration_s, Range::above(0.0));
  v.number("gust_max_duration_s", w.gust_max_duration_s, Range::above(0.0));
  v.boolean("gust_horizontal_only", w.gust_horizontal_only);
}

}  // namespace pingpose::sim
