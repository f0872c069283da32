#include "pingpose/sim/planar_target.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <random>

#include "srgb.hpp"

namespace pingpose::sim {

std::optional<std::string> PlanarTarget::validate() const {
  if (reflectance.type() != CV_8UC1 || reflectance.cols < 2 || reflectance.rows < 2)
    return "reflectance: must be an 8-bit single-channel image of at least 2 x 2 texels";
  if (!(std::isfinite(texel_m) && texel_m > 0.0)) return "texel_m: must be > 0";
  if (!origin_m.allFinite()) return "origin_m: must be finite";
  return std::nullopt;
}

std::optional<std::string> PlanarTargetRenderConfig::validate() const {
  if (supersampling < 1 || supersampling > 8) return "supersampling: must be in 1..8";
  if (!(exposure_scale > 0.0 && exposure_scale <= 1.0)) return "exposure_scale: must be in (0, 1]";
  if (!(background >= 0.0 && background <= 1.0)) return "background: must be in [0, 1]";
  if (!(read_noise_dn >= 0.0 && std::isfinite(read_noise_dn))) return "read_noise_dn: must be >= 0";
  if (!(shot_noise_gain_e_per_dn > 0.0 && std::isfinite(shot_noise_gain_e_per_dn)))
    return "shot_noise_gain_e_per_dn: must be > 0";
  return std::nullopt;
}

PlanarTargetRenderer::PlanarTargetRenderer(CameraModel camera, PlanarTargetRenderConfig config)
    : camera_(std::move(camera)), config_(config) {
  assert(!camera_.validate());
  assert(!config_.validate());
  // Rays at the pixel centres of a one-pixel wider grid; a sub-ray is interpolated between
  // them (the undistortion's curvature over one pixel moves it by < 1e-4 px).
  const int gw = camera_.width_px + 2, gh = camera_.height_px + 2;
  ray_x_.resize(static_cast<std::size_t>(gw) * gh);
  ray_y_.resize(ray_x_.size());
  for (int y = 0; y < gh; ++y)
    for (int x = 0; x < gw; ++x) {
      const Eigen::Vector2d xy = camera_.undistortPixel(Eigen::Vector2d(x - 1, y - 1));
      ray_x_[static_cast<std::size_t>(y) * gw + x] = xy.x();
      ray_y_[static_cast<std::size_t>(y) * gw + x] = xy.y();
    }
}

void PlanarTargetRenderer::render(const PlanarTarget& target,
                                  const Eigen::Isometry3d& T_camera_target,
                                  std::uint64_t frame_seed, cv::Mat* image) const {
  assert(!target.validate());
  const int w = camera_.width_px, h = camera_.height_px, n = config_.supersampling;
  const Eigen::Isometry3d T_target_camera = T_camera_target.inverse();
  const Eigen::Matrix3d R = T_target_camera.linear();
  const Eigen::Vector3d o = T_target_camera.translation();  // camera centre in T
  const cv::Mat& tex = target.reflectance;
  const double inv_texel = 1.0 / target.texel_m;
  std::array<double, 256> lin{};
  for (int i = 0; i < 256; ++i) lin[i] = srgbDecode(i / 255.0);
  // Bilinear lookup between texel centres; outside the print: the background.
  auto sample = [&](double X, double Y) {
    const double u = (X - target.origin_m.x()) * inv_texel - 0.5;
    const double v = (Y - target.origin_m.y()) * inv_texel - 0.5;
    if (!(u >= -0.5 && v >= -0.5 && u <= tex.cols - 0.5 && v <= tex.rows - 0.5))
      return config_.background;
    const double uc = std::clamp(u, 0.0, tex.cols - 1.0), vc = std::clamp(v, 0.0, tex.rows - 1.0);
    const int u0 = std::min(static_cast<int>(uc), tex.cols - 2);
    const int v0 = std::min(static_cast<int>(vc), tex.rows - 2);
    const int u1 = u0 + 1, v1 = v0 + 1;
    const double fu = uc - u0, fv = vc - v0;
    const auto at = [&](int r, int c) { return lin[tex.at<std::uint8_t>(r, c)]; };
    const double top = at(v0, u0) + fu * (at(v0, u1) - at(v0, u0));
    const double bottom = at(v1, u0) + fu * (at(v1, u1) - at(v1, u0));
    return config_.exposure_scale * (top + fv * (bottom - top));
  };
  cv::Mat grey(h, w, CV_8UC1);
  std::mt19937_64 rng(frame_seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double inv_samples = 1.0 / (n * n);
  const int gw = w + 2;
  // Sub-ray (sx, sy) of a pixel sits at offset (sx + 0.5) / n - 0.5 from its centre; it is
  // interpolated between the pixel's ray and its right, lower and lower-right neighbours
  // for offsets >= 0, the left and upper ones otherwise.
  auto rayAt = [&](int x, int y, double ox, double oy, double* rx, double* ry) {
    const int x0 = ox < 0.0 ? x - 1 : x, y0 = oy < 0.0 ? y - 1 : y;
    const double fx = ox < 0.0 ? 1.0 + ox : ox, fy = oy < 0.0 ? 1.0 + oy : oy;
    const std::size_t i00 = static_cast<std::size_t>(y0 + 1) * gw + (x0 + 1);
    const std::size_t i10 = i00 + 1, i01 = i00 + gw, i11 = i01 + 1;
    *rx = (1 - fy) * ((1 - fx) * ray_x_[i00] + fx * ray_x_[i10]) +
          fy * ((1 - fx) * ray_x_[i01] + fx * ray_x_[i11]);
    *ry = (1 - fy) * ((1 - fx) * ray_y_[i00] + fx * ray_y_[i10]) +
          fy * ((1 - fx) * ray_y_[i01] + fx * ray_y_[i11]);
  };
  for (int y = 0; y < h; ++y) {
    auto* row = grey.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      double acc = 0.0;
      for (int s = 0; s < n * n; ++s) {
        double rx, ry;
        rayAt(x, y, (s % n + 0.5) / n - 0.5, (s / n + 0.5) / n - 0.5, &rx, &ry);
        const Eigen::Vector3d d = R * Eigen::Vector3d(rx, ry, 1.0);
        // The ray o + t d meets z_T = 0 in front of the camera only for t > 0.
        const double t = std::abs(d.z()) > 1e-12 ? -o.z() / d.z() : -1.0;
        acc += t > 0.0 ? sample(o.x() + t * d.x(), o.y() + t * d.y()) : config_.background;
      }
      double dn = 255.0 * srgbEncode(acc * inv_samples);
      if (config_.noise) {
        const double sigma = std::sqrt(dn / config_.shot_noise_gain_e_per_dn +
                                       config_.read_noise_dn * config_.read_noise_dn);
        dn += sigma * normal(rng);
      }
      row[x] = static_cast<std::uint8_t>(std::lround(std::clamp(dn, 0.0, 255.0)));
    }
  }
  if (config_.format == PixelFormat::kBgr) {
    cv::merge(std::vector<cv::Mat>{grey, grey, grey}, *image);
  } else {
    // A grey print gives every channel the same value: the mosaic is the grey image itself.
    grey.copyTo(*image);
  }
}

}  // namespace pingpose::sim
