// Tests of the camera effects of benchmark sets (sim/camera_effects.hpp): each stage against
// what it must do to a known image.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "pingpose/common/image_cv.hpp"
#include "pingpose/sim/camera_effects.hpp"
#include "pingpose/sim/renderer.hpp"

namespace pingpose::sim {
namespace {

double linear(double dn) {
  const double v = dn / 255.0;
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

// Every 8-bit level in every channel, in a few rows.
cv::Mat allLevels() {
  cv::Mat m(4, 256, CV_8UC3);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < 256; ++x)
      m.at<cv::Vec3b>(y, x) = cv::Vec3b(x, (x + 85 * y) % 256, (255 - x + 40 * y) % 256);
  return m;
}

TEST(CameraEffects, NoEffectNoNoiseGivesTheSameBytes) {
  CameraEffects fx;
  fx.noise = false;
  const cv::Mat in = allLevels();
  cv::Mat out;
  applyCameraEffects(in, fx, 1, &out);
  ASSERT_EQ(out.type(), CV_8UC3);
  EXPECT_EQ(cv::norm(in, out, cv::NORM_INF), 0.0);
}

TEST(CameraEffects, WhiteBalanceAndExposureScaleLinearLightAndClip) {
  CameraEffects fx;
  fx.noise = false;
  fx.white_balance_bgr = {0.5, 1.0, 1.5};
  const cv::Mat in(8, 8, CV_8UC3, cv::Scalar(150, 150, 150));
  cv::Mat out;
  applyCameraEffects(in, fx, 1, &out);
  const cv::Vec3b p = out.at<cv::Vec3b>(3, 3);
  EXPECT_NEAR(linear(p[0]), 0.5 * linear(150), 0.004);
  EXPECT_NEAR(linear(p[1]), linear(150), 0.004);
  EXPECT_NEAR(linear(p[2]), 1.5 * linear(150), 0.006);
  fx.white_balance_bgr = {1, 1, 1};
  fx.exposure_gain = 4.0;  // 4 x 0.305 > 1: clipped
  applyCameraEffects(in, fx, 1, &out);
  EXPECT_EQ(out.at<cv::Vec3b>(3, 3), cv::Vec3b(255, 255, 255));
}

TEST(CameraEffects, ColourResponseMixesChannels) {
  CameraEffects fx;
  fx.noise = false;
  fx.colour_response << 0, 0, 1, 0, 1, 0, 1, 0, 0;  // swaps B and R
  const cv::Mat in = allLevels();
  cv::Mat out, swapped;
  applyCameraEffects(in, fx, 1, &out);
  cv::cvtColor(in, swapped, cv::COLOR_BGR2RGB);
  EXPECT_LE(cv::norm(swapped, out, cv::NORM_INF), 0.0);
}

TEST(CameraEffects, DefocusSpreadsAnEdgeAndKeepsFlatAreas) {
  CameraEffects fx;
  fx.noise = false;
  fx.defocus_sigma_px = 2.0;
  cv::Mat in(40, 40, CV_8UC3, cv::Scalar(0, 0, 0));
  in(cv::Rect(20, 0, 20, 40)).setTo(cv::Scalar(200, 200, 200));
  cv::Mat out;
  applyCameraEffects(in, fx, 1, &out);
  EXPECT_EQ(out.at<cv::Vec3b>(20, 2)[1], 0);
  EXPECT_EQ(out.at<cv::Vec3b>(20, 37)[1], 200);
  const int just_left = out.at<cv::Vec3b>(20, 19)[1];
  EXPECT_GT(just_left, 60);  // half the linear light of the bright side, sRGB-encoded
  EXPECT_LT(just_left, 170);
}

TEST(CameraEffects, RawIsTheMosaicAndDebayeredIsBgrOfTheSameSize) {
  CameraEffects fx;
  fx.noise = false;
  const cv::Mat in = allLevels();
  for (PixelFormat f :
       {PixelFormat::kRggb, PixelFormat::kBggr, PixelFormat::kGrbg, PixelFormat::kGbrg}) {
    fx.bayer = f;
    fx.output = CameraOutput::kRaw;
    cv::Mat raw, expect;
    applyCameraEffects(in, fx, 1, &raw);
    mosaic(in, f, &expect);
    ASSERT_EQ(raw.type(), CV_8UC1);
    EXPECT_EQ(cv::norm(raw, expect, cv::NORM_INF), 0.0) << pixelFormatName(f);
    EXPECT_EQ(fx.outputFormat(), f);
    fx.output = CameraOutput::kDebayered;
    cv::Mat bgr;
    applyCameraEffects(in, fx, 1, &bgr);
    EXPECT_EQ(bgr.type(), CV_8UC3);
    EXPECT_EQ(bgr.size(), in.size());
    EXPECT_EQ(fx.outputFormat(), PixelFormat::kBgr);
  }
  // A flat colour survives demosaicing away from the border.
  const cv::Mat flat(32, 32, CV_8UC3, cv::Scalar(30, 90, 220));
  cv::Mat bgr;
  applyCameraEffects(flat, fx, 1, &bgr);
  EXPECT_LE(cv::norm(bgr(cv::Rect(4, 4, 24, 24)) - cv::Scalar(30, 90, 220), cv::NORM_INF), 1.0);
}

TEST(CameraEffects, JpegAndNoiseAreSeededAndChangeTheBytes) {
  CameraEffects fx;
  const cv::Mat in(48, 64, CV_8UC3, cv::Scalar(60, 120, 200));
  cv::Mat a, b, c;
  applyCameraEffects(in, fx, 7, &a);
  applyCameraEffects(in, fx, 7, &b);
  applyCameraEffects(in, fx, 8, &c);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 0.0);
  // The noise's spread matches the model at this level (green, 120 DN).
  cv::Scalar mean, sd;
  cv::meanStdDev(a, mean, sd);
  EXPECT_NEAR(sd[1], std::sqrt(120.0 / 8.0 + 1.5 * 1.5), 0.5);
  fx.noise = false;
  fx.jpeg_quality = 30;
  cv::Mat grad(48, 64, CV_8UC3);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) grad.at<cv::Vec3b>(y, x) = cv::Vec3b(4 * x, 5 * y, (x * y) % 256);
  applyCameraEffects(grad, fx, 1, &a);
  EXPECT_EQ(a.type(), CV_8UC3);
  EXPECT_GT(cv::norm(a, grad, cv::NORM_INF), 0.0);
}

TEST(CameraEffects, ValidateNamesTheField) {
  auto expectField = [](const CameraEffects& fx, const std::string& field) {
    const auto e = fx.validate();
    ASSERT_TRUE(e) << field;
    EXPECT_EQ(e->rfind(field, 0), 0u) << *e;
  };
  EXPECT_FALSE(CameraEffects{}.validate());
  CameraEffects fx;
  fx.white_balance_bgr.x() = 0.0;
  expectField(fx, "white_balance_bgr");
  fx = {};
  fx.exposure_gain = -1;
  expectField(fx, "exposure_gain");
  fx = {};
  fx.defocus_sigma_px = 50;
  expectField(fx, "defocus_sigma_px");
  fx = {};
  fx.output = CameraOutput::kRaw;
  fx.bayer = PixelFormat::kBgr;
  expectField(fx, "bayer");
  fx.bayer = PixelFormat::kRggb;
  fx.jpeg_quality = 80;
  expectField(fx, "jpeg_quality");
}

}  // namespace
}  // namespace pingpose::sim
