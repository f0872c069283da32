// Detector stages 4 and 5 alone: sub-pixel edges of analytic straight edges, and the circle
// fit and sphere correction on points of known circles and ellipses.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "circle_fit.hpp"
#include "subpixel_edges.hpp"

namespace pingpose::detector_detail {
namespace {

// Coverage of the pixel at t (covering t - 0.5 .. t + 0.5) by an edge at e on a line normal
// to it: the region lies at lower t.
double boxCoverage(double t, double e) {
  return std::clamp(e - (t - 0.5), 0.0, 1.0);
}

// Coverage of the pixel at (t, s) of an edge whose normal makes angle theta with the line:
// inside where (x - e) cos(theta) + y sin(theta) < 0, by 64 x 64 samples.
double obliqueCoverage(double t, double s, double e, double theta) {
  int in = 0;
  const int n = 64;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double x = t - 0.5 + (i + 0.5) / n, y = s - 0.5 + (j + 0.5) / n;
      in += (x - e) * std::cos(theta) + y * std::sin(theta) < 0;
    }
  return static_cast<double>(in) / (n * n);
}

TEST(StageEdges, CoverageSumIsExactForAStraightEdgeAcrossTheLine) {
  for (double e = -1.0; e <= 1.5; e += 0.01) {
    double cov[4];
    for (int t = -1; t <= 2; ++t) cov[t + 1] = boxCoverage(t, e);
    EXPECT_NEAR(edgeFromCoverages(cov), e, 1e-12) << e;
  }
}

TEST(StageEdges, ObliqueEdgesWithinTheStatedBound) {
  // Up to about 0.05 px per point past 31 degrees, zero on average over the edge's phase.
  for (double deg : {0.0, 20.0, 40.0, 55.0}) {
    const double theta = deg * std::numbers::pi / 180;
    double sum = 0, worst = 0;
    int n = 0;
    for (double e = -0.5; e <= 0.5; e += 0.05) {
      double cov[4];
      for (int t = -1; t <= 2; ++t) cov[t + 1] = obliqueCoverage(t, 0, e, theta);
      const double err = edgeFromCoverages(cov) - e;
      sum += err, worst = std::max(worst, std::abs(err)), ++n;
    }
    EXPECT_LT(worst, deg < 31 ? 0.01 : 0.07) << deg;
    EXPECT_LT(std::abs(sum / n), 0.02) << deg;
  }
}

TEST(StageEdges, ScoreLineEdgeInBothDirections) {
  // Region 10..30 on a line; inside score 150, outside 20; edges at 9.5 - d and 30.5 + d.
  for (double d = -0.45; d <= 0.45; d += 0.15) {
    const double lo = 9.5 - d, hi = 30.5 + d;
    const auto score = [&](int i) {
      const double cov_lo = std::clamp(i + 0.5 - lo, 0.0, 1.0);  // inside above lo
      const double cov_hi = std::clamp(hi - (i - 0.5), 0.0, 1.0);
      return 20 + 130 * std::min(cov_lo, cov_hi);
    };
    double pos = 0;
    ASSERT_TRUE(edgeFromScores(score, 10, 30, -1, 0, 40, &pos));
    EXPECT_NEAR(pos, lo, 1e-9) << d;
    ASSERT_TRUE(edgeFromScores(score, 30, 10, 1, 0, 40, &pos));
    EXPECT_NEAR(pos, hi, 1e-9) << d;
    // No contrast, or the window leaving the line: no edge.
    const auto flat = [](int) { return 50.0; };
    EXPECT_FALSE(edgeFromScores(flat, 10, 30, -1, 0, 40, &pos));
    EXPECT_FALSE(edgeFromScores(score, 10, 30, -1, 8, 40, &pos));
  }
}

TEST(StageEdges, RawLineEdgeFromTwoChannelsAndWithShading) {
  // A raw line: even t one channel (levels 200 in, 30 out), odd t another (70 in, 25 out).
  const double fg[2] = {200, 70}, bg[2] = {30, 25};
  for (double e = -0.4; e <= 1.0; e += 0.1) {
    for (double shade : {0.0, 6.0}) {  // inside level falling by shade per pixel outwards
      const auto raw = [&](int t, int) {
        const int par = t & 1;
        const double inside = fg[par] - shade * std::min(t + 0.0, -0.5) * -1.0;
        return bg[par] + (inside - bg[par]) * boxCoverage(t, e);
      };
      double pos = 0;
      ASSERT_TRUE(edgeFromRaw(raw, 1, 20, 10, 1, 0, 40, &pos)) << e;
      EXPECT_NEAR(pos, 20 + e, shade == 0 ? 1e-9 : 0.03) << e << " shade " << shade;
      ASSERT_TRUE(edgeFromRaw(raw, 1, 20, 30, -1, 0, 40, &pos)) << e;
      EXPECT_NEAR(pos, 20 - e, shade == 0 ? 1e-9 : 0.03) << e << " shade " << shade;
    }
  }
  // Too short a run, or the outside past the line's end.
  const auto raw = [](int t, int) { return t < 1 ? 200.0 : 30.0; };
  double pos = 0;
  EXPECT_FALSE(edgeFromRaw(raw, 1, 20, 18, 1, 0, 40, &pos));
  EXPECT_FALSE(edgeFromRaw(raw, 1, 20, 10, 1, 0, 23, &pos));
}

// Points of a circle (arc from a0 over span radians), with Gaussian noise along the radius.
void circlePoints(double cx, double cy, double r, double a0, double span, int n, double sigma,
                  std::mt19937* rng, std::vector<double>* xs, std::vector<double>* ys) {
  std::normal_distribution<double> noise(0, sigma);
  for (int i = 0; i < n; ++i) {
    const double a = a0 + span * i / n;
    const double rr = r + (sigma > 0 ? noise(*rng) : 0.0);
    xs->push_back(cx + rr * std::cos(a));
    ys->push_back(cy + rr * std::sin(a));
  }
}

TEST(StageFit, ExactPointsOfFullAndPartialCircles) {
  std::mt19937 rng(1);
  for (double span : {2 * std::numbers::pi, std::numbers::pi, std::numbers::pi / 2}) {
    std::vector<double> xs, ys;
    circlePoints(101.3, 57.9, 12.4, 0.3, span, 40, 0, &rng, &xs, &ys);
    double cx, cy, r;
    ASSERT_TRUE(fitCircle(xs.data(), ys.data(), 40, 40, 0.4, &cx, &cy, &r)) << span;
    EXPECT_NEAR(cx, 101.3, 1e-6) << span;
    EXPECT_NEAR(cy, 57.9, 1e-6) << span;
    EXPECT_NEAR(r, 12.4, 1e-6) << span;
  }
}

TEST(StageFit, NoisyPointsWithinTheExpectedError) {
  // sigma 0.1 px on 60 points of a full circle: centre error ~ sigma sqrt(2 / n) = 0.018 px.
  std::mt19937 rng(7);
  double worst = 0;
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<double> xs, ys;
    circlePoints(50, 40, 9, 0.1 * trial, 2 * std::numbers::pi, 60, 0.1, &rng, &xs, &ys);
    double cx, cy, r;
    ASSERT_TRUE(fitCircle(xs.data(), ys.data(), 60, 60, 1.0, &cx, &cy, &r));
    worst = std::max(worst, std::hypot(cx - 50, cy - 40));
    EXPECT_NEAR(r, 9, 0.06);
  }
  EXPECT_LT(worst, 0.08);
  EXPECT_GT(worst, 0.005);  // the noise does reach the fit
}

