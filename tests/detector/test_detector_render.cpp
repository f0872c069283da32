// Detector on frames from the project's renderer (onboard/sim/render).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "render_helpers.hpp"
#include "scan.hpp"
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

// Moving hover frames as the closed-loop simulator renders them (onboard/agent sim_world):
// shutter open and close 4 ms apart, three motion-blur samples, tilt up to 10 degrees.
// Every frame whose balls lie wholly inside the image must give exactly the four balls.
// (Before the RHT circle was refined by least squares, about 0.7 % of these frames lost a
// ball to a support of 0.6 against the 0.7 threshold.)
TEST(Rendered, MovingHoverFramesAlwaysGiveFourMarkers) {
  const CameraModel cam = CameraModel::defaultVga();
  MarkerDetector d(DetectorConfig{}, cam);
  sim::RenderConfig rc = renderConfig(PixelFormat::kRggb);
  rc.motion_blur_samples = 3;
  sim::Renderer renderer(cam, test::defaultPattern(), rc);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  cv::Mat img;
  int frames = 0;
  double max_err = 0;
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector3d p(1.6 + 0.15 * u(rng), 0.15 * u(rng), 0.8 + 0.1 * u(rng));
    const double yaw = kPi + 0.1 * u(rng), roll = 0.17 * u(rng), pitch = 0.17 * u(rng);
    const Eigen::Vector3d v(0.5 * u(rng), 0.5 * u(rng), 0.3 * u(rng));  // m/s
    const Eigen::Vector3d w(1.0 * u(rng), 1.0 * u(rng), 0.5 * u(rng));  // rad/s
    const double dt = 0.004;
    const Eigen::Isometry3d T_open = makeT_world_body(p, roll, pitch, yaw);
    const Eigen::Isometry3d T_close =
        makeT_world_body(p + v * dt, roll + w.x() * dt, pitch + w.y() * dt, yaw + w.z() * dt);
    sim::RenderTruth truth;
    renderer.render(sim::cameraFromVehicle(T_open), sim::cameraFromVehicle(T_close), 7000 + k, &img,
                    &truth);
    bool inside = true;
    for (int m = 0; m < 4; ++m) {
      const double margin = truth.marker_radius_px[m] + 1.5;
      const Eigen::Vector2d& c = truth.marker_px[m];
      inside = inside && truth.marker_visible[m] && c.x() > margin && c.y() > margin &&
               c.x() < cam.width_px - 1 - margin && c.y() < cam.height_px - 1 - margin;
    }
    if (!inside) continue;
    ++frames;
    DetectionResult r;
    d.detect(viewOf(img, rc.format), &r);
    ASSERT_EQ(r.num_markers, 4) << "frame " << k << ": " << r.reason;
    EXPECT_EQ(r.num_candidates, 4) << "frame " << k;
    test::CentreErrors e;
    e.add(r, truth);
    max_err = std::max(max_err, e.max_sub);
  }
  std::printf("moving hover: %d frames with four markers, max centre error %.3f px\n", frames,
              max_err);
  EXPECT_GE(frames, 250);
  EXPECT_LT(max_err, 0.6);
}

