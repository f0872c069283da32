// Tests of the camera image renderer against analytic geometry, OpenCV's demosaicing and the
// noise model.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <random>

#include "pingpose/common/image_cv.hpp"
#include "pingpose/sim/renderer.hpp"

namespace pingpose::sim {
namespace {

double srgbToLinear(double dn) {
  const double v = dn / 255.0;
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

// Camera at eye_p looking at target_p (pattern frame), image "down" along +x_P.
Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye_p, const Eigen::Vector3d& target_p) {
  const Eigen::Vector3d z = (target_p - eye_p).normalized();
  const Eigen::Vector3d down = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d y = (down - down.dot(z) * z).normalized();
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Isometry3d T_pattern_camera = Eigen::Isometry3d::Identity();
  T_pattern_camera.linear().col(0) = x;
  T_pattern_camera.linear().col(1) = y;
  T_pattern_camera.linear().col(2) = z;
  T_pattern_camera.translation() = eye_p;
  return T_pattern_camera.inverse();
}

// Flat white-ish balls on black, no room, no noise: a pixel's linear value over the ball's
// is its coverage.
constexpr double kBall = 0.8;
RenderConfig coverageConfig() {
  RenderConfig c;
  c.format = PixelFormat::kBgr;
  c.noise = false;
  c.background = false;
  c.ambient = 1.0;
  c.diffuse = 0.0;
  c.ball_bgr = Eigen::Vector3d::Constant(kBall);
  c.board_bgr = Eigen::Vector3d::Zero();
  c.void_bgr = Eigen::Vector3d::Zero();
  return c;
}

cv::Mat coverageOf(const cv::Mat& bgr) {
  cv::Mat cov(bgr.rows, bgr.cols, CV_64F);
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x)
      cov.at<double>(y, x) = srgbToLinear(bgr.at<cv::Vec3b>(y, x)[1]) / kBall;
  return cov;
}

struct Blob {
  double area = 0.0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
};
Blob blobIn(const cv::Mat& cov, const Eigen::Vector2d& around, int half) {
  Blob b;
  for (int y = std::max(0, int(around.y()) - half);
       y <= std::min(cov.rows - 1, int(around.y()) + half); ++y)
    for (int x = std::max(0, int(around.x()) - half);
         x <= std::min(cov.cols - 1, int(around.x()) + half); ++x) {
      const double c = cov.at<double>(y, x);
      b.area += c;
      b.centroid += c * Eigen::Vector2d(x, y);
    }
  if (b.area > 0) b.centroid /= b.area;
  return b;
}

// Reference coverage of a sphere by dense point sampling of its cone, each sample's ray
// taken from camera.bearing() (independent of the renderer's tables and edge estimate).
double referenceCoverage(const CameraModel& cam, const Eigen::Vector3d& c, double r, int x, int y,
                         int n) {
  const double cos2 = 1.0 - (r * r) / c.squaredNorm();
  int in = 0;
  for (int sy = 0; sy < n; ++sy)
    for (int sx = 0; sx < n; ++sx) {
      const Eigen::Vector2d uv(x - 0.5 + (sx + 0.5) / n, y - 0.5 + (sy + 0.5) / n);
      Eigen::Vector3d d;
      if (cam.hasDistortion()) {
        d = cam.bearing(uv);
      } else {
        d = Eigen::Vector3d((uv.x() - cam.cx_px) / cam.fx_px, (uv.y() - cam.cy_px) / cam.fy_px, 1.0)
                .normalized();
      }
      const double dc = d.dot(c);
      if (dc > 0 && dc * dc >= cos2 * c.squaredNorm()) ++in;
    }
  return static_cast<double>(in) / (n * n);
}

TEST(RendererGeometry, StraightOnSphereCentroidIsProjectedCentre) {
  const CameraModel cam = CameraModel::defaultVga();
  const Pattern pattern;
  Renderer r(cam, pattern, coverageConfig());
  const Eigen::Vector3d ball = pattern.markers_m[0];
  const double radius = 0.5 * pattern.ball_diameter_m;
  cv::Mat img;
  RenderTruth truth;
  // Several sub-pixel placements of the centre near the principal point.
  for (const Eigen::Vector2d& off : {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.27, -0.41),
                                     Eigen::Vector2d(-0.5, 0.13), Eigen::Vector2d(0.38, 0.5)}) {
    const double dist = 0.9;
    const Eigen::Vector3d eye = ball + Eigen::Vector3d(0, 0, dist);
    Eigen::Isometry3d T = lookAt(eye, ball);
    // Shift the camera sideways by a fraction of a pixel at the ball's depth.
    Eigen::Isometry3d shift = Eigen::Isometry3d::Identity();
    shift.translation() =
        Eigen::Vector3d(off.x() * dist / cam.fx_px, off.y() * dist / cam.fy_px, 0);
    T = shift * T;
    r.render(T, 7, &img, &truth);
    ASSERT_TRUE(truth.marker_visible[0]);
    const Blob b = blobIn(coverageOf(img), truth.marker_px[0], 40);
    EXPECT_NEAR(b.centroid.x(), truth.marker_px[0].x(), 0.03) << off.transpose();
    EXPECT_NEAR(b.centroid.y(), truth.marker_px[0].y(), 0.03) << off.transpose();
    // On the axis the image is a circle of radius f tan(asin(r / d)).
    const double rad_px = cam.fx_px * std::tan(std::asin(radius / dist));
    EXPECT_NEAR(b.area, kPi * rad_px * rad_px, 0.003 * kPi * rad_px * rad_px);
    EXPECT_NEAR(truth.marker_radius_px[0], rad_px, 0.02 * rad_px);
  }
}