TEST(StageFit, PointsFarOffAreGatedAndRestPointsWeighLess) {
  std::mt19937 rng(3);
  std::vector<double> xs, ys;
  circlePoints(20, 30, 10, 0, 2 * std::numbers::pi, 48, 0, &rng, &xs, &ys);
  // Three points 3 px outside on one side.
  for (double a : {0.0, 0.1, 0.2})
    xs.push_back(20 + 13 * std::cos(a)), ys.push_back(30 + 13 * std::sin(a));
  double cx, cy, r;
  ASSERT_TRUE(fitCircle(xs.data(), ys.data(), 51, 51, 0.4, &cx, &cy, &r));
  EXPECT_NEAR(cx, 20, 1e-6);
  EXPECT_NEAR(cy, 30, 1e-6);
  EXPECT_NEAR(r, 10, 1e-6);
  // Rest points (from n_full on) pull the fit by their weight: the 24 points of the second
  // half moved outwards by 0.2 px, weight 0 against weight 1.
  std::vector<double> xa, ya;
  circlePoints(0, 0, 10, 0, std::numbers::pi, 24, 0, &rng, &xa, &ya);
  circlePoints(0, 0, 10.2, std::numbers::pi, std::numbers::pi, 24, 0, &rng, &xa, &ya);
  double c0x, c0y, r0, c1x, c1y, r1;
  ASSERT_TRUE(fitCircle(xa.data(), ya.data(), 48, 24, 1e-9, &c0x, &c0y, &r0));
  ASSERT_TRUE(fitCircle(xa.data(), ya.data(), 48, 24, 1.0, &c1x, &c1y, &r1));
  EXPECT_NEAR(r0, 10, 1e-4);
  EXPECT_NEAR(c0y, 0, 1e-4);
  EXPECT_LT(c1y, -0.05);  // pulled towards the wider half (negative y)
}

