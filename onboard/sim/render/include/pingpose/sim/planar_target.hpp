#pragma once
// A flat printed target (a calibration chessboard or ChArUco board) seen by a camera with
// known intrinsics and distortion: the ground truth for the camera calibration tools. Kept
// apart from Renderer (the marker pattern's scene); the two share only CameraModel and the
// output formats.
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pingpose/common/camera.hpp"
#include "pingpose/common/image.hpp"

namespace pingpose::sim {

// The target's texture and where it lies in its own frame T (x right, y down on the print,
// z into the print; the printed side faces -z_T). Texel (c, r) covers
// [origin + c * texel_m, origin + (c + 1) * texel_m] in x_T and the same in y_T with r.
struct PlanarTarget {
  cv::Mat reflectance;  // CV_8UC1, 0 black .. 255 white paper
  double texel_m = 0.0005;
  Eigen::Vector2d origin_m = Eigen::Vector2d::Zero();

  // Empty when valid; otherwise a message naming the offending field.
  std::optional<std::string> validate() const;
};

struct PlanarTargetRenderConfig {
  PixelFormat format = PixelFormat::kBgr;  // a Bayer order gives the raw mosaic of the grey
  int supersampling = 3;                   // n x n sub-rays per pixel, 1..8
  double exposure_scale = 0.85;            // white paper's linear radiance
  double background = 0.25;                // linear radiance of rays that miss the target
  bool noise = true;
  double read_noise_dn = 1.0;  // std dev, 8-bit DN, plus shot noise as Renderer's
  double shot_noise_gain_e_per_dn = 8.0;

  // Empty when valid; otherwise a message naming the offending key.
  std::optional<std::string> validate() const;
};

class PlanarTargetRenderer {
 public:
  // camera and config must validate (asserted). Precomputes the pixels' rays through the
  // camera's distortion (CameraModel::undistortPixel), so each frame costs only the plane
  // intersections and texture lookups.
  PlanarTargetRenderer(CameraModel camera, PlanarTargetRenderConfig config);

  // Renders target at T_camera_target (maps T coordinates to camera coordinates C) into
  // *image: CV_8UC3 BGR (grey) or CV_8UC1 Bayer mosaic. Texture lookup is bilinear, sub-rays
  // are averaged in linear light, then sRGB-encoded, noised (seeded by frame_seed) and
  // rounded. target must validate (asserted).
  void render(const PlanarTarget& target, const Eigen::Isometry3d& T_camera_target,
              std::uint64_t frame_seed, cv::Mat* image) const;

  const CameraModel& camera() const { return camera_; }

 private:
  CameraModel camera_;
  PlanarTargetRenderConfig config_;
  // Undistorted normalised coordinates of the rays through the pixel centres of the image
  // grown by one pixel on each side, row-major.
  std::vector<double> ray_x_, ray_y_;
};

}  // namespace pingpose::sim
