#pragma once
// Rigid transforms named T_A_B (maps coordinates in B to coordinates in A), and the fixed
// transforms of the default rig (docs/frames.md).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>

namespace pingpose {

inline constexpr double kPi = 3.14159265358979323846;

// Wraps an angle to (-pi, pi].
double wrapAngle(double angle_rad);

inline double degToRad(double deg) {
  return deg * kPi / 180.0;
}
inline double radToDeg(double rad) {
  return rad * 180.0 / kPi;
}

// Camera on the vehicle. Before tilt: camera x = body +z, camera y = body -y,
// camera z = body +x (mounted "vertically"), then the optical axis tilted up by tilt_up_rad.
struct CameraMount {
  Eigen::Vector3d position_body_m{0.06, 0.0, 0.0};
  double tilt_up_rad = 10.0 * kPi / 180.0;
  std::optional<std::string> validate() const;
  Eigen::Isometry3d T_body_camera() const;
};

// Where the pattern hangs in the world. Default: upright, P origin at W (0, 0, 1.0),
// x_P = -Z_W, y_P = +Y_W, z_P = +X_W.
struct PatternPlacement {
  Eigen::Vector3d origin_world_m{0.0, 0.0, 1.0};
  Eigen::Isometry3d T_world_pattern() const;
};

// Roll, pitch, yaw (ZYX: R = Rz(yaw) Ry(pitch) Rx(roll)) of a rotation, radians.
Eigen::Vector3d rollPitchYaw(const Eigen::Matrix3d& R);
Eigen::Matrix3d fromRollPitchYaw(double roll_rad, double pitch_rad, double yaw_rad);

// Vehicle body pose in the world from the vehicle's position and roll/pitch/yaw.
Eigen::Isometry3d makeT_world_body(const Eigen::Vector3d& position_world_m, double roll_rad,
                                   double pitch_rad, double yaw_rad);

}  // namespace pingpose
