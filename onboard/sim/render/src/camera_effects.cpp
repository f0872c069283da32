#include "pingpose/sim/camera_effects.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "pingpose/common/image_cv.hpp"
#include "pingpose/sim/renderer.hpp"
#include "srgb.hpp"

namespace pingpose::sim {

std::optional<std::string> CameraEffects::validate() const {
  if (!colour_response.allFinite()) return "colour_response: must be finite";
  if (!(white_balance_bgr.allFinite() && white_balance_bgr.minCoeff() > 0.0))
    return "white_balance_bgr: each gain must be > 0";
  if (!(std::isfinite(exposure_gain) && exposure_gain > 0.0)) return "exposure_gain: must be > 0";
  if (!(std::isfinite(defocus_sigma_px) && defocus_sigma_px >= 0.0 && defocus_sigma_px <= 20.0))
    return "defocus_sigma_px: must be in [0, 20]";
  if (!(std::isfinite(read_noise_dn) && read_noise_dn >= 0.0)) return "read_noise_dn: must be >= 0";
  if (!(std::isfinite(shot_noise_gain_e_per_dn) && shot_noise_gain_e_per_dn > 0.0))
    return "shot_noise_gain_e_per_dn: must be > 0";
  if (output != CameraOutput::kBgr && !isBayer(bayer)) return "bayer: must be a Bayer order";
  if (jpeg_quality < 0 || jpeg_quality > 100) return "jpeg_quality: must be in 0..100";
  if (jpeg_quality > 0 && output == CameraOutput::kRaw)
    return "jpeg_quality: raw output is not JPEG-compressed";
  return std::nullopt;
}

void applyCameraEffects(const cv::Mat& bgr, const CameraEffects& fx, std::uint64_t seed,
                        cv::Mat* out) {
  assert(bgr.type() == CV_8UC3 && out && !fx.validate());
  // sRGB decode by table, then the linear-light stages on floats.
  static const cv::Mat decode = [] {
    cv::Mat lut(1, 256, CV_32F);
    for (int i = 0; i < 256; ++i) {
      lut.at<float>(i) = static_cast<float>(srgbDecode(i / 255.0));
    }
    return lut;
  }();
  cv::Mat lin;
  cv::Mat lut3;
  cv::merge(std::vector<cv::Mat>{decode, decode, decode}, lut3);
  cv::LUT(bgr, lut3, lin);  // CV_32FC3
  const Eigen::Matrix3d m =
      fx.exposure_gain * fx.white_balance_bgr.asDiagonal() * fx.colour_response;
  cv::Matx33f mx;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) mx(r, c) = static_cast<float>(m(r, c));
  cv::transform(lin, lin, mx);
  if (fx.defocus_sigma_px > 0.0)
    cv::GaussianBlur(lin, lin, cv::Size(), fx.defocus_sigma_px, fx.defocus_sigma_px,
                     cv::BORDER_REFLECT);
  // Clip at full scale, encode to DN through a table over linear light in 1/65535 steps
  // (under 0.06 DN from the exact curve where it is steepest, at black).
  static const std::vector<float> encode = [] {
    std::vector<float> lut(65536);
    for (int i = 0; i < 65536; ++i) {
      lut[i] = static_cast<float>(255.0 * srgbEncode(i / 65535.0));
    }
    return lut;
  }();
  cv::Mat dn(lin.size(), CV_32FC3);
  for (int y = 0; y < lin.rows; ++y) {
    const float* l = lin.ptr<float>(y);
    float* d = dn.ptr<float>(y);
    for (int i = 0; i < 3 * lin.cols; ++i) {
      const float c = std::clamp(l[i], 0.0f, 1.0f);
      d[i] = encode[static_cast<std::size_t>(c * 65535.0f + 0.5f)];
    }
  }
  if (fx.noise) {
    cv::Mat n(dn.size(), CV_32FC3);
    cv::RNG rng(seed ^ 0x9E3779B97F4A7C15ull);
    rng.fill(n, cv::RNG::NORMAL, 0.0, 1.0);
    const float inv_gain = static_cast<float>(1.0 / fx.shot_noise_gain_e_per_dn);
    const float read2 = static_cast<float>(fx.read_noise_dn * fx.read_noise_dn);
    for (int y = 0; y < dn.rows; ++y) {
      float* d = dn.ptr<float>(y);
      const float* z = n.ptr<float>(y);
      for (int i = 0; i < 3 * dn.cols; ++i) d[i] += std::sqrt(d[i] * inv_gain + read2) * z[i];
    }
  }
  cv::Mat bgr8;
  dn.convertTo(bgr8, CV_8UC3);  // saturating, rounds to nearest
  switch (fx.output) {
    case CameraOutput::kBgr:
      *out = bgr8;
      break;
    case CameraOutput::kRaw:
      mosaic(bgr8, fx.bayer, out);
      return;
    case CameraOutput::kDebayered: {
      cv::Mat raw;
      mosaic(bgr8, fx.bayer, &raw);
      // The edge-aware variant of the demosaic code that matches this order.
      const int code = bayerToBgrCode(fx.bayer);
      const int ea = code - cv::COLOR_BayerBG2BGR + cv::COLOR_BayerBG2BGR_EA;
      cv::demosaicing(raw, *out, ea);
      break;
    }
  }
  if (fx.jpeg_quality > 0) {
    std::vector<std::uint8_t> buf;
    cv::imencode(".jpg", *out, buf, {cv::IMWRITE_JPEG_QUALITY, fx.jpeg_quality});
    *out = cv::imdecode(buf, cv::IMREAD_COLOR);
  }
}

}  // namespace pingpose::sim