// Compares the rendered coverage of marker `id` with dense sampling of the analytic cone.
void expectMatchesCone(const Renderer& r, const Eigen::Isometry3d& T, const cv::Mat& img, int id,
                       double max_pixel_err, double max_centroid_err) {
  const CameraModel& cam = r.camera();
  const Eigen::Vector3d c = T * r.pattern().markers_m[id];
  const double radius = 0.5 * r.pattern().ball_diameter_m;
  const cv::Mat cov = coverageOf(img);
  Eigen::Vector2d uv;
  ASSERT_TRUE(cam.project(c, &uv));
  const int half = 30;
  // Coarse 4 x 4 sampling everywhere, dense sampling wherever it or a neighbour is partial.
  cv::Mat coarse(2 * half + 3, 2 * half + 3, CV_64F);
  const int x0 = int(uv.x()) - half - 1, y0 = int(uv.y()) - half - 1;
  for (int j = 0; j < coarse.rows; ++j)
    for (int i = 0; i < coarse.cols; ++i)
      coarse.at<double>(j, i) = referenceCoverage(cam, c, radius, x0 + i, y0 + j, 4);
  double area_ref = 0, area = 0, max_err = 0;
  Eigen::Vector2d cen_ref = Eigen::Vector2d::Zero(), cen = Eigen::Vector2d::Zero();
  Eigen::Vector2i worst(0, 0);
  for (int j = 1; j < coarse.rows - 1; ++j)
    for (int i = 1; i < coarse.cols - 1; ++i) {
      const int x = x0 + i, y = y0 + j;
      ASSERT_TRUE(x >= 0 && y >= 0 && x < cam.width_px && y < cam.height_px);
      double lo = 1, hi = 0;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          lo = std::min(lo, coarse.at<double>(j + dj, i + di));
          hi = std::max(hi, coarse.at<double>(j + dj, i + di));
        }
      const double exact =
          lo == hi ? coarse.at<double>(j, i) : referenceCoverage(cam, c, radius, x, y, 24);
      const double got = cov.at<double>(y, x);
      if (std::abs(got - exact) > max_err) {
        max_err = std::abs(got - exact);
        worst = Eigen::Vector2i(x, y);
      }
      area_ref += exact;
      area += got;
      cen_ref += exact * Eigen::Vector2d(x, y);
      cen += got * Eigen::Vector2d(x, y);
    }
  cen_ref /= area_ref;
  cen /= area;
  EXPECT_LT(max_err, max_pixel_err) << "at " << worst.transpose() << " centre " << uv.transpose();
  EXPECT_NEAR(area, area_ref, 0.002 * area_ref);
  EXPECT_LT((cen - cen_ref).norm(), max_centroid_err);
}

TEST(RendererGeometry, OffAxisSphereBoundaryMatchesAnalyticCone) {
  const CameraModel cam = CameraModel::defaultVga();
  Renderer r(cam, Pattern{}, coverageConfig());
  // Markers L and M far off the optical axis: their images are ellipses.
  const Eigen::Vector3d eye(-0.1, -0.15, 0.7);
  const Eigen::Isometry3d T = lookAt(eye, Eigen::Vector3d(-0.05, -0.05, 0.0));
  cv::Mat img;
  RenderTruth truth;
  r.render(T, 1, &img, &truth);
  for (int id : {0, 1}) {
    ASSERT_TRUE(truth.marker_visible[id]);
    EXPECT_GT((truth.marker_px[id] - Eigen::Vector2d(cam.cx_px, cam.cy_px)).norm(), 150.0);
    // The 24 x 24 reference quantises coverage to ~1/576 per pixel, the 8-bit output to
    // ~0.5%; measured: max 0.02 per pixel, centroid 0.001 px, area 0.1%.
    expectMatchesCone(r, T, img, id, 0.03, 0.005);
  }
}

