#pragma once
// What the scene views draw of the vehicle besides its position: its attitude (the rotor
// arms in W) and the camera's field of view (rays along the image's edges in W), from the
// rig the agent flies with and a pose. Qt-free, so the geometry is tested without a window.
#include <Eigen/Core>
#include <array>

#include "pingpose/gs/reprojection.hpp"

namespace pingpose::gs {

struct SceneVehicle {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  // Arm ends in W: body +x (front), +y (left), -x, -y at arm_m from the centre.
  std::array<Eigen::Vector3d, 4> arm_ends_m{};
  Eigen::Vector3d camera_m = Eigen::Vector3d::Zero();  // optical centre in W
  // Unit rays in W through the image's centre (the optical axis) and through the middles of
  // its edges: u = 0 and u = width (the camera's x extent), v = 0 and v = height (y).
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  std::array<Eigen::Vector3d, 2> edges_u{}, edges_v{};
};

// The vehicle at position with roll, pitch, yaw (radians, the state message's rpy_rad).
SceneVehicle sceneVehicle(const RigModel& rig, const Eigen::Vector3d& position_m, double roll_rad,
                          double pitch_rad, double yaw_rad, double arm_m = 0.17);

// The pair of edge rays that spans the view's plane, W axes 0 and axis_b (1: the top view
// x-y, 2: the side view x-z): the one whose projections are further apart in angle. With the
// default mount (image rows horizontal) the top view gets the v edges, the side view the u.
const std::array<Eigen::Vector3d, 2>& fovEdgesIn(const SceneVehicle& v, int axis_b);

// The angle between the projections of two rays onto the plane of W axes 0 and axis_b.
double projectedAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, int axis_b);

}  // namespace pingpose::gs
