// Detector stage 3 alone: the flood fill on drawn masks (counts, boxes and boundaries
// computed here from the masks) and the circle test on a disc against a rectangle.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <vector>

#include "colour_sampler.hpp"
#include "regions.hpp"
#include "synth.hpp"

namespace pingpose::detector_detail {
namespace {

constexpr int kW = 64, kH = 48;

struct Fill {
  cv::Mat img{kH, kW, CV_8UC3, cv::Scalar(test::kBoard)};
  std::vector<std::uint32_t> labels = std::vector<std::uint32_t>(kW * kH, 0);
  std::vector<std::int32_t> runs = std::vector<std::int32_t>(2 * kW * kH);
  std::vector<std::int32_t> contour = std::vector<std::int32_t>(kW * kH);
  ColourTable table;
  Fill() { table.build(ColourThresholds{}); }
  void set(int x, int y) { img.at<cv::Vec3b>(y, x) = test::kOrange; }
  bool in(int x, int y) const {
    return x >= 0 && y >= 0 && x < kW && y < kH && img.at<cv::Vec3b>(y, x) == test::kOrange;
  }
  // Fills from (x, y) with label 2 (1: tested, not marker colour).
  int fill(int x, int y, RegionInfo* info) {
    ColourSampler s;
    s.reset(test::viewOf(img, PixelFormat::kBgr));
    const FillBuffers buf{labels.data(), kW, kH, runs.data(), contour.data()};
    return floodFill(buf, s, table, 1, x, y, 2, 0, info);
  }
};

// Pixel count, box and boundary pixels (4-neighbour outside, or on the image border) of
// the 4-connected component of the mask through (sx, sy), by a plain breadth-first search.
struct Expected {
  int count = 0, x_min = kW, y_min = kH, x_max = -1, y_max = -1, boundary = 0;
};
Expected expectedComponent(const Fill& f, int sx, int sy) {
  Expected e;
  std::vector<char> seen(kW * kH, 0);
  std::vector<std::pair<int, int>> queue{{sx, sy}};
  seen[sy * kW + sx] = 1;
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const auto [x, y] = queue[q];
    ++e.count;
    e.x_min = std::min(e.x_min, x), e.x_max = std::max(e.x_max, x);
    e.y_min = std::min(e.y_min, y), e.y_max = std::max(e.y_max, y);
    bool boundary = false;
    for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
      const int nx = x + dx, ny = y + dy;
      if (!f.in(nx, ny)) {
        boundary = true;
        continue;
      }
      if (!seen[ny * kW + nx]) seen[ny * kW + nx] = 1, queue.push_back({nx, ny});
    }
    e.boundary += boundary;
  }
  return e;
}

void expectFillMatches(Fill& f, int sx, int sy, const char* what) {
  const Expected e = expectedComponent(f, sx, sy);
  RegionInfo info;
  const int end = f.fill(sx, sy, &info);
  EXPECT_EQ(info.pixel_count, e.count) << what;
  EXPECT_EQ(info.x_min, e.x_min) << what;
  EXPECT_EQ(info.x_max, e.x_max) << what;
  EXPECT_EQ(info.y_min, e.y_min) << what;
  EXPECT_EQ(info.y_max, e.y_max) << what;
  EXPECT_EQ(info.contour_pixels, e.boundary) << what;
  EXPECT_EQ(end, e.boundary) << what;
  // Every boundary pixel recorded once and inside the region.
  std::vector<char> hit(kW * kH, 0);
  for (int i = 0; i < end; ++i) {
    const std::uint32_t p = static_cast<std::uint32_t>(f.contour[i]);
    const int x = unpackX(p), y = unpackY(p);
    EXPECT_TRUE(f.in(x, y)) << what;
    EXPECT_EQ(hit[y * kW + x]++, 0) << what;
  }
  // Exactly the component carries the label.
  int labelled = 0;
  for (std::uint32_t l : f.labels) labelled += l == 2;
  EXPECT_EQ(labelled, e.count) << what;
}