TEST(StageFit, IllPosedInputsFail) {
  double cx, cy, r;
  const double x4[] = {0, 1, 2, 3}, y4[] = {0, 1, 0, 1};
  EXPECT_FALSE(fitCircle(x4, y4, 4, 4, 1, &cx, &cy, &r));
  const double xl[] = {0, 1, 2, 3, 4, 5, 6}, yl[] = {0, 1, 2, 3, 4, 5, 6};
  EXPECT_FALSE(fitCircle(xl, yl, 7, 7, 1, &cx, &cy, &r));
}

TEST(StageFit, RadialSemiAxisOfAnEllipseAndTheSphereCorrection) {
  const CameraModel cam = CameraModel::defaultVga();  // no distortion
  // An ellipse centred off-axis, semi-axis a along the radial direction, b across.
  const double cx = 520, cy = 400, a = 11, b = 9.5;
  const Eigen::Vector2d u = Eigen::Vector2d((cx - cam.cx_px) / cam.fx_px * cam.fx_px,
                                            (cy - cam.cy_px) / cam.fy_px * cam.fy_px)
                                .normalized();
  std::vector<double> xs, ys;
  for (int i = 0; i < 64; ++i) {
    const double t = 2 * std::numbers::pi * i / 64;
    const double pu = a * std::cos(t), pv = b * std::sin(t);
    xs.push_back(cx + pu * u.x() - pv * u.y());
    ys.push_back(cy + pu * u.y() + pv * u.x());
  }
  EXPECT_NEAR(radialSemiAxis(cam, xs.data(), ys.data(), 64, cx, cy, 10), a, 1e-9);
  // Outside 0.8 .. 1.5 r, or too few points: r itself.
  EXPECT_EQ(radialSemiAxis(cam, xs.data(), ys.data(), 64, cx, cy, 5), 5);
  EXPECT_EQ(radialSemiAxis(cam, xs.data(), ys.data(), 7, cx, cy, 10), 10);
  // Pinhole: the extreme rays at c +- a u have normalised radial distances rho1, rho2;
  // the centre ray is at tan((atan rho1 + atan rho2) / 2) along the same direction.
  const Eigen::Vector2d c(cx, cy);
  const Eigen::Vector2d n = cam.normalizedOfPixel(c), dir = n.normalized();
  const double rho1 = cam.normalizedOfPixel(c - a * u).dot(dir);
  const double rho2 = cam.normalizedOfPixel(c + a * u).dot(dir);
  const Eigen::Vector2d expected =
      cam.pixelOfNormalized(std::tan(0.5 * (std::atan(rho1) + std::atan(rho2))) * dir);
  const Eigen::Vector2d got = sphereCorrected(cam, c, a);
  EXPECT_NEAR(got.x(), expected.x(), 1e-9);
  EXPECT_NEAR(got.y(), expected.y(), 1e-9);
  EXPECT_LT((got - c).norm(), 1.0);
  EXPECT_GT((got - c).norm(), 0.01);  // towards the principal point
  EXPECT_LT((got - Eigen::Vector2d(cam.cx_px, cam.cy_px)).norm(),
            (c - Eigen::Vector2d(cam.cx_px, cam.cy_px)).norm());
  // On the optical axis nothing moves.
  const Eigen::Vector2d pp(cam.cx_px, cam.cy_px);
  EXPECT_EQ(sphereCorrected(cam, pp, 10), pp);
}

}  // namespace
}  // namespace pingpose::detector_detail
