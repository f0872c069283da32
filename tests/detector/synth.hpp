#pragma once
// Synthetic images for the detector tests: anti-aliased discs, exact sphere silhouettes
// and Bayer mosaics of BGR images.
#include <Eigen/Core>
#include <cmath>
#include <opencv2/core.hpp>

#include "pingpose/common/camera.hpp"
#include "pingpose/common/image.hpp"

namespace pingpose::test {

inline ImageView viewOf(const cv::Mat& m, PixelFormat f) {
  ImageView v;
  v.data = m.data;
  v.width = m.cols;
  v.height = m.rows;
  v.stride_bytes = static_cast<int>(m.step[0]);
  v.format = f;
  return v;
}

// Blends colour into img with the exact-ish coverage of a disc (ss x ss samples a pixel).
inline void drawDisc(cv::Mat& img, double cx, double cy, double r, const cv::Vec3b& colour,
                     int ss = 8) {
  const int x0 = std::max(0, static_cast<int>(std::floor(cx - r - 1)));
  const int x1 = std::min(img.cols - 1, static_cast<int>(std::ceil(cx + r + 1)));
  const int y0 = std::max(0, static_cast<int>(std::floor(cy - r - 1)));
  const int y1 = std::min(img.rows - 1, static_cast<int>(std::ceil(cy + r + 1)));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      int in = 0;
      for (int sy = 0; sy < ss; ++sy)
        for (int sx = 0; sx < ss; ++sx) {
          const double px = x - 0.5 + (sx + 0.5) / ss, py = y - 0.5 + (sy + 0.5) / ss;
          if ((px - cx) * (px - cx) + (py - cy) * (py - cy) <= r * r) ++in;
        }
      if (in == 0) continue;
      const double a = static_cast<double>(in) / (ss * ss);
      cv::Vec3b& p = img.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) p[c] = cv::saturate_cast<uchar>(a * colour[c] + (1 - a) * p[c]);
    }
}

// Silhouette of a sphere (centre in the camera frame, metres) as the camera sees it:
// a pixel sample is inside when its ray makes an angle below asin(R / |c|) with the
// centre ray. Shading darkens the side away from light_dir (camera frame, unit).
inline void drawSphere(cv::Mat& img, const CameraModel& cam, const Eigen::Vector3d& centre_m,
                       double radius_m, const cv::Vec3b& colour, int ss = 6,
                       const Eigen::Vector3d& light_dir = Eigen::Vector3d(0.3, 0.5, 0.81),
                       double ambient = 0.35) {
  Eigen::Vector2d c_px;
  if (!cam.project(centre_m, &c_px)) return;
  const double dist = centre_m.norm();
  const double cos_alpha = std::sqrt(1.0 - std::pow(radius_m / dist, 2));
  const Eigen::Vector3d u = centre_m / dist;
  const double r_px = cam.fx_px * radius_m / centre_m.z() * 1.5 + 3;
  const int x0 = std::max(0, static_cast<int>(c_px.x() - r_px));
  const int x1 = std::min(img.cols - 1, static_cast<int>(c_px.x() + r_px));
  const int y0 = std::max(0, static_cast<int>(c_px.y() - r_px));
  const int y1 = std::min(img.rows - 1, static_cast<int>(c_px.y() + r_px));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      double acc[3] = {0, 0, 0};
      int in = 0;
      for (int sy = 0; sy < ss; ++sy)
        for (int sx = 0; sx < ss; ++sx) {
          const Eigen::Vector2d p(x - 0.5 + (sx + 0.5) / ss, y - 0.5 + (sy + 0.5) / ss);
          const Eigen::Vector3d ray = cam.bearing(p);
          const double cd = ray.dot(u);
          if (cd < cos_alpha) continue;
          ++in;
          // Surface normal at the ray's first hit, for a simple diffuse shade.
          const double t = dist * cd - std::sqrt(std::max(
                                           0.0, radius_m * radius_m - dist * dist * (1 - cd * cd)));
          const Eigen::Vector3d n = (ray * t - centre_m) / radius_m;
          const double shade = ambient + (1 - ambient) * std::max(0.0, n.dot(-light_dir));
          for (int c = 0; c < 3; ++c) acc[c] += shade * colour[c];
        }
      if (in == 0) continue;
      const double a = static_cast<double>(in) / (ss * ss);
      cv::Vec3b& q = img.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c)
        q[c] = cv::saturate_cast<uchar>(acc[c] / (ss * ss) + (1 - a) * q[c]);
    }
}

// Raw Bayer mosaic of a BGR image in the given order.
inline cv::Mat mosaic(const cv::Mat& bgr, PixelFormat f) {
  cv::Mat out(bgr.rows, bgr.cols, CV_8UC1);
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x)
      out.at<uchar>(y, x) = bgr.at<cv::Vec3b>(y, x)[bayerChannel(f, x, y)];
  return out;
}

inline const cv::Vec3b kOrange(20, 110, 240);  // B, G, R
inline const cv::Vec3b kBoard(25, 25, 25);

}  // namespace pingpose::test