TEST(RendererGeometry, DistortedCameraTruthAndSpherePlacement) {
  CameraModel cam = CameraModel::defaultVga();
  cam.distortion = {-0.28, 0.09, 0.0012, -0.0007, 0.0, 0.0, 0.0, 0.0};
  cam.num_distortion = 5;
  Renderer r(cam, Pattern{}, coverageConfig());
  const Eigen::Isometry3d T =
      lookAt(Eigen::Vector3d(-0.1, -0.12, 0.65), Eigen::Vector3d(-0.05, 0.0, 0.0));
  cv::Mat img;
  RenderTruth truth;
  r.render(T, 1, &img, &truth);
  for (int i = 0; i < 4; ++i) {
    Eigen::Vector2d uv;
    ASSERT_TRUE(cam.project(T * r.pattern().markers_m[i], &uv));
    EXPECT_EQ(truth.marker_px[i], uv);
  }
  ASSERT_TRUE(truth.marker_visible[3]);
  // S sits near the corner where the lens bends most.
  const Eigen::Vector2d s_px = truth.marker_px[3];
  Eigen::Vector2d undistorted;
  const Eigen::Vector3d cs = T * r.pattern().markers_m[3];
  undistorted = Eigen::Vector2d(cam.fx_px * cs.x() / cs.z() + cam.cx_px,
                                cam.fy_px * cs.y() / cs.z() + cam.cy_px);
  EXPECT_GT((undistorted - s_px).norm(), 10.0);
  const cv::Mat cov = coverageOf(img);
  EXPECT_GT(cov.at<double>(int(std::lround(s_px.y())), int(std::lround(s_px.x()))), 0.99);
  EXPECT_LT(cov.at<double>(int(std::lround(undistorted.y())), int(std::lround(undistorted.x()))),
            0.01);
  expectMatchesCone(r, T, img, 3, 0.03, 0.005);
}

// Letter of the Bayer name at pixel (x, y) -> channel index, independent of bayerChannel().
int channelFromName(PixelFormat f, int x, int y) {
  const std::string_view name = pixelFormatName(f);
  const char letter = name[((y & 1) << 1) | (x & 1)];
  return letter == 'b' ? 0 : (letter == 'g' ? 1 : 2);
}

constexpr PixelFormat kBayerFormats[] = {PixelFormat::kRggb, PixelFormat::kBggr, PixelFormat::kGrbg,
                                         PixelFormat::kGbrg};

TEST(Mosaic, PutsTheNamedChannelAtEachPixel) {
  cv::Mat bgr(6, 8, CV_8UC3);
  cv::randu(bgr, 0, 256);
  for (PixelFormat f : kBayerFormats) {
    cv::Mat raw;
    mosaic(bgr, f, &raw);
    ASSERT_EQ(raw.type(), CV_8UC1);
    for (int y = 0; y < bgr.rows; ++y)
      for (int x = 0; x < bgr.cols; ++x)
        ASSERT_EQ(raw.at<std::uint8_t>(y, x), bgr.at<cv::Vec3b>(y, x)[channelFromName(f, x, y)])
            << pixelFormatName(f) << " at " << x << "," << y;
  }
}

// A noise-free BGR render whose board (three well separated channel values) fills most of
// the image.
cv::Mat flatBoardImage(PixelFormat format) {
  RenderConfig c;
  c.format = format;
  c.noise = false;
  c.background = false;
  c.board_bgr = Eigen::Vector3d(0.05, 0.30, 0.75);
  c.board_margin_m = 0.3;
  Renderer r(CameraModel::defaultVga(), Pattern{}, c);
  cv::Mat img;
  r.render(lookAt(Eigen::Vector3d(0.05, 0.0, 0.55), Eigen::Vector3d(0.05, 0.0, 0.0)), 3, &img,
           nullptr);
  return img;
}

