#include "pingpose/common/transforms.hpp"
#include "pingpose/common/transforms_fields.hpp"

#include <algorithm>
#include <cmath>

namespace pingpose {

double wrapAngle(double a) {
  if (!std::isfinite(a)) return a;
  a = std::fmod(a, 2.0 * kPi);
  if (a <= -kPi) a += 2.0 * kPi;
  if (a > kPi) a -= 2.0 * kPi;
  return a;
}

std::optional<std::string> CameraMount::validate() const {
  return checkRanges(*this);
}

Eigen::Isometry3d CameraMount::T_body_camera() const {
  Eigen::Matrix3d R0;
  // Columns: camera axes expressed in the body frame.
  R0.col(0) = Eigen::Vector3d(0, 0, 1);   // camera x = body +z
  R0.col(1) = Eigen::Vector3d(0, -1, 0);  // camera y = body -y
  R0.col(2) = Eigen::Vector3d(1, 0, 0);   // camera z = body +x
  // Tilting the optical axis (body +x) up towards body +z is a rotation about body y by
  // -tilt (right-handed about +y turns +x towards -z).
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(-tilt_up_rad, Eigen::Vector3d::UnitY()).matrix();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = tilt * R0;
  T.translation() = position_body_m;
  return T;
}

Eigen::Isometry3d PatternPlacement::T_world_pattern() const {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, 0, -1);  // x_P = -Z_W
  R.col(1) = Eigen::Vector3d(0, 1, 0);   // y_P = +Y_W
  R.col(2) = Eigen::Vector3d(1, 0, 0);   // z_P = +X_W
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = origin_world_m;
  return T;
}

Eigen::Vector3d rollPitchYaw(const Eigen::Matrix3d& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

Eigen::Matrix3d fromRollPitchYaw(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .matrix();
}

Eigen::Isometry3d makeT_world_body(const Eigen::Vector3d& p, double roll, double pitch,
                                   double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = fromRollPitchYaw(roll, pitch, yaw);
  T.translation() = p;
  return T;
}

}  // namespace pingpose
