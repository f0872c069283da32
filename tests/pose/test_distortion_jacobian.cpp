// The distortion Jacobian of the pose refinement (detail::distortWithJacobian, the code the
// Gauss-Newton pass runs) against central differences of CameraModel::distortNormalized(), the
// projection the rest of the project uses, over seeded random cameras, distortion
// coefficients and points (the pattern's markers seen from poses over the operating range,
// and points spread over and beyond the image).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdio>
#include <random>
#include <utility>
#include <vector>

#include "pingpose/common/camera.hpp"
#include "pingpose/common/pattern.hpp"
#include "pingpose/pose/detail/lanes.hpp"
#include "pose_test_utils.hpp"

namespace pingpose {
namespace {

using detail::Lanes;

// Central differences with step h in normalised coordinates. Their error is
// h^2 / 6 |f'''| + e_f / h, e_f the rounding error of one pixel value: here (|u| <= 2000 px)
// e_f <= ~1e-12 px and |f'''| is some tens of fx at |x|, |y| <= 0.6, so h = 1e-5 gives a few
// 1e-9 fx. kTolerance, 1e-7 fx, leaves round-off a wide margin, while a wrong term fails by
// orders of magnitude: every coefficient contributes over 1000 kTolerance somewhere in the
// samples (checked below).
constexpr double kStep = 1e-5;
constexpr double kTolerance = 1e-7;  // |J - J_numeric| / fx, per entry
constexpr int kCameras = 200;
constexpr int kPosesPerCamera = 20;   // four markers each
constexpr int kRandomPerCamera = 40;  // four points each

struct Sample {
  CameraModel camera;
  std::vector<std::array<Eigen::Vector2d, 4>> points;  // normalised, four per lane group
};

CameraModel randomCamera(std::mt19937_64* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  CameraModel c = CameraModel::defaultVga();
  c.fx_px = 600.0 + 300.0 * u(*rng);
  c.fy_px = c.fx_px * (1.0 + 0.1 * u(*rng));  // fx != fy: a transposed entry shows
  c.cx_px = 320.0 + 20.0 * u(*rng);
  c.cy_px = 240.0 + 20.0 * u(*rng);
  // k1 k2 p1 p2 k3 k4 k5 k6: barrel to pincushion, strong tangential terms, a rational part
  // whose denominator stays above 0.8 for |x|, |y| <= 0.6.
  c.distortion = {0.4 * u(*rng), 0.3 * u(*rng),  0.01 * u(*rng), 0.01 * u(*rng),
                  0.2 * u(*rng), 0.15 * u(*rng), 0.1 * u(*rng),  0.05 * u(*rng)};
  c.num_distortion = 8;
  return c;
}

std::vector<Sample> samples() {
  std::mt19937_64 rng(20261218);
  std::uniform_real_distribution<double> spread(-0.6, 0.6);
  const Pattern pattern;
  std::vector<Sample> out;
  for (int i = 0; i < kCameras; ++i) {
    Sample s;
    s.camera = randomCamera(&rng);
    for (int p = 0; p < kPosesPerCamera;) {
      Eigen::Isometry3d T_cp;
      if (!test::samplePose(test::OperatingRange{}, s.camera, pattern, &rng, &T_cp)) continue;
      std::array<Eigen::Vector2d, 4> xy;
      for (int m = 0; m < 4; ++m) xy[m] = (T_cp * pattern.markers_m[m]).hnormalized();
      s.points.push_back(xy);
      ++p;
    }
    for (int p = 0; p < kRandomPerCamera; ++p) {
      std::array<Eigen::Vector2d, 4> xy;
      for (auto& q : xy) q = Eigen::Vector2d(spread(rng), spread(rng));
      s.points.push_back(xy);
    }
    out.push_back(std::move(s));
  }
  return out;
}

// Lane m of distortWithJacobian: the pixel and the Jacobian d(u, v) / d(x, y).
struct Analytic {
  std::array<Eigen::Vector2d, 4> uv;
  std::array<Eigen::Matrix2d, 4> J;
};
Analytic analytic(const CameraModel& cam, const std::array<Eigen::Vector2d, 4>& xy) {
  const Lanes x = {xy[0].x(), xy[1].x(), xy[2].x(), xy[3].x()};
  const Lanes y = {xy[0].y(), xy[1].y(), xy[2].y(), xy[3].y()};
  Lanes u, v, j00, j01, j10, j11;
  detail::distortWithJacobian(cam, x, y, &u, &v, &j00, &j01, &j10, &j11);
  Analytic a;
  for (int m = 0; m < 4; ++m) {
    a.uv[m] = Eigen::Vector2d(u[m], v[m]);
    a.J[m] << j00[m], j01[m], j10[m], j11[m];
  }
  return a;
}

Eigen::Matrix2d numeric(const CameraModel& cam, const Eigen::Vector2d& xy) {
  Eigen::Matrix2d J;
  for (int c = 0; c < 2; ++c) {
    const Eigen::Vector2d h = Eigen::Vector2d::Unit(c) * kStep;
    J.col(c) = (cam.distortNormalized(xy + h) - cam.distortNormalized(xy - h)) / (2.0 * kStep);
  }
  return J;
}

// Largest |J - J_numeric| / fx over all samples, J from `camera_of(sample)` (the real camera,
// or a wrong one for the checks that the test can fail) and J_numeric from the real one.
template <class CameraOf>
double worstError(const std::vector<Sample>& all, CameraOf camera_of) {
  double worst = 0;
  for (const Sample& s : all) {
    const CameraModel analytic_cam = camera_of(s.camera);
    for (const auto& xy : s.points) {
      const Analytic a = analytic(analytic_cam, xy);
      for (int m = 0; m < 4; ++m)
        worst = std::max(
            worst, (a.J[m] - numeric(s.camera, xy[m])).cwiseAbs().maxCoeff() / s.camera.fx_px);
    }
  }
  return worst;
}

TEST(DistortionJacobian, MatchesCentralDifferencesOfTheCameraModel) {
  const std::vector<Sample> all = samples();
  double worst_value_px = 0;
  int n = 0;
  for (const Sample& s : all)
    for (const auto& xy : s.points) {
      const Analytic a = analytic(s.camera, xy);
      for (int m = 0; m < 4; ++m) {
        // The value is the camera model's too (Horner's scheme against powers: round-off).
        worst_value_px =
            std::max(worst_value_px, (a.uv[m] - s.camera.distortNormalized(xy[m])).norm());
        ++n;
      }
    }
  EXPECT_EQ(n, kCameras * (kPosesPerCamera + kRandomPerCamera) * 4);
  EXPECT_LT(worst_value_px, 1e-9);
  const double worst = worstError(all, [](const CameraModel& c) { return c; });
  EXPECT_LT(worst, kTolerance);
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", worst);
  RecordProperty("worst_relative_error", text);
}

// The check can fail: a Jacobian with the sign of any one coefficient wrong (as a sign slip in
// that coefficient's terms would make it), or without its terms, is rejected by far.
TEST(DistortionJacobian, TheCheckRejectsAJacobianWithAnyCoefficientWrong) {
  const std::vector<Sample> all = samples();
  for (int i = 0; i < 8; ++i) {
    for (const double factor : {-1.0, 0.0}) {
      const double worst = worstError(all, [&](CameraModel c) {
        c.distortion[i] *= factor;
        return c;
      });
      EXPECT_GT(worst, 1000.0 * kTolerance) << "coefficient " << i << " times " << factor;
    }
  }
  // The pinhole part: fx and fy swapped (a transposed row scaling).
  const double swapped = worstError(all, [](CameraModel c) {
    std::swap(c.fx_px, c.fy_px);
    return c;
  });
  EXPECT_GT(swapped, 1000.0 * kTolerance);
}

}  // namespace
}  // namespace pingpose
