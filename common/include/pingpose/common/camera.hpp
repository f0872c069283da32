#pragma once
// Pinhole camera with OpenCV's distortion model, in the camera frame C of docs/frames.md
// (x right, y down, z forward; pixel (0,0) is the centre of the top-left pixel).
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>

#include "pingpose/common/result.hpp"

namespace pingpose {

struct CameraModel {
  int width_px = 640;
  int height_px = 480;
  double fx_px = 718.7;
  double fy_px = 718.7;
  double cx_px = 319.5;
  double cy_px = 239.5;
  // OpenCV order k1 k2 p1 p2 k3 k4 k5 k6; unused entries are zero. num_distortion is how
  // many the calibration file gave (0, 4, 5 or 8).
  std::array<double, 8> distortion{};
  int num_distortion = 0;

  // The project's default rig: 640 x 480, 48 deg horizontal opening angle, no distortion.
  static CameraModel defaultVga();
  // Same optics scaled to another resolution (same opening angle), for benchmarks.
  static CameraModel withOpeningAngle(int width_px, int height_px, double horizontal_fov_rad);

  bool hasDistortion() const;
  // Empty when valid; otherwise a message naming the offending field.
  std::optional<std::string> validate() const;

  // The pinhole part alone: normalised coordinates (x/z, y/z) <-> pixels, no distortion.
  Eigen::Vector2d pixelOfNormalized(const Eigen::Vector2d& xy) const {
    return {fx_px * xy.x() + cx_px, fy_px * xy.y() + cy_px};
  }
  Eigen::Vector2d normalizedOfPixel(const Eigen::Vector2d& uv_px) const {
    return {(uv_px.x() - cx_px) / fx_px, (uv_px.y() - cy_px) / fy_px};
  }
  // Normalised undistorted coordinates (x/z, y/z) -> distorted pixel.
  Eigen::Vector2d distortNormalized(const Eigen::Vector2d& xy) const;
  // Distorted pixel -> normalised undistorted coordinates (iterative inverse; exact to
  // ~1e-10 for the distortion levels of real lenses).
  Eigen::Vector2d undistortPixel(const Eigen::Vector2d& uv_px) const;
  // Camera-frame point -> distorted pixel. Returns false when the point is not in front
  // of the camera (z <= 1e-9).
  bool project(const Eigen::Vector3d& p_camera_m, Eigen::Vector2d* uv_px) const;
  // Distorted pixel -> unit bearing vector in the camera frame.
  Eigen::Vector3d bearing(const Eigen::Vector2d& uv_px) const;
};

// Reads a calibration file. Two formats are accepted and told apart by their keys:
//  - OpenCV FileStorage YAML (cv::FileStorage after cv::calibrateCamera): image_width,
//    image_height, camera_matrix and distortion_coefficients as !!opencv-matrix with "data";
//  - ROS camera_info YAML: image_width, image_height, camera_matrix.data,
//    distortion_coefficients.data.
// Errors name the file and the key.
Result<CameraModel> loadCameraFile(const std::string& path);

}  // namespace pingpose
