#pragma once
// The vehicle state the flight manager and the position controller fly on: the one output of
// the state-estimation stage (pingpose/estimator/state_estimator.hpp), produced once per tick.
#include <Eigen/Geometry>
#include <optional>

namespace pingpose {

struct StateEstimate {
  bool valid = false;  // false: no pose to fly on this tick (pattern not found, or refused)
  // At the tick's time (predicted over the camera latency when the filter runs).
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  double confidence = 0;  // [0, 1] of the newest pose estimate
  // W, m/s. None before the stage has one (the first pose without the filter); consumers
  // then difference nothing themselves and fly without a velocity term.
  std::optional<Eigen::Vector3d> velocity_world_m_s;
  double yaw_rate_rad_s = 0;
  // Variances per W axis (filter's covariance diagonal, at the tick's time); 0: unknown
  // (without the filter).
  Eigen::Vector3d position_var_m2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_var_m2_s2 = Eigen::Vector3d::Zero();
  double yaw_var_rad2 = 0;
  // Seconds from the exposure of the newest accepted pose to the tick's time; infinite
  // before any.
  double age_s = 0;
  // Vertical speed from the vehicle's inertial sensors, dead-reckoned from the last pose
  // (W, m/s), when the vehicle link reports acceleration. The pose-loss failsafe holds its
  // descent rate on it instead of flying a planned open-loop thrust.
  std::optional<double> inertial_vertical_velocity_m_s;
};

}  // namespace pingpose
