#pragma once
// A constant-velocity Kalman filter on the vehicle pose estimates (the paper's "future work"):
// smooth position and velocity for the controller, forward prediction over the camera's
// latency, and an innovation gate that refuses single-frame jumps (a small planar pattern
// seen from afar has a two-fold tilt ambiguity that noise can flip for one frame).
// Position per world axis and yaw are filtered; roll and pitch pass through. Pure class:
// time comes from the caller; no allocation.
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>

namespace pingpose {

struct PoseFilterConfig {
  bool enabled = true;
  double accel_noise_m_s2 = 3.0;  // white-acceleration process noise, per axis
  double yaw_accel_noise_rad_s2 = 3.0;
  double position_noise_m = 0.006;  // measurement noise, per axis
  double yaw_noise_rad = 0.006;
  double gate_sigma = 5.0;  // innovations beyond this many sigma are refused
  int max_refused = 3;      // after this many refusals in a row: reset to the measurement
  double max_gap_s = 0.5;   // no measurement this long: reset on the next one
  std::optional<std::string> validate() const;
};

struct FilteredPose {
  bool valid = false;
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();  // at the requested time
  Eigen::Vector3d velocity_world_m_s = Eigen::Vector3d::Zero();
  double yaw_rate_rad_s = 0;
  // The covariance diagonal propagated to the requested time.
  Eigen::Vector3d position_var_m2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_var_m2_s2 = Eigen::Vector3d::Zero();
  double yaw_var_rad2 = 0;
};

class PoseFilter {
 public:
  explicit PoseFilter(const PoseFilterConfig& config = {});

  // A measurement taken at time t_s (the frame's exposure time). Returns false when the
  // gate refused it (the filter keeps predicting).
  bool update(double t_s, const Eigen::Isometry3d& T_world_body);
  // The state predicted to time t_s (>= the last measurement), e.g. now, to compensate the
  // camera latency. Invalid before the first measurement or after max_gap_s without one.
  FilteredPose predict(double t_s) const;

  void reset() { initialised_ = false; }
  int refusedTotal() const { return refused_total_; }
  const PoseFilterConfig& config() const { return config_; }

 private:
  struct Axis {
    double x = 0, v = 0;
    double p00 = 0, p01 = 0, p11 = 0;
  };
  void predictAxis(Axis* a, double dt, double q) const;
  static double gateStat(const Axis& a, double z, double r);
  static void correctAxis(Axis* a, double z, double r);

  PoseFilterConfig config_;
  std::array<Axis, 4> axes_;  // x, y, z, yaw
  double roll_ = 0, pitch_ = 0;
  double t_ = 0;
  bool initialised_ = false;
  int refused_in_row_ = 0, refused_total_ = 0;
};

}  // namespace pingpose