TEST(Mosaic, OpenCvDemosaicCodeForEachOrderFoundAgainstRenderedTruth) {
  const cv::Mat bgr = flatBoardImage(PixelFormat::kBgr);
  // Board pixels well inside flat regions: the same value as their 5 x 5 neighbourhood.
  std::vector<cv::Point> flat;
  for (int y = 4; y < bgr.rows - 4; y += 3)
    for (int x = 4; x < bgr.cols - 4; x += 3) {
      bool same = true;
      for (int dy = -2; dy <= 2 && same; ++dy)
        for (int dx = -2; dx <= 2 && same; ++dx)
          same = bgr.at<cv::Vec3b>(y + dy, x + dx) == bgr.at<cv::Vec3b>(y, x);
      if (same) flat.push_back({x, y});
    }
  ASSERT_GT(flat.size(), 5000u);
  const int codes[] = {cv::COLOR_BayerBG2BGR, cv::COLOR_BayerGB2BGR, cv::COLOR_BayerRG2BGR,
                       cv::COLOR_BayerGR2BGR};
  for (PixelFormat f : kBayerFormats) {
    cv::Mat raw;
    mosaic(bgr, f, &raw);
    // The renderer's own Bayer output is the mosaic of its BGR output, byte for byte.
    const cv::Mat rendered_raw = flatBoardImage(f);
    ASSERT_EQ(rendered_raw.type(), CV_8UC1);
    EXPECT_EQ(cv::norm(raw, rendered_raw, cv::NORM_INF), 0.0) << pixelFormatName(f);
    int matching = -1, num_matching = 0;
    for (int code : codes) {
      cv::Mat back;
      cv::cvtColor(raw, back, code);
      int max_err = 0;
      for (const cv::Point& p : flat)
        for (int ch = 0; ch < 3; ++ch)
          max_err = std::max(
              max_err, std::abs(int(back.at<cv::Vec3b>(p)[ch]) - int(bgr.at<cv::Vec3b>(p)[ch])));
      if (max_err <= 1) {
        matching = code;
        ++num_matching;
      }
    }
    EXPECT_EQ(num_matching, 1) << pixelFormatName(f);
    EXPECT_EQ(matching, bayerToBgrCode(f)) << pixelFormatName(f);
  }
  EXPECT_EQ(bayerToBgrCode(PixelFormat::kBgr), -1);
}

TEST(RendererNoise, FlatRegionStdMatchesShotPlusReadModel) {
  for (const double board : {0.03, 0.45}) {
    for (PixelFormat f : {PixelFormat::kRggb, PixelFormat::kBgr}) {
      RenderConfig c;
      c.format = f;
      c.background = false;
      c.board_bgr = Eigen::Vector3d::Constant(board);
      c.board_margin_m = 0.4;
      c.noise = false;
      const Eigen::Isometry3d T =
          lookAt(Eigen::Vector3d(0.05, 0.0, 0.6), Eigen::Vector3d(0.05, 0.0, 0.0));
      Renderer r(CameraModel::defaultVga(), Pattern{}, c);
      cv::Mat clean, noisy;
      r.render(T, 1, &clean, nullptr);
      c.noise = true;
      r.setConfig(c);
      r.render(T, 99, &noisy, nullptr);
      // Top-left block: board only (the balls are near the centre).
      const int ch = clean.channels();
      const std::uint8_t level = clean.ptr<std::uint8_t>(20)[20 * ch];
      double sum = 0, sum2 = 0;
      int n = 0;
      for (int y = 10; y < 110; ++y)
        for (int x = 10 * ch; x < 130 * ch; ++x) {
          ASSERT_EQ(clean.ptr<std::uint8_t>(y)[x], level);
          const double e = double(noisy.ptr<std::uint8_t>(y)[x]) - level;
          sum += e;
          sum2 += e * e;
          ++n;
        }
      const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
      // Rounding to 8 bit adds a uniform 1/12 DN^2.
      const double model = std::sqrt(level / c.shot_noise_gain_e_per_dn +
                                     c.read_noise_dn * c.read_noise_dn + 1.0 / 12.0);
      EXPECT_NEAR(sd, model, 0.04 * model) << "level " << int(level);
      EXPECT_NEAR(mean, 0.0, 0.08);
    }
  }
}

