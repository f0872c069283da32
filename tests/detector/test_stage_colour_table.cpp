// Detector stage 1 alone: the colour table against OpenCV's HSV conversion, and the scan's
// pre-test bounds against every colour the table accepts.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "pingpose/detector/detector.hpp"
#include "scan.hpp"

namespace pingpose::detector_detail {
namespace {

// HSV by OpenCV (float image: H in degrees, S in 0..1, V in 0..255), an implementation
// independent of classifyHsv.
bool opencvSaysMarker(double b, double g, double r, const ColourThresholds& t) {
  cv::Mat bgr(1, 1, CV_32FC3, cv::Scalar(b, g, r)), hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  const cv::Vec3f p = hsv.at<cv::Vec3f>(0, 0);
  const double h = p[0], s = p[1], v = p[2] / 255.0;
  if (!(s > 0) || v < t.min_value || s < t.min_saturation) return false;
  for (double k : {-360.0, 0.0, 360.0})
    if (h + k >= t.hue_min_deg && h + k <= t.hue_max_deg) return true;
  return false;
}

std::vector<ColourThresholds> thresholdSets() {
  ColourThresholds wide;
  wide.hue_min_deg = -30, wide.hue_max_deg = 90, wide.min_saturation = 0.2, wide.min_value = 0.05;
  ColourThresholds green;
  green.hue_min_deg = 90, green.hue_max_deg = 150;
  ColourThresholds red;
  red.hue_min_deg = -15, red.hue_max_deg = 10;
  return {ColourThresholds{}, wide, green, red};
}

TEST(StageColourTable, EveryCellAgreesWithOpenCvHsvAtItsCentre) {
  for (const ColourThresholds& t : thresholdSets()) {
    ColourTable table;
    table.build(t);
    int accepted = 0, disagree = 0;
    for (int bi = 0; bi < 32; ++bi)
      for (int gi = 0; gi < 32; ++gi)
        for (int ri = 0; ri < 32; ++ri) {
          const double b = bi * 8 + 3.5, g = gi * 8 + 3.5, r = ri * 8 + 3.5;
          const bool in = table.accepts(static_cast<std::uint8_t>(bi * 8 + 5),
                                        static_cast<std::uint8_t>(gi * 8 + 1),
                                        static_cast<std::uint8_t>(ri * 8 + 7));
          accepted += in;
          // OpenCV's float HSV rounds differently only exactly on a hue or saturation
          // boundary, which a cell centre (x.5 levels) does not hit for these thresholds.
          disagree += in != opencvSaysMarker(b, g, r, t);
        }
    EXPECT_GT(accepted, 50) << t.hue_min_deg;
    EXPECT_EQ(disagree, 0) << t.hue_min_deg << ".." << t.hue_max_deg;
  }
}

TEST(StageColourTable, KnownColours) {
  ColourTable table;
  table.build(ColourThresholds{});
  EXPECT_TRUE(table.accepts(20, 120, 245));    // lit ball (B, G, R)
  EXPECT_TRUE(table.accepts(8, 45, 110));      // shaded ball
  EXPECT_FALSE(table.accepts(25, 25, 25));     // board
  EXPECT_FALSE(table.accepts(255, 255, 255));  // white
  EXPECT_FALSE(table.accepts(25, 25, 220));    // red: hue 0
  EXPECT_FALSE(table.accepts(30, 220, 240));   // yellow: hue about 55
  EXPECT_FALSE(table.accepts(2, 12, 30));      // orange but too dark (value 0.12)
  // (R >> 3, G >> 3) projection and the smallest R.
  EXPECT_TRUE(table.acceptsRg(245, 120));
  EXPECT_FALSE(table.acceptsRg(25, 25));
  // Value 0.18 is R >= 45.9: the first cell whose centre (8 i + 3.5) is above is 48..55.
  EXPECT_EQ(table.rMin(), 48);
}

TEST(StageColourTable, InvalidThresholdsAcceptNothing) {
  ColourThresholds bad;
  bad.hue_min_deg = 50, bad.hue_max_deg = 10;
  ColourTable table;
  table.build(bad);
  EXPECT_EQ(table.rMin(), 256);
  for (int c = 0; c < 256; c += 5) EXPECT_FALSE(table.accepts(c / 3, c / 2, c));
}

// The pre-test may only reject colours the table rejects: checked on every 8-bit colour.
TEST(StageColourTable, PretestBoundsHoldForEveryAcceptedColour) {
  for (const ColourThresholds& t : thresholdSets()) {
    ColourTable table;
    table.build(t);
    const PretestBounds& k = table.bounds();
    EXPECT_GE(k.g_slope, 0);
    EXPECT_LE(k.g_slope, 256);
    int accepted = 0, rejected_by_bounds = 0;
    for (int r = 0; r < 256; ++r)
      for (int g = 0; g < 256; ++g)
        for (int b = 0; b < 256; ++b) {
          const bool in = table.accepts(static_cast<std::uint8_t>(b), static_cast<std::uint8_t>(g),
                                        static_cast<std::uint8_t>(r));
          const bool pass = pretestPasses(r, g, b, k);
          accepted += in;
          rejected_by_bounds += !pass;
          ASSERT_TRUE(!in || pass) << "r " << r << " g " << g << " b " << b;
        }
    EXPECT_GT(accepted, 1000);
    // The bounds are worth having: most colours fail them.
    EXPECT_GT(rejected_by_bounds, 256 * 256 * 256 / 2) << t.hue_min_deg;
  }
}

}  // namespace
}  // namespace pingpose::detector_detail
