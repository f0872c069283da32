// Detector on frames from the project's renderer (onboard/sim/render).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "render_helpers.hpp"
#include "synth.hpp"

namespace pingpose {
namespace {

using test::vehiclePose;
using test::viewOf;

sim::RenderConfig renderConfig(PixelFormat f) {
  sim::RenderConfig c;
  c.format = f;
  return c;
}

TEST(Rendered, HoverFrameGivesFourMarkersNearTruthInEveryFormat) {
  const CameraModel cam = CameraModel::defaultVga();
  MarkerDetector d(DetectorConfig{}, cam);
  for (PixelFormat f : {PixelFormat::kBgr, PixelFormat::kRggb, PixelFormat::kBggr,
                        PixelFormat::kGrbg, PixelFormat::kGbrg}) {
    sim::Renderer renderer(cam, test::defaultPattern(), renderConfig(f));
    cv::Mat img;
    sim::RenderTruth truth;
    renderer.render(vehiclePose(1.6, 0.05, 0.8, 0.03), 11, &img, &truth);
    DetectionResult r;
    d.detect(viewOf(img, f), &r);
    ASSERT_EQ(r.num_markers, 4) << pixelFormatName(f) << ": " << r.reason;
    test::CentreErrors e;
    e.add(r, truth);
    EXPECT_LT(e.max_sub, 0.35) << pixelFormatName(f);
    EXPECT_LT(e.max_bbox, 1.5) << pixelFormatName(f);
  }
}

TEST(Rendered, BayerOrdersAgreeWithBgrOverPoses) {
  const CameraModel cam = CameraModel::defaultVga();
  MarkerDetector d(DetectorConfig{}, cam);
  sim::Renderer bgr(cam, test::defaultPattern(), renderConfig(PixelFormat::kBgr));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> dist(0.8, 3.0), lat(-0.3, 0.3), yaw(-0.2, 0.2);
  for (int k = 0; k < 4; ++k) {
    const Eigen::Isometry3d T = vehiclePose(dist(rng), lat(rng), 0.8 + 0.5 * lat(rng), yaw(rng));
    for (PixelFormat f :
         {PixelFormat::kRggb, PixelFormat::kBggr, PixelFormat::kGrbg, PixelFormat::kGbrg}) {
      sim::Renderer raw(cam, test::defaultPattern(), renderConfig(f));
      cv::Mat a, b;
      sim::RenderTruth ta, tb;
      bgr.render(T, 5 + k, &a, &ta);
      raw.render(T, 5 + k, &b, &tb);
      if (!std::all_of(ta.marker_visible.begin(), ta.marker_visible.end(),
                       [](bool v) { return v; }))
        continue;
      DetectionResult ra, rb;
      d.detect(viewOf(a, PixelFormat::kBgr), &ra);
      d.detect(viewOf(b, f), &rb);
      ASSERT_EQ(ra.num_markers, 4);
      ASSERT_EQ(rb.num_markers, 4) << pixelFormatName(f) << " pose " << k;
      // Balls of nearly equal size may swap places in the size order: match by position.
      for (int i = 0; i < 4; ++i) {
        double best = 1e9;
        for (int j = 0; j < 4; ++j)
          best = std::min(best, (ra.markers[i].centre_px - rb.markers[j].centre_px).norm());
        EXPECT_LT(best, 0.4) << pixelFormatName(f) << " pose " << k << " marker " << i;
      }
    }
  }
}

TEST(Rendered, SphereCorrectionHelpsOffAxis) {
  // Close to the pattern and turned away, so the balls sit far from the principal point.
  const CameraModel cam = CameraModel::defaultVga();
  MarkerDetector d(DetectorConfig{}, cam);
  sim::RenderConfig rc = renderConfig(PixelFormat::kRggb);
  sim::Renderer renderer(cam, test::defaultPattern(), rc);
  test::CentreErrors e;
  int frame = 0;
  for (double yaw : {-0.03, 0.03})
    for (double dz : {-0.03, 0.03}) {
      cv::Mat img;
      sim::RenderTruth truth;
      renderer.render(vehiclePose(0.95, 0.0, 0.8 + dz, yaw), ++frame, &img, &truth);
      if (!std::all_of(truth.marker_visible.begin(), truth.marker_visible.end(),
                       [](bool v) { return v; }))
        continue;
      DetectionResult r;
      d.detect(viewOf(img, rc.format), &r);
      e.add(r, truth);
    }
  ASSERT_GE(e.frames_ok, 2);
  std::printf("off-axis at 0.95 m: fit %.3f px, corrected %.3f px, bbox %.3f px\n", e.meanFit(),
              e.meanSub(), e.meanBbox());
  EXPECT_LT(e.meanSub(), e.meanFit());
}

TEST(Rendered, SubpixelBeatsBoundingBoxOverManyPoses) {
  const CameraModel cam = CameraModel::defaultVga();
  MarkerDetector d(DetectorConfig{}, cam);
  sim::RenderConfig rc = renderConfig(PixelFormat::kRggb);
  sim::Renderer renderer(cam, test::defaultPattern(), rc);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> dist(0.6, 3.5), u(-1, 1);
  test::CentreErrors e;
  for (int k = 0; k < 40; ++k) {
    const double x = dist(rng);
    cv::Mat img;
    sim::RenderTruth truth;
    renderer.render(vehiclePose(x, 0.15 * x * u(rng), 0.8 + 0.1 * x * u(rng), 0.15 * u(rng),
                                0.05 * u(rng), 0.05 * u(rng)),
                    100 + k, &img, &truth);
    bool all_visible = true;
    for (bool v : truth.marker_visible) all_visible = all_visible && v;
    if (!all_visible) continue;
    DetectionResult r;
    d.detect(viewOf(img, rc.format), &r);
    if (r.num_markers != 4) {
      std::printf("frame %d at %.2f m: %d markers (%s)\n", k, x, r.num_markers, r.reason);
      for (const RegionInfo& ri : d.lastRegions())
        std::printf("  region %d px bbox %d..%d x %d..%d verdict %d support %.2f\n", ri.pixel_count,
                    ri.x_min, ri.x_max, ri.y_min, ri.y_max, static_cast<int>(ri.verdict),
                    ri.circle_support);
      if (std::getenv("PINGPOSE_DUMP")) cv::imwrite("/tmp/det_fail.png", img);
      for (int m = 0; m < 4; ++m)
        std::printf("  truth %.1f %.1f r %.1f\n", truth.marker_px[m].x(), truth.marker_px[m].y(),
                    truth.marker_radius_px[m]);
    }
    e.add(r, truth);
  }
  std::printf(
      "%d/%d frames with 4 markers; centre error bbox mean %.3f max %.3f, subpixel mean "
      "%.3f max %.3f px\n",
      e.frames_ok, e.frames, e.meanBbox(), e.max_bbox, e.meanSub(), e.max_sub);
  // A ball now and then fails the circle test against background clutter; the estimator
  // copes with a missing marker, so demand most frames, not all.
  EXPECT_GE(e.frames_ok, e.frames * 9 / 10);
  EXPECT_LT(e.meanSub(), 0.5 * e.meanBbox());
  EXPECT_LT(e.max_sub, e.max_bbox);
}

}  // namespace
}  // namespace pingpose