TEST(RendererNoise, SameSeedSameBytesOtherSeedOtherBytes) {
  RenderConfig c;
  Renderer r(CameraModel::defaultVga(), Pattern{}, c);
  const Eigen::Isometry3d T =
      cameraFromVehicle(makeT_world_body(Eigen::Vector3d(1.6, 0.05, 0.8), 0.02, -0.01, kPi));
  cv::Mat a, b, d;
  r.render(T, 42, &a, nullptr);
  r.render(T, 42, &b, nullptr);
  r.render(T, 43, &d, nullptr);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::countNonZero(a != d), a.total() / 2);
  // Another renderer built the same way gives the same bytes.
  Renderer r2(CameraModel::defaultVga(), Pattern{}, c);
  r2.render(T, 42, &d, nullptr);
  EXPECT_EQ(cv::norm(a, d, cv::NORM_INF), 0.0);
  // Without noise the seed does not matter.
  c.noise = false;
  r.setConfig(c);
  r.render(T, 1, &a, nullptr);
  r.render(T, 2, &b, nullptr);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
}

TEST(RendererMotionBlur, WidensTheSphereAlongTheMotion) {
  RenderConfig c = coverageConfig();
  c.motion_blur_samples = 16;
  const CameraModel cam = CameraModel::defaultVga();
  Renderer r(cam, Pattern{}, c);
  const Eigen::Vector3d m = Pattern{}.markers_m[1];
  const double dist = 0.8;
  const Eigen::Isometry3d T_mid = lookAt(m + Eigen::Vector3d(0, 0, dist), m);
  // Camera moves along its x axis: the image moves along u by 12 px over the exposure.
  const double half_shift_m = 6.0 * dist / cam.fx_px;
  Eigen::Isometry3d open = T_mid, close = T_mid;
  open.translation().x() += half_shift_m;
  close.translation().x() -= half_shift_m;
  cv::Mat still, blurred;
  RenderTruth t_still, t_blur;
  r.render(T_mid, 1, &still, &t_still);
  r.render(open, close, 1, &blurred, &t_blur);
  EXPECT_LT((t_blur.marker_px[1] - t_still.marker_px[1]).norm(), 1e-6);
  auto extent = [&](const cv::Mat& img, bool along_u) {
    const cv::Mat cov = coverageOf(img);
    const Eigen::Vector2d ctr = t_still.marker_px[1];
    int lo = 100000, hi = -1;
    for (int k = -40; k <= 40; ++k) {
      const int x = along_u ? int(std::lround(ctr.x())) + k : int(std::lround(ctr.x()));
      const int y = along_u ? int(std::lround(ctr.y())) : int(std::lround(ctr.y())) + k;
      if (cov.at<double>(y, x) > 0.02) {
        lo = std::min(lo, k);
        hi = std::max(hi, k);
      }
    }
    return hi - lo + 1;
  };
  EXPECT_NEAR(extent(blurred, true) - extent(still, true), 12, 2);
  EXPECT_LE(std::abs(extent(blurred, false) - extent(still, false)), 1);
  // Blur keeps the total light: coverage area unchanged.
  const double a0 = blobIn(coverageOf(still), t_still.marker_px[1], 40).area;
  const double a1 = blobIn(coverageOf(blurred), t_still.marker_px[1], 40).area;
  EXPECT_NEAR(a1, a0, 0.01 * a0);
}

TEST(RendererScene, DefaultRigSeesLmrsInImageOrderAndNoOrangeClutter) {
  RenderConfig c;
  c.format = PixelFormat::kBgr;
  c.noise = false;
  Renderer r(CameraModel::defaultVga(), Pattern{}, c);
  const Eigen::Isometry3d T =
      cameraFromVehicle(makeT_world_body(Eigen::Vector3d(1.6, 0.0, 0.8), 0.0, 0.0, kPi));
  cv::Mat img;
  RenderTruth truth;
  r.render(T, 5, &img, &truth);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(truth.marker_visible[i]) << i;
  EXPECT_LT(truth.marker_px[0].y(), truth.marker_px[1].y());
  EXPECT_LT(truth.marker_px[1].y(), truth.marker_px[2].y());
  EXPECT_LT(truth.marker_px[2].y(), truth.marker_px[3].y());
  // Orange-looking pixels (hue 0..50 deg, saturated, bright), outside the balls.
  auto orangeOutsideBalls = [&](const cv::Mat& bgr) {
    cv::Mat hsv;
    cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
    int count = 0;
    for (int y = 0; y < hsv.rows; ++y)
      for (int x = 0; x < hsv.cols; ++x) {
        bool near_ball = false;
        for (int i = 0; i < 4; ++i)
          near_ball |=
              (Eigen::Vector2d(x, y) - truth.marker_px[i]).norm() < truth.marker_radius_px[i] + 3;
        const cv::Vec3b p = hsv.at<cv::Vec3b>(y, x);
        if (!near_ball && p[0] <= 25 && p[1] > 150 && p[2] > 100) ++count;
      }
    return count;
  };
  EXPECT_EQ(orangeOutsideBalls(img), 0);
  // The room is there: no pixel shows the void colour, and the view has texture.
  cv::Scalar mean, sd;
  cv::meanStdDev(img, mean, sd);
  EXPECT_GT(sd[1], 10.0);
  // Balls are orange where the truth says.
  for (int i = 0; i < 4; ++i) {
    const cv::Vec3b p = img.at<cv::Vec3b>(int(std::lround(truth.marker_px[i].y())),
                                          int(std::lround(truth.marker_px[i].x())));
    EXPECT_GT(p[2], 200) << i;
    EXPECT_LT(p[0], 80) << i;
  }
  // An orange patch on the wall, added on purpose, shows up.
  c.clutter_patches.push_back({Eigen::Vector2d(-0.3, 0.6), Eigen::Vector2d(0.3, 0.2), c.ball_bgr});
  r.setConfig(c);
  r.render(T, 5, &img, nullptr);
  EXPECT_GT(orangeOutsideBalls(img), 300);
}

