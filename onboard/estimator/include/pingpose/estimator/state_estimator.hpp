#pragma once
// The state-estimation stage between the estimator and the flight manager: one place that
// turns pose estimates (and the vehicle's inertial data, when its link has any) into the
// StateEstimate that the flight manager and the controller fly on. With the filter on, the
// constant-velocity Kalman filter (pose_filter.hpp) gives position, velocity and their
// variances, predicted to the tick's time; with it off, the pose passes through and the
// velocity is the differenced, low-passed position. Pure class: time comes from the caller;
// no allocation.
#include <Eigen/Geometry>
#include <optional>

#include "pingpose/common/state_estimate.hpp"
#include "pingpose/estimator/pose_filter.hpp"

namespace pingpose {

struct StateEstimatorConfig {
  PoseFilterConfig filter;
  // Filter off: low-pass corner of the differenced position, and the longest gap between
  // two poses that is still differenced (a longer one restarts the velocity).
  double velocity_filter_hz = 5.0;
  double max_difference_gap_s = 0.2;
};

// One tick's estimator output.
struct PoseMeasurement {
  bool found = false;
  double exposure_time_s = 0;  // middle of the frame's exposure
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  double confidence = 0;
};

class StateEstimator {
 public:
  explicit StateEstimator(const StateEstimatorConfig& config = {});

  // This tick (time now_s, non-decreasing): its pose measurement and the vehicle's inertial
  // acceleration (W, gravity removed) if the link has one. The result is valid until the
  // next call.
  const StateEstimate& update(double now_s, const PoseMeasurement& pose,
                              const std::optional<Eigen::Vector3d>& acceleration_world_m_s2);
  // The last update's measurement passed the filter's gate (filter off: was found).
  bool accepted() const { return accepted_; }
  const StateEstimate& last() const { return out_; }
  // Forgets everything (the vehicle was put back: the reset command).
  void reset();
  const StateEstimatorConfig& config() const { return config_; }

 private:
  void differencedVelocity(double now_s, const PoseMeasurement& pose);

  StateEstimatorConfig config_;
  PoseFilter filter_;
  StateEstimate out_;
  bool accepted_ = false;
  // Newest accepted pose's exposure time, for age_s.
  std::optional<double> accepted_exposure_s_;
  // Filter off: the previous found pose (tick time) and the low-passed velocity.
  bool have_previous_ = false;
  double previous_time_s_ = 0;
  Eigen::Vector3d previous_position_m_ = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> differenced_velocity_;
  // Inertial dead reckoning of the vertical speed, over the measured tick intervals.
  std::optional<double> inertial_vz_m_s_;
  std::optional<double> last_update_s_;
};

}  // namespace pingpose