// A loose ball between the camera and the pattern images larger than the pattern's balls:
// it takes first place, so markers[] is not the pattern, but the candidates hold all five.
TEST(Rendered, FifthBallIsAmongTheCandidates) {
  const CameraModel cam = CameraModel::defaultVga();
  MarkerDetector d(DetectorConfig{}, cam);
  sim::RenderConfig rc = renderConfig(PixelFormat::kRggb);
  sim::Distractor loose;
  loose.centre_pattern_m = Eigen::Vector3d(-0.1, 0.0, 0.5);  // 0.5 m in front of the board
  rc.distractors.push_back(loose);
  sim::Renderer renderer(cam, test::defaultPattern(), rc);
  int frame = 0;
  for (double dy : {-0.1, 0.0, 0.1}) {
    cv::Mat img;
    sim::RenderTruth truth;
    renderer.render(vehiclePose(1.6, dy, 0.8), ++frame, &img, &truth);
    Eigen::Vector2d loose_px;
    ASSERT_TRUE(cam.project(truth.T_camera_pattern * loose.centre_pattern_m, &loose_px));
    DetectionResult r;
    d.detect(viewOf(img, rc.format), &r);
    ASSERT_EQ(r.num_candidates, 5) << "dy " << dy;
    EXPECT_EQ(r.circular_regions, 5);
    ASSERT_EQ(r.num_markers, 4);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(r.markers[i].centre_px, r.candidates[i].centre_px);
    for (int i = 0; i + 1 < r.num_candidates; ++i)
      EXPECT_GE(r.candidates[i].pixel_count, r.candidates[i + 1].pixel_count);
    // The loose ball is the largest; each pattern ball is found once, near its truth.
    EXPECT_LT((r.candidates[0].centre_px - loose_px).norm(), 1.0) << "dy " << dy;
    for (int m = 0; m < 4; ++m) {
      int hits = 0;
      for (int i = 1; i < r.num_candidates; ++i)
        hits += (r.candidates[i].centre_px - truth.marker_px[m]).norm() < 0.5;
      EXPECT_EQ(hits, 1) << "dy " << dy << " marker " << m;
    }
  }
}

// Flat orange squares and rectangles on the back wall are not round: never candidates.
// (From 18 px up; a 6-12 px square with soft, texture-filtered corners can pass as a disc,
// which the detector before this test accepted too.)
TEST(Rendered, OrangeRectanglesOnTheWallAreNoCandidates) {
  const CameraModel cam = CameraModel::defaultVga();
  MarkerDetector d(DetectorConfig{}, cam);
  sim::RenderConfig rc = renderConfig(PixelFormat::kRggb);
  const double sizes[][2] = {{0.08, 0.08}, {0.12, 0.12}, {0.07, 0.09}, {0.10, 0.07},
                             {0.09, 0.09}, {0.15, 0.10}, {0.08, 0.11}};
  for (int i = 0; i < 7; ++i) {
    sim::ClutterPatch patch;
    // Spread around the pattern as seen from the hover, clear of the board.
    patch.centre_wall_m =
        Eigen::Vector2d(-0.45 + 0.15 * (i % 4), (i < 4 ? -0.7 : 0.75) + 0.12 * (i % 2));
    patch.size_m = Eigen::Vector2d(sizes[i][0], sizes[i][1]);
    rc.clutter_patches.push_back(patch);
  }
  rc.background = true;
  sim::Renderer renderer(cam, test::defaultPattern(), rc);
  int frame = 0;
  for (double dy : {-0.15, 0.0, 0.15})
    for (double dz : {-0.1, 0.1}) {
      cv::Mat img;
      sim::RenderTruth truth;
      renderer.render(vehiclePose(1.6, dy, 0.8 + dz), ++frame, &img, &truth);
      DetectionResult r;
      d.detect(viewOf(img, rc.format), &r);
      int rejected = 0;
      for (const RegionInfo& ri : d.lastRegions())
        rejected += ri.verdict != RegionVerdict::kCircle && ri.pixel_count > 40;
      EXPECT_GE(rejected, 3) << "the patches must be in view";
      EXPECT_EQ(r.num_candidates, 4) << "dy " << dy << " dz " << dz;
      for (int i = 0; i < r.num_candidates; ++i) {
        double best = 1e9;
        for (int m = 0; m < 4; ++m)
          best = std::min(best, (r.candidates[i].centre_px - truth.marker_px[m]).norm());
        EXPECT_LT(best, 0.5);
      }
    }
}

}  // namespace
}  // namespace pingpose