TEST(RendererScene, DistractorAppearsWhereProjectedAndBoardHidesOneBehindIt) {
  RenderConfig c = coverageConfig();
  Distractor front;
  front.centre_pattern_m = Eigen::Vector3d(0.1, -0.3, 0.1);
  front.bgr = Eigen::Vector3d::Constant(kBall);
  Distractor behind = front;
  behind.centre_pattern_m = Eigen::Vector3d(0.05, 0.1, -0.2);  // behind the board
  c.distractors = {front, behind};
  Renderer r(CameraModel::defaultVga(), Pattern{}, c);
  const Eigen::Isometry3d T =
      lookAt(Eigen::Vector3d(0.05, 0.0, 1.0), Eigen::Vector3d(0.05, 0.0, 0.0));
  cv::Mat img;
  r.render(T, 1, &img, nullptr);
  const cv::Mat cov = coverageOf(img);
  Eigen::Vector2d uv_front, uv_behind;
  ASSERT_TRUE(r.camera().project(T * front.centre_pattern_m, &uv_front));
  ASSERT_TRUE(r.camera().project(T * behind.centre_pattern_m, &uv_behind));
  EXPECT_GT(cov.at<double>(int(std::lround(uv_front.y())), int(std::lround(uv_front.x()))), 0.99);
  EXPECT_LT(cov.at<double>(int(std::lround(uv_behind.y())), int(std::lround(uv_behind.x()))), 0.01);
  // Without the board (margin small, distractor outside it) it shows.
  c.distractors[1].centre_pattern_m = Eigen::Vector3d(0.05, 0.45, -0.2);
  c.board_margin_m = 0.02;
  r.setConfig(c);
  r.render(T, 1, &img, nullptr);
  ASSERT_TRUE(r.camera().project(T * c.distractors[1].centre_pattern_m, &uv_behind));
  EXPECT_GT(
      coverageOf(img).at<double>(int(std::lround(uv_behind.y())), int(std::lround(uv_behind.x()))),
      0.99);
}

TEST(RendererImage, TypesSizesAndNoReallocation) {
  RenderConfig c;
  Renderer r(CameraModel::defaultVga(), Pattern{}, c);
  const Eigen::Isometry3d T =
      cameraFromVehicle(makeT_world_body(Eigen::Vector3d(1.6, 0.0, 0.8), 0.0, 0.0, kPi));
  cv::Mat img;
  r.render(T, 1, &img, nullptr);
  EXPECT_EQ(img.type(), CV_8UC1);
  EXPECT_EQ(img.cols, 640);
  EXPECT_EQ(img.rows, 480);
  const std::uint8_t* data = img.data;
  r.render(T, 2, &img, nullptr);
  EXPECT_EQ(img.data, data);
  c.format = PixelFormat::kBgr;
  r.setConfig(c);
  r.render(T, 2, &img, nullptr);
  EXPECT_EQ(img.type(), CV_8UC3);
}

