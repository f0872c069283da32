#pragma once
// Shared sampling of the operating range (docs/frames.md, default rig) for the pose tests.
#include <Eigen/Geometry>
#include <algorithm>
#include <random>
#include <vector>

#include "pingpose/common/camera.hpp"
#include "pingpose/common/pattern.hpp"
#include "pingpose/common/transforms.hpp"

namespace pingpose::test {

struct OperatingRange {
  double distance_min_m = 0.6, distance_max_m = 3.5;  // world X in front of the pattern
  double lateral_m = 1.0;                             // |world Y|
  double height_min_m = 0.1, height_max_m = 1.4;      // world Z
  double yaw_rad = degToRad(30.0);                    // from facing the pattern (yaw = pi)
  double roll_pitch_rad = degToRad(15.0);
};

inline bool insideImage(const CameraModel& cam, const Eigen::Vector2d& uv) {
  return uv.x() >= 0 && uv.y() >= 0 && uv.x() <= cam.width_px - 1 && uv.y() <= cam.height_px - 1;
}

// One vehicle pose drawn uniformly from the range; returns false (and leaves the outputs
// unspecified) when a marker does not project into the image.
template <class Rng>
bool samplePose(const OperatingRange& range, const CameraModel& cam, const Pattern& pattern,
                Rng* rng, Eigen::Isometry3d* T_camera_pattern,
                const Eigen::Isometry3d& T_world_pattern = PatternPlacement{}.T_world_pattern()) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uni = [&](double a, double b) { return a + (b - a) * u01(*rng); };
  // One draw per statement, last argument first as the x86-64 build has always drawn them:
  // the order of function arguments is unspecified (GCC: last to first on x86-64, first to last on
  // aarch64).
  const double z = uni(range.height_min_m, range.height_max_m);
  const double y = uni(-range.lateral_m, range.lateral_m);
  const double x = uni(range.distance_min_m, range.distance_max_m);
  const double yaw = kPi + uni(-range.yaw_rad, range.yaw_rad);
  const double pitch = uni(-range.roll_pitch_rad, range.roll_pitch_rad);
  const double roll = uni(-range.roll_pitch_rad, range.roll_pitch_rad);
  const Eigen::Isometry3d T_world_body =
      makeT_world_body(Eigen::Vector3d(x, y, z), roll, pitch, yaw);
  const Eigen::Isometry3d T_world_camera = T_world_body * CameraMount{}.T_body_camera();
  *T_camera_pattern = T_world_camera.inverse(Eigen::Isometry) * T_world_pattern;
  for (const auto& m : pattern.markers_m) {
    Eigen::Vector2d uv;
    if (!cam.project(*T_camera_pattern * m, &uv) || !insideImage(cam, uv)) return false;
  }
  return true;
}

inline std::array<Eigen::Vector2d, 4> projectMarkers(const CameraModel& cam, const Pattern& pattern,
                                                     const Eigen::Isometry3d& T_camera_pattern) {
  std::array<Eigen::Vector2d, 4> px;
  for (int i = 0; i < 4; ++i) cam.project(T_camera_pattern * pattern.markers_m[i], &px[i]);
  return px;
}

inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

inline double rotationAngle(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle();
}

}  // namespace pingpose::test
