#pragma once
// What a real camera does to the light the renderer computes, for benchmark sets of ordinary
// images (docs/benchmarks.md, "Real photographs"): a sensor whose colour response differs
// from the renderer's, a white balance that is off, under- and over-exposure with clipping,
// defocus, shot and read noise, and the output forms of a real camera: raw Bayer, the
// camera's own demosaiced BGR, and JPEG.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "pingpose/common/image.hpp"

namespace pingpose::sim {

enum class CameraOutput {
  kBgr,        // 3-channel BGR as computed (a render's own colours)
  kRaw,        // the Bayer mosaic of `bayer`, CV_8UC1
  kDebayered,  // the mosaic of `bayer` demosaiced by OpenCV's edge-aware demosaicing, BGR
};

struct CameraEffects {
  // Linear light out = exposure_gain * diag(white_balance_bgr) * colour_response * linear in,
  // clipped at 1 (full scale): a gain of 2 clips a ball's lit side to white.
  Eigen::Matrix3d colour_response = Eigen::Matrix3d::Identity();  // rows B, G, R
  Eigen::Vector3d white_balance_bgr{1.0, 1.0, 1.0};
  double exposure_gain = 1.0;
  double defocus_sigma_px = 0.0;  // Gaussian point spread, in linear light; 0: sharp
  bool noise = true;              // the renderer's model: sigma^2 = v / gain + read^2 (DN)
  double read_noise_dn = 1.5;
  double shot_noise_gain_e_per_dn = 8.0;
  CameraOutput output = CameraOutput::kBgr;
  PixelFormat bayer = PixelFormat::kRggb;  // for kRaw and kDebayered
  int jpeg_quality = 0;                    // 1..100: a JPEG round trip (BGR outputs); 0: none

  // Empty when valid; otherwise a message naming the field.
  std::optional<std::string> validate() const;
  // The format of what apply() produces: `bayer` for kRaw, kBgr otherwise.
  PixelFormat outputFormat() const {
    return output == CameraOutput::kRaw ? bayer : PixelFormat::kBgr;
  }
};

// Applies the effects to a noise-free 8-bit sRGB BGR render (RenderConfig::noise = false).
// Deterministic: the same input, effects and seed give the same bytes. effects must validate
// (asserted).
void applyCameraEffects(const cv::Mat& bgr, const CameraEffects& effects, std::uint64_t seed,
                        cv::Mat* out);

}  // namespace pingpose::sim