namespace pingpose {
namespace {

// The vector scan only skips grid points that cannot pass the colour table: on frames with
// the pattern, on pure noise (many points near the thresholds) and with other colour
// thresholds, every region and marker is the same as with the per-point scan.
void expectSameDetections(const DetectorConfig& base, const CameraModel& cam, const cv::Mat& img,
                          PixelFormat f, const std::string& what) {
  DetectorConfig scalar = base, vector = base;
  scalar.vector_scan = false;
  vector.vector_scan = true;
  MarkerDetector ds(scalar, cam), dv(vector, cam);
  DetectionResult rs, rv;
  ds.detect(viewOf(img, f), &rs);
  dv.detect(viewOf(img, f), &rv);
  ASSERT_EQ(rs.regions, rv.regions) << what;
  ASSERT_EQ(rs.num_markers, rv.num_markers) << what;
  ASSERT_EQ(rs.circular_regions, rv.circular_regions) << what;
  const auto a = ds.lastRegions(), b = dv.lastRegions();
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].pixel_count, b[i].pixel_count) << what << " region " << i;
    EXPECT_EQ(a[i].x_min, b[i].x_min) << what << " region " << i;
    EXPECT_EQ(a[i].y_min, b[i].y_min) << what << " region " << i;
  }
  for (int i = 0; i < rs.num_markers; ++i)
    EXPECT_EQ(rs.markers[i].centre_px, rv.markers[i].centre_px) << what << " marker " << i;
}

TEST(Rendered, VectorScanFindsExactlyWhatThePerPointScanFinds) {
  if (!detector_detail::pretestSimdAvailable())
    GTEST_SKIP() << "only a scalar Highway target here (" << detector_detail::pretestSimdTarget()
                 << "): both scans are the per-point scan";
  const CameraModel cam = CameraModel::defaultVga();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (PixelFormat f :
       {PixelFormat::kRggb, PixelFormat::kBggr, PixelFormat::kGrbg, PixelFormat::kGbrg}) {
    sim::Renderer renderer(cam, test::defaultPattern(), renderConfig(f));
    for (int k = 0; k < 6; ++k) {
      cv::Mat img;
      sim::RenderTruth truth;
      renderer.render(
          vehiclePose(1.0 + 1.2 * (u(rng) + 1), 0.4 * u(rng), 0.8 + 0.4 * u(rng), 0.2 * u(rng)),
          100 + k, &img, &truth);
      expectSameDetections(DetectorConfig{}, cam, img, f,
                           std::string(pixelFormatName(f)) + " frame " + std::to_string(k));
    }
  }
  // Uniform noise: every colour, so grid points sit on both sides of every bound.
  cv::Mat noise(cam.height_px, cam.width_px, CV_8UC1);
  cv::randu(noise, 0, 256);
  DetectorConfig wide;
  wide.max_regions = 100000;
  expectSameDetections(wide, cam, noise, PixelFormat::kRggb, "noise");
  wide.colour.hue_min_deg = -30;
  wide.colour.hue_max_deg = 90;
  wide.colour.min_saturation = 0.2;
  wide.colour.min_value = 0.05;
  expectSameDetections(wide, cam, noise, PixelFormat::kGbrg, "noise, wide thresholds");
  // Other widths put the row's last vector block (which overlaps the one before) elsewhere.
  for (const auto& [w, h] : {std::pair{1280, 720}, std::pair{1001, 601}, std::pair{70, 50},
                             std::pair{127, 33}, std::pair{9, 9}}) {
    const CameraModel c = CameraModel::withOpeningAngle(w, h, degToRad(48.0));
    cv::Mat n(h, w, CV_8UC1);
    cv::randu(n, 0, 256);
    for (PixelFormat f : {PixelFormat::kRggb, PixelFormat::kBggr})
      expectSameDetections(wide, c, n, f, "noise " + std::to_string(w) + "x" + std::to_string(h));
  }
}

}  // namespace
}  // namespace pingpose
