// Detector stage 2 alone: the scan's pre-test on rows of known colours, the Highway form
// against the scalar reference on random and adversarial rows, and the whole scan with and
// without it.
#include <gtest/gtest.h>

#include <hwy/targets.h>

#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <vector>

#include "pingpose/detector/detector.hpp"
#include "scan.hpp"
#include "synth.hpp"

namespace pingpose::detector_detail {
namespace {

// Three rows in which the red site at x has exactly the colour (r, g, b): its left and
// right neighbours and the pixels above and below are g, the diagonal ones b.
struct Rows {
  std::vector<std::uint8_t> row, up, dn;
  explicit Rows(int w) : row(w, 0), up(w, 0), dn(w, 0) {}
  RowTriple view() const { return {row.data(), up.data(), dn.data()}; }
  void site(int x, int r, int g, int b) {
    row[x] = static_cast<std::uint8_t>(r);
    row[x - 1] = row[x + 1] = up[x] = dn[x] = static_cast<std::uint8_t>(g);
    up[x - 1] = up[x + 1] = dn[x - 1] = dn[x + 1] = static_cast<std::uint8_t>(b);
  }
};

PretestBounds defaultBounds() {
  ColourTable t;
  t.build(ColourThresholds{});
  return t.bounds();
}

TEST(StageScan, PretestOfKnownColoursFollowsTheBounds) {
  const PretestBounds k{100, 128, 20, 64, 10, 5};  // R >= 100, G <= R/2 + 20, B <= R/4 + 10
  struct Case {
    int r, g, b;
    bool pass;
  };
  // Each bound just met and just missed (sites 4 px apart share no neighbour).
  const Case cases[] = {
      {100, 70, 35, true},   {99, 70, 35, false},   {200, 120, 60, true}, {200, 121, 60, false},
      {200, 120, 61, false}, {200, 50, 55, true},   {200, 50, 56, false}, {255, 147, 73, true},
      {255, 148, 73, false}, {255, 147, 74, false}, {0, 0, 0, false},     {120, 0, 5, true},
  };
  const int n = static_cast<int>(std::size(cases));
  Rows rows(4 * n + 4);
  for (int i = 0; i < n; ++i) rows.site(1 + 4 * i, cases[i].r, cases[i].g, cases[i].b);
  std::vector<std::uint8_t> flags(n, 7);
  pretestRow(rows.view(), 1, n, k, flags.data());
  for (int i = 0; i < n; ++i)
    EXPECT_EQ(flags[i], cases[i].pass ? 1 : 0)
        << "r " << cases[i].r << " g " << cases[i].g << " b " << cases[i].b;
  // The same sites through the exact test of the default table: the lit ball passes both.
  Rows ball(8);
  ball.site(3, 245, 120, 20);
  ColourTable table;
  table.build(ColourThresholds{});
  EXPECT_TRUE(redSiteIsMarker(table, ball.view(), 3));
  std::uint8_t f = 0;
  pretestRow(ball.view(), 3, 1, table.bounds(), &f);
  EXPECT_EQ(f, 1);
}

// Flags of pretestRowSimd and pretestRow, and the bytes after the last flag untouched.
void expectSameFlags(const RowTriple& t, int x0, int n, const PretestBounds& k,
                     const std::string& what) {
  std::vector<std::uint8_t> scalar(n + 64, 0xAB), simd(n + 64, 0xAB);
  pretestRow(t, x0, n, k, scalar.data());
  pretestRowSimd(t, x0, n, k, simd.data());
  for (int i = 0; i < n; ++i) ASSERT_EQ(simd[i], scalar[i]) << what << " site " << i << " of " << n;
  for (int i = n; i < n + 64; ++i) ASSERT_EQ(simd[i], 0xAB) << what << " wrote past the end";
}

void compareOnRandomAndAdversarialRows() {
  std::mt19937 rng(13);
  std::uniform_int_distribution<int> byte(0, 255), small(0, 40), offset(-241, 255);
  ColourTable wide_table;
  ColourThresholds wide;
  wide.hue_min_deg = -30, wide.hue_max_deg = 90, wide.min_saturation = 0.2, wide.min_value = 0.05;
  wide_table.build(wide);
  std::vector<PretestBounds> bounds = {
      defaultBounds(), wide_table.bounds(), PretestBounds{0, 0, -241, 0, -241, -241},
      PretestBounds{256, 256, 255, 256, 255, 255}, PretestBounds{0, 256, 255, 256, 255, 255}};
  for (int i = 0; i < 20; ++i)  // random bounds over their whole domain
    bounds.push_back({byte(rng), 4 * (byte(rng) % 65), offset(rng), 4 * (byte(rng) % 65),
                      offset(rng), offset(rng)});
  const int max_sites = 300;
  for (int n = 0; n <= max_sites; n += (n < 70 ? 1 : 37)) {
    for (int x0 : {1, 2, 5}) {
      // The SIMD form reads columns x0 - 1 .. x0 + 4 n - 2: rows exactly that long, so a
      // read past them is caught by the sanitizer build.
      const int w = x0 + 4 * n - 1;
      for (int pattern = 0; pattern < 4; ++pattern) {
        Rows rows(std::max(w, 1));
        for (int x = 0; x < w; ++x)
          for (auto* r : {&rows.row, &rows.up, &rows.dn}) {
            int v = byte(rng);
            if (pattern == 1) v = 255;                         // saturated
            if (pattern == 2) v = (x & 1) ? 255 : small(rng);  // high R, low G/B: near bounds
            (*r)[x] = static_cast<std::uint8_t>(v);
          }
        if (pattern == 3)  // sites of exact colours on and next to the default bounds
          for (int s = 0; s < n; ++s) {
            const PretestBounds& k = bounds[0];
            const int r = std::max(k.r_min - 1 + s % 3, 0);
            const int g = std::clamp(((r * k.g_slope) >> 8) + k.g_offset - 1 + s % 3, 0, 255);
            const int b = std::clamp(g + k.bg_offset - 1 + (s / 3) % 3, 0, 255);
            rows.site(x0 + 4 * s, std::min(r, 255), g, b);
          }
        for (std::size_t bi = 0; bi < bounds.size(); ++bi)
          expectSameFlags(rows.view(), x0, n, bounds[bi],
                          "n " + std::to_string(n) + " x0 " + std::to_string(x0) + " pattern " +
                              std::to_string(pattern) + " bounds " + std::to_string(bi));
      }
    }
  }
}

// Every SIMD target compiled and supported by this CPU (SSSE3, SSE4, AVX2, AVX-512 on
// x86-64; NEON, SVE on aarch64) against the scalar pre-test.
TEST(StageScan, SimdPretestGivesTheScalarFlags) {
  if (!pretestSimdAvailable())
    GTEST_SKIP() << "only a scalar Highway target here (" << pretestSimdTarget()
                 << "): pretestRowSimd is the scalar pre-test, nothing to compare";
  int targets = 0;
  for (const std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
    if (target == HWY_SCALAR || target == HWY_EMU128) continue;
    hwy::SetSupportedTargetsForTest(target);
    SCOPED_TRACE(hwy::TargetName(target));
    compareOnRandomAndAdversarialRows();
    ++targets;
    if (HasFatalFailure()) break;
  }
  hwy::SetSupportedTargetsForTest(0);
  EXPECT_GE(targets, 1);
}

// The whole detector with and without the SIMD pre-test: the same regions, in the same
// order, and the same markers, on noise images of many sizes in all four Bayer orders.
TEST(StageScan, DetectorFindsTheSameWithAndWithoutTheSimdPretest) {
  if (!pretestSimdAvailable())
    GTEST_SKIP() << "only a scalar Highway target here (" << pretestSimdTarget()
                 << "): both scans are the per-point scan";
  std::mt19937 rng(21);
  DetectorConfig wide;
  wide.max_regions = 100000;
  wide.colour.hue_min_deg = -30, wide.colour.hue_max_deg = 90;
  wide.colour.min_saturation = 0.2, wide.colour.min_value = 0.05;
  int images = 0;
  for (int w : {4, 5, 6, 7, 8, 9, 11, 13, 17, 31, 33, 63, 64, 65, 66, 67, 129, 250, 641}) {
    const int h = 4 + w % 13;
    const CameraModel cam = CameraModel::withOpeningAngle(w, h, 0.8);
    cv::Mat img(h, w, CV_8UC1);
    cv::randu(img, 0, 256);
    // Orange blocks of raw values, so regions reach the borders too.
    for (int k = 0; k < 3; ++k) {
      const int bx = static_cast<int>(rng() % static_cast<unsigned>(w));
      const int by = static_cast<int>(rng() % static_cast<unsigned>(h));
      for (int y = by; y < std::min(h, by + 5); ++y)
        for (int x = bx; x < std::min(w, bx + 6); ++x)
          img.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>((x + y) & 1 ? 120 : 240);
    }
    for (PixelFormat f :
         {PixelFormat::kRggb, PixelFormat::kBggr, PixelFormat::kGrbg, PixelFormat::kGbrg}) {
      for (const DetectorConfig& base : {DetectorConfig{}, wide}) {
        DetectorConfig scalar = base, vector = base;
        scalar.vector_scan = false;
        vector.vector_scan = true;
        MarkerDetector ds(scalar, cam), dv(vector, cam);
        DetectionResult rs, rv;
        ds.detect(test::viewOf(img, f), &rs);
        dv.detect(test::viewOf(img, f), &rv);
        const std::string what =
            std::to_string(w) + "x" + std::to_string(h) + " " + std::string(pixelFormatName(f));
        ASSERT_EQ(rs.regions, rv.regions) << what;
        ASSERT_EQ(rs.circular_regions, rv.circular_regions) << what;
        const auto a = ds.lastRegions(), b = dv.lastRegions();
        for (std::size_t i = 0; i < a.size(); ++i) {
          ASSERT_EQ(a[i].pixel_count, b[i].pixel_count) << what << " region " << i;
          ASSERT_EQ(a[i].x_min, b[i].x_min) << what << " region " << i;
          ASSERT_EQ(a[i].y_min, b[i].y_min) << what << " region " << i;
          ASSERT_EQ(a[i].contour_pixels, b[i].contour_pixels) << what << " region " << i;
        }
        for (int i = 0; i < rs.num_candidates; ++i)
          ASSERT_EQ(rs.candidates[i].centre_px, rv.candidates[i].centre_px) << what;
        ++images;
      }
    }
  }
  EXPECT_EQ(images, 19 * 4 * 2);
}

}  // namespace
}  // namespace pingpose::detector_detail
