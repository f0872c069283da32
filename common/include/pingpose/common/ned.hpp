#pragma once
// pingpose's frames (world W: Z up; body B: FLU) and the aerospace frames autopilots use
// (local NED: x north, y east, z down; body FRD). With W's X taken as north the two differ by
// a half turn about X: N = X, E = -Y, D = -Z, and likewise F = x, R = -y, D = -z in the
// body. docs/frames.md ("Autopilot frames") states the convention and what it assumes.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace pingpose {

// The half turn about x that maps W to NED and B to FRD (its own inverse).
inline Eigen::Matrix3d flipYZ() {
  return Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
}

inline Eigen::Vector3d worldToNed(const Eigen::Vector3d& v_world) {
  return {v_world.x(), -v_world.y(), -v_world.z()};
}
inline Eigen::Vector3d nedToWorld(const Eigen::Vector3d& v_ned) {
  return {v_ned.x(), -v_ned.y(), -v_ned.z()};
}
// R_world_body (FLU in W) -> R_ned_frd, and back: conjugation by the half turn.
inline Eigen::Matrix3d worldBodyToNedFrd(const Eigen::Matrix3d& R_world_body) {
  return flipYZ() * R_world_body * flipYZ();
}
inline Eigen::Matrix3d nedFrdToWorldBody(const Eigen::Matrix3d& R_ned_frd) {
  return flipYZ() * R_ned_frd * flipYZ();
}
// R_world_ned of a local NED frame whose north lies at W yaw north_yaw_rad (an autopilot's
// compass frame); north_yaw_rad 0 is the frame above.
inline Eigen::Matrix3d worldFromNedWithNorthAt(double north_yaw_rad) {
  return Eigen::AngleAxisd(north_yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() * flipYZ();
}

// A yaw about W's +Z (counter-clockwise from above) is the negative NED yaw (about +D).
inline double worldYawToNed(double yaw_world_rad) {
  return -yaw_world_rad;
}
inline double nedYawToWorld(double yaw_ned_rad) {
  return -yaw_ned_rad;
}

}  // namespace pingpose