TEST(StageRegions, FillOfADiscAnRingAndAShapeWithHolesMatchesTheMask) {
  {
    Fill f;  // disc of radius 9 by pixel centres
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x)
        if (std::hypot(x - 30.3, y - 20.6) <= 9.0) f.set(x, y);
    expectFillMatches(f, 30, 20, "disc");
  }
  {
    Fill f;  // a ring (the fill has to go round both sides) and a separate blob
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const double d = std::hypot(x - 24.0, y - 24.0);
        if (d >= 8 && d <= 12) f.set(x, y);
        if (x >= 50 && x <= 55 && y >= 5 && y <= 9) f.set(x, y);
      }
    expectFillMatches(f, 24, 13, "ring");
  }
  {
    Fill f;  // a comb touching the image border: many runs per row, rows merging below
    for (int y = 0; y < 20; ++y)
      for (int x = 0; x < kW; ++x)
        if (y >= 16 || x % 5 < 2) f.set(x, y);
    expectFillMatches(f, 0, 0, "comb");
  }
  {
    Fill f;  // diagonal pixels are not 4-connected
    for (int k = 0; k < 10; ++k) f.set(10 + k, 10 + k);
    RegionInfo info;
    f.fill(10, 10, &info);
    EXPECT_EQ(info.pixel_count, 1);
  }
}

// Boundary pixels (packXy) of a filled mask, through the fill itself.
std::vector<std::int32_t> contourOf(Fill& f, int sx, int sy, RegionInfo* info) {
  const int end = f.fill(sx, sy, info);
  return {f.contour.begin(), f.contour.begin() + end};
}

TEST(StageRegions, CircleTestAcceptsADiscAndRejectsARectangleAndASquare) {
  const DetectorConfig config;
  std::vector<double> acc(4 * config.rht_iterations);
  for (double r : {4.0, 7.5, 15.0}) {
    Fill f;
    const double cx = 31.4, cy = 22.7;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x)
        if (std::hypot(x - cx, y - cy) <= r) f.set(x, y);
    RegionInfo info;
    const auto pts = contourOf(f, 31, 23, &info);
    Circle c;
    double support = 0;
    EXPECT_TRUE(circleTest(pts, info, config, 99, acc.data(), &c, &support)) << r;
    // Boundary pixel centres lie about half a pixel inside the disc's edge.
    EXPECT_NEAR(c.cx, cx, 0.5) << r;
    EXPECT_NEAR(c.cy, cy, 0.5) << r;
    EXPECT_NEAR(c.r, r - 0.5, 0.6) << r;
    EXPECT_GE(support, config.min_circle_support) << r;
  }
  for (const auto& [w, h] : {std::pair{20, 14}, std::pair{14, 14}}) {
    Fill f;
    for (int y = 10; y < 10 + h; ++y)
      for (int x = 10; x < 10 + w; ++x) f.set(x, y);
    RegionInfo info;
    const auto pts = contourOf(f, 12, 12, &info);
    Circle c;
    double support = 0;
    EXPECT_FALSE(circleTest(pts, info, config, 99, acc.data(), &c, &support)) << w << "x" << h;
  }
  // Too few boundary pixels for any circle.
  Fill f;
  for (int x = 5; x < 9; ++x) f.set(x, 5);
  RegionInfo info;
  const auto pts = contourOf(f, 5, 5, &info);
  Circle c;
  double support = 1;
  EXPECT_FALSE(circleTest(pts, info, config, 99, acc.data(), &c, &support));
  EXPECT_EQ(support, 0);
}

TEST(StageRegions, CircleTestRepeatsForASeedAndDependsOnlyOnIt) {
  const DetectorConfig config;
  std::vector<double> acc(4 * config.rht_iterations);
  Fill f;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      if (std::hypot(x - 30.0, y - 20.0) <= 11.0 && (x + 2 * y) % 7 != 0) f.set(x, y);
  RegionInfo info;
  const auto pts = contourOf(f, 30, 21, &info);
  Circle a, b;
  double sa = 0, sb = 0;
  circleTest(pts, info, config, 5, acc.data(), &a, &sa);
  circleTest(pts, info, config, 5, acc.data(), &b, &sb);
  EXPECT_EQ(a.cx, b.cx);
  EXPECT_EQ(a.r, b.r);
  EXPECT_EQ(sa, sb);
}

}  // namespace
}  // namespace pingpose::detector_detail
