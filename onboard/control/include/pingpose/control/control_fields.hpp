#pragma once
// The control, flight-manager and envelope configuration fields with their allowed values
// (YAML sections control, flight and flight.envelope): the one list the config reader and
// the validate() functions both use. validate() adds only the rules spanning several fields.
#include "pingpose/common/config_range.hpp"
#include "pingpose/control/envelope.hpp"
#include "pingpose/control/flight_manager.hpp"
#include "pingpose/control/pid.hpp"
#include "pingpose/control/position_controller.hpp"

namespace pingpose {

// output_min/output_max and wrap_angle are set by the controller, not configured.
template <class V>
void visitFields(V& v, PidGains& g) {
  v.number("kp", g.kp, Range::atLeast(0.0));
  v.number("ki", g.ki, Range::atLeast(0.0));
  v.number("kd", g.kd, Range::atLeast(0.0));
  // Infinite = no limit (the default of a bare PidGains).
  v.number("integral_limit", g.integral_limit, Range::atLeast(0.0).orInfinite());
  // 0 = no derivative filter.
  v.number("derivative_cutoff_hz", g.derivative_cutoff_hz, Range::atLeast(0.0));
}

template <class V>
void visitFields(V& v, PositionControllerConfig& c) {
  auto roll = v.child("roll");
  visitFields(roll, c.roll);
  auto pitch = v.child("pitch");
  visitFields(pitch, c.pitch);
  auto yaw = v.child("yaw");
  visitFields(yaw, c.yaw);
  auto thrust = v.child("thrust");
  visitFields(thrust, c.thrust);
  v.number("mass_kg", c.mass_kg, Range::above(0.0));
  v.number("gravity_m_s2", c.gravity_m_s2, Range::above(0.0));
  v.number("max_tilt_rad", c.max_tilt_rad, Range::open(0.0, 1.2));
  v.number("max_yaw_rate_rad_s", c.max_yaw_rate_rad_s, Range::above(0.0));
  v.number("thrust_min_n", c.thrust_min_n, Range::atLeast(0.0));
  v.number("thrust_max_n", c.thrust_max_n, Range::above(0.0));
  v.number("min_tilt_compensation_cos", c.min_tilt_compensation_cos, Range::openClosed(0.0, 1.0));
}

template <class V>
void visitFields(V& v, FlightManagerConfig& f) {
  constexpr Range kPositive = Range::above(0.0);
  constexpr Range kNonNegative = Range::atLeast(0.0);
  v.number("min_confidence", f.min_confidence, Range::closed(0.0, 1.0));
  v.number("pose_timeout_s", f.pose_timeout_s, kPositive);
  v.number("pose_coast_s", f.pose_coast_s, kNonNegative);
  v.number("pose_recover_s", f.pose_recover_s, kNonNegative);
  v.number("link_timeout_s", f.link_timeout_s, kPositive);
  v.number("link_hold_s", f.link_hold_s, kNonNegative);
  v.number("takeoff_rate_m_s", f.takeoff_rate_m_s, kPositive);
  v.number("landing_rate_m_s", f.landing_rate_m_s, kPositive);
  v.number("setpoint_speed_xy_m_s", f.setpoint_speed_xy_m_s, kPositive);
  v.number("setpoint_yaw_rate_rad_s", f.setpoint_yaw_rate_rad_s, kPositive);
  v.boolean("yaw_towards_pattern", f.yaw_towards_pattern);
  v.number("takeoff_tolerance_m", f.takeoff_tolerance_m, kPositive);
  v.number("takeoff_timeout_s", f.takeoff_timeout_s, kPositive);
  v.number("airborne_height_m", f.airborne_height_m, kPositive);
  v.number("min_takeoff_height_m", f.min_takeoff_height_m, kPositive);
  v.number("max_height_m", f.max_height_m, kPositive);
  v.number("idle_thrust_n", f.idle_thrust_n, kNonNegative);
  v.number("landing_push_below_m", f.landing_push_below_m, kNonNegative);
  v.number("touchdown_height_margin_m", f.touchdown_height_margin_m, kPositive);
  v.number("touchdown_speed_m_s", f.touchdown_speed_m_s, kPositive);
  v.number("touchdown_time_s", f.touchdown_time_s, kNonNegative);
  v.number("velocity_filter_hz", f.velocity_filter_hz, kPositive);
  v.number("failsafe_touchdown_speed_m_s", f.failsafe_touchdown_speed_m_s, kPositive);
  v.number("failsafe_descent_speed_m_s", f.failsafe_descent_speed_m_s, kPositive);
  v.number("failsafe_descent_gain_1_s", f.failsafe_descent_gain_1_s, kNonNegative);
  v.number("trim_filter_tau_s", f.trim_filter_tau_s, kPositive);
  v.number("failsafe_min_descent_accel_m_s2", f.failsafe_min_descent_accel_m_s2, kPositive);
  v.number("failsafe_time_margin", f.failsafe_time_margin, Range::atLeast(1.0));
  v.number("failsafe_max_descent_s", f.failsafe_max_descent_s, kPositive);
  v.number("nominal_dt_s", f.nominal_dt_s, kPositive);
  v.number("max_dt_s", f.max_dt_s, kPositive);
}

// `enabled` belongs to the agent (AgentCoreConfig::envelope_enabled), read beside these.
template <class V>
void visitFields(V& v, EnvelopeConfig& e) {
  v.number("margin_px", e.margin_px, Range::atLeast(0.0));
  v.number("tilt_margin_rad", e.tilt_margin_rad, Range::closed(0.0, 0.5));
  v.number("move_tilt_rad", e.move_tilt_rad, Range::closed(0.0, 0.5));
  v.number("max_distance_m", e.max_distance_m, Range::above(0.0));
  v.number("position_tolerance_m", e.position_tolerance_m, Range::closed(0.0, 1.0));
  v.number("vertical_tolerance_m", e.vertical_tolerance_m, Range::closed(0.0, 1.0));
  v.number("path_step_m", e.path_step_m, Range::closed(0.005, 1.0));
}

}  // namespace pingpose