TEST(RendererImage, FullHdCameraScalesTheImage) {
  RenderConfig c;
  const CameraModel hd = CameraModel::withOpeningAngle(1920, 1080, degToRad(48.0));
  Renderer r_hd(hd, Pattern{}, c);
  Renderer r_vga(CameraModel::defaultVga(), Pattern{}, c);
  const Eigen::Isometry3d T =
      cameraFromVehicle(makeT_world_body(Eigen::Vector3d(1.6, 0.0, 0.8), 0.0, 0.0, kPi));
  cv::Mat img;
  RenderTruth t_hd, t_vga;
  r_hd.render(T, 1, &img, &t_hd);
  EXPECT_EQ(img.cols, 1920);
  EXPECT_EQ(img.rows, 1080);
  t_vga = r_vga.truthFor(T);
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(t_hd.marker_visible[i]);
    EXPECT_NEAR(t_hd.marker_radius_px[i], 3.0 * t_vga.marker_radius_px[i],
                0.01 * t_hd.marker_radius_px[i]);
    // Balls are bright in the raw image at their centres (in the red pixel of the cell).
    const int u = int(std::lround(t_hd.marker_px[i].x())),
              v = int(std::lround(t_hd.marker_px[i].y()));
    double peak = 0;
    cv::minMaxLoc(img(cv::Rect(u - 1, v - 1, 3, 3)), nullptr, &peak);
    EXPECT_GT(peak, 200) << i;
  }
}

TEST(RendererTruth, BehindTheCameraIsNotVisible) {
  Renderer r(CameraModel::defaultVga(), Pattern{}, RenderConfig{});
  // Looking away from the pattern.
  const RenderTruth t = r.truthFor(lookAt(Eigen::Vector3d(0, 0, 1.0), Eigen::Vector3d(0, 0, 2.0)));
  for (int i = 0; i < 4; ++i) {
    EXPECT_FALSE(t.marker_visible[i]);
    EXPECT_TRUE(std::isnan(t.marker_px[i].x()));
  }
  cv::Mat img;
  RenderConfig c;
  c.noise = false;
  c.background = false;
  c.format = PixelFormat::kBgr;
  r.setConfig(c);
  r.render(lookAt(Eigen::Vector3d(0, 0, 1.0), Eigen::Vector3d(0, 0, 2.0)), 1, &img, nullptr);
  // Nothing is hit: the whole image is the dim void grey.
  cv::Scalar mean, sd;
  cv::meanStdDev(img, mean, sd);
  EXPECT_EQ(sd[0], 0.0);
  EXPECT_NEAR(mean[0], 255.0 * std::pow(0.04, 1 / 2.4) * 1.055 - 0.055 * 255.0, 1.0);
}

TEST(RenderConfigValidate, DefaultIsValidAndMessagesNameTheKey) {
  EXPECT_FALSE(RenderConfig{}.validate().has_value());
  auto expectKey = [](const RenderConfig& c, const std::string& key) {
    const auto msg = c.validate();
    ASSERT_TRUE(msg.has_value()) << key;
    EXPECT_NE(msg->find(key), std::string::npos) << *msg;
  };
  RenderConfig c;
  c.motion_blur_samples = 0;
  expectKey(c, "motion_blur_samples");
  c = {};
  c.ball_bgr.x() = 1.5;
  expectKey(c, "ball_bgr");
  c = {};
  c.board_bgr.y() = std::nan("");
  expectKey(c, "board_bgr");
  c = {};
  c.light_dir_pattern.setZero();
  expectKey(c, "light_dir_pattern");
  c = {};
  c.exposure_scale = 0.0;
  expectKey(c, "exposure_scale");
  c = {};
  c.read_noise_dn = -1.0;
  expectKey(c, "read_noise_dn");
  c = {};
  c.shot_noise_gain_e_per_dn = 0.0;
  expectKey(c, "shot_noise_gain_e_per_dn");
  c = {};
  c.wall_distance_m = 0.0;
  expectKey(c, "wall_distance_m");
  c = {};
  c.board_margin_m = -0.1;
  expectKey(c, "board_margin_m");
  c = {};
  c.ambient = -0.1;
  expectKey(c, "ambient");
  c = {};
  c.edge_supersampling = 0;
  expectKey(c, "edge_supersampling");
  c = {};
  c.distractors.push_back({});
  c.distractors.push_back({});
  c.distractors[1].diameter_m = 0.0;
  expectKey(c, "distractors[1].diameter_m");
  c = {};
  c.clutter_patches.push_back({});
  c.clutter_patches[0].size_m.x() = 0.0;
  expectKey(c, "clutter_patches[0].size_m");
}

