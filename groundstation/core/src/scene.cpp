#include "pingpose/gs/scene.hpp"

#include <cmath>

namespace pingpose::gs {

SceneVehicle sceneVehicle(const RigModel& rig, const Eigen::Vector3d& position_m, double roll_rad,
                          double pitch_rad, double yaw_rad, double arm_m) {
  SceneVehicle v;
  v.position_m = position_m;
  const Eigen::Isometry3d T_world_body = makeT_world_body(position_m, roll_rad, pitch_rad, yaw_rad);
  const Eigen::Vector3d arms[4] = {{arm_m, 0, 0}, {0, arm_m, 0}, {-arm_m, 0, 0}, {0, -arm_m, 0}};
  for (int i = 0; i < 4; ++i) v.arm_ends_m[static_cast<std::size_t>(i)] = T_world_body * arms[i];
  const Eigen::Isometry3d T_world_camera = T_world_body * rig.mount.T_body_camera();
  v.camera_m = T_world_camera.translation();
  const CameraModel& c = rig.camera;
  // A pixel's ray: undistorted normalised coordinates (x/z, y/z, 1) rotated into W.
  auto ray = [&](double u, double px_v) {
    const Eigen::Vector2d n = c.undistortPixel({u, px_v});
    return (T_world_camera.linear() * Eigen::Vector3d(n.x(), n.y(), 1.0)).normalized();
  };
  // Pixel centres are integers (docs/frames.md): the image's edges are half a pixel out.
  const double u1 = c.width_px - 0.5, v1 = c.height_px - 0.5;
  v.axis = ray(c.cx_px, c.cy_px);
  v.edges_u = {ray(-0.5, c.cy_px), ray(u1, c.cy_px)};
  v.edges_v = {ray(c.cx_px, -0.5), ray(c.cx_px, v1)};
  return v;
}

double projectedAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, int axis_b) {
  const double ta = std::atan2(a[axis_b], a.x()), tb = std::atan2(b[axis_b], b.x());
  double d = std::abs(ta - tb);
  return d > kPi ? 2 * kPi - d : d;
}

const std::array<Eigen::Vector3d, 2>& fovEdgesIn(const SceneVehicle& v, int axis_b) {
  return projectedAngle(v.edges_u[0], v.edges_u[1], axis_b) >=
                 projectedAngle(v.edges_v[0], v.edges_v[1], axis_b)
             ? v.edges_u
             : v.edges_v;
}

}  // namespace pingpose::gs