TEST(CameraFromVehicle, MatchesTheRigTransforms) {
  const Eigen::Isometry3d T_world_body =
      makeT_world_body(Eigen::Vector3d(1.6, 0.1, 0.8), 0.05, -0.03, kPi - 0.1);
  const Eigen::Isometry3d T = cameraFromVehicle(T_world_body);
  // The pattern origin seen from the camera equals the world point mapped by hand.
  const Eigen::Vector3d origin_world(0, 0, 1.0);
  const Eigen::Vector3d expect =
      (T_world_body * CameraMount{}.T_body_camera()).inverse() * origin_world;
  EXPECT_LT((T * Eigen::Vector3d::Zero() - expect).norm(), 1e-12);
  // Facing the pattern: it is in front of the camera.
  EXPECT_GT((T * Eigen::Vector3d::Zero()).z(), 1.0);
}

// A photograph of four flat quadrants on the wall, seen by the default rig facing the pattern
// with the pattern hidden: each quadrant's colour where the photo puts it (upright, not
// mirrored), and nothing of the pattern.
TEST(RendererPhoto, WallShowsThePhotoUprightBehindTheOriginAndNoPattern) {
  const cv::Vec3b tl(200, 40, 40), tr(40, 200, 40), bl(40, 40, 200), br(180, 180, 180);
  cv::Mat photo(64, 96, CV_8UC3);
  for (int y = 0; y < photo.rows; ++y)
    for (int x = 0; x < photo.cols; ++x)
      photo.at<cv::Vec3b>(y, x) = y < 32 ? (x < 48 ? tl : tr) : (x < 48 ? bl : br);
  RenderConfig c;
  c.format = PixelFormat::kBgr;
  c.noise = false;
  c.ambient = 1.0;
  c.diffuse = 0.0;
  c.show_pattern = false;
  c.wall_photo = std::make_shared<const cv::Mat>(photo);
  c.floor_photo = c.wall_photo;
  const CameraModel cam = CameraModel::defaultVga();
  Renderer r(cam, Pattern{}, c);
  const Eigen::Isometry3d T =
      cameraFromVehicle(makeT_world_body(Eigen::Vector3d(1.5, 0.0, 1.0), 0.0, 0.0, kPi));
  cv::Mat img;
  RenderTruth truth;
  r.render(T, 1, &img, &truth);
  // The wall origin's pixel, and 60 px off it diagonally (inside the 5.12 m tile's centre).
  Eigen::Vector2d o;
  ASSERT_TRUE(cam.project(T * Eigen::Vector3d(0, 0, -c.wall_distance_m), &o));
  auto at = [&](double dx, double dy) {
    return img.at<cv::Vec3b>(int(std::lround(o.y() + dy)), int(std::lround(o.x() + dx)));
  };
  auto near = [](const cv::Vec3b& a, const cv::Vec3b& b) {
    for (int k = 0; k < 3; ++k)
      if (std::abs(int(a[k]) - int(b[k])) > 2) return false;
    return true;
  };
  EXPECT_TRUE(near(at(-60, -60), tl)) << at(-60, -60);
  EXPECT_TRUE(near(at(60, -60), tr)) << at(60, -60);
  EXPECT_TRUE(near(at(-60, 60), bl)) << at(-60, 60);
  EXPECT_TRUE(near(at(60, 60), br)) << at(60, 60);
  // No balls and no board: the pixels at the markers' truth are photo colours.
  for (int i = 0; i < 4; ++i) {
    const cv::Vec3b p = img.at<cv::Vec3b>(int(std::lround(truth.marker_px[i].y())),
                                          int(std::lround(truth.marker_px[i].x())));
    EXPECT_TRUE(near(p, tl) || near(p, tr) || near(p, bl) || near(p, br)) << i << " " << p;
  }
  // The pattern shown again: the board's dark grey covers the origin.
  c.show_pattern = true;
  r.setConfig(c);
  r.render(T, 1, &img, nullptr);
  EXPECT_LT(int(at(0, 0)[1]), 80);
}

TEST(RendererPhoto, ValidateNamesAPhotoThatIsNotBgr) {
  RenderConfig c;
  c.wall_photo = std::make_shared<const cv::Mat>(cv::Mat(8, 8, CV_8UC1, cv::Scalar(0)));
  ASSERT_TRUE(c.validate());
  EXPECT_NE(c.validate()->find("wall_photo"), std::string::npos) << *c.validate();
  c.wall_photo.reset();
  c.floor_photo = std::make_shared<const cv::Mat>();
  ASSERT_TRUE(c.validate());
  EXPECT_NE(c.validate()->find("floor_photo"), std::string::npos) << *c.validate();
}

}  // namespace
}  // namespace pingpose::sim
