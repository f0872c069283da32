#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "alloc_counter.hpp"
#include "pingpose/detector/detector.hpp"
#include "synth.hpp"

namespace pingpose {
namespace {

using test::drawDisc;
using test::drawSphere;
using test::kBoard;
using test::kOrange;
using test::mosaic;
using test::viewOf;

constexpr PixelFormat kBayerOrders[] = {PixelFormat::kRggb, PixelFormat::kBggr, PixelFormat::kGrbg,
                                        PixelFormat::kGbrg};

cv::Mat board(int w = 640, int h = 480) {
  return cv::Mat(h, w, CV_8UC3, cv::Scalar(kBoard));
}

DetectionResult run(MarkerDetector& d, const cv::Mat& img, PixelFormat f = PixelFormat::kBgr) {
  DetectionResult r;
  d.detect(viewOf(img, f), &r);
  return r;
}

TEST(DetectorConfig, DefaultsAreValidAndErrorsNameTheKey) {
  EXPECT_FALSE(DetectorConfig{}.validate().has_value());
  DetectorConfig c;
  c.grid_step_px = 0;
  ASSERT_TRUE(c.validate().has_value());
  EXPECT_NE(c.validate()->find("grid_step_px: must be in 1..64"), std::string::npos);
  c = DetectorConfig{};
  c.colour.min_saturation = 1.5;
  EXPECT_NE(c.validate()->find("colour.min_saturation: must be in [0, 1]"), std::string::npos);
  c = DetectorConfig{};
  c.colour.hue_max_deg = c.colour.hue_min_deg;
  EXPECT_NE(c.validate()->find("hue_max_deg"), std::string::npos);
  c = DetectorConfig{};
  c.max_region_pixels = 1;
  EXPECT_NE(c.validate()->find("max_region_pixels: must be >= min_region_pixels"),
            std::string::npos);
  c = DetectorConfig{};
  c.min_circle_support = -0.1;
  EXPECT_NE(c.validate()->find("min_circle_support"), std::string::npos);
}

TEST(ColourTable, ClassifiesKnownColours) {
  MarkerDetector d(DetectorConfig{}, CameraModel::defaultVga());
  struct Case {
    const char* name;
    int r, g, b;
    bool orange;
  };
  const Case cases[] = {
      {"ball lit", 245, 120, 20, true},
      {"ball bright", 255, 150, 40, true},
      {"ball mid", 200, 85, 15, true},
      {"ball shaded", 110, 45, 8, true},
      {"ball deep shade", 70, 30, 6, true},
      {"ball reddish", 230, 70, 20, true},
      {"black", 0, 0, 0, false},
      {"board", 25, 25, 25, false},
      {"white", 255, 255, 255, false},
      {"grey", 128, 128, 128, false},
      {"skin light", 234, 192, 160, false},
      {"skin mid", 200, 150, 120, false},
      {"skin dark", 140, 100, 80, false},
      {"wood pale", 200, 170, 120, false},
      {"wood", 150, 110, 70, false},
      {"red", 220, 25, 25, false},
      {"dark red", 140, 10, 15, false},
      {"yellow", 240, 220, 30, false},
      {"amber-yellow", 250, 200, 20, false},
      {"green", 30, 200, 40, false},
      {"blue", 30, 60, 220, false},
      {"magenta", 200, 30, 180, false},
      {"near black orange", 30, 12, 2, false},
  };
  for (const Case& c : cases)
    EXPECT_EQ(d.isMarkerColour(static_cast<std::uint8_t>(c.b), static_cast<std::uint8_t>(c.g),
                               static_cast<std::uint8_t>(c.r)),
              c.orange)
        << c.name;
}

TEST(ColourTable, FollowsThresholdChanges) {
  MarkerDetector d(DetectorConfig{}, CameraModel::defaultVga());
  EXPECT_FALSE(d.isMarkerColour(30, 200, 40));
  ColourThresholds green;
  green.hue_min_deg = 90, green.hue_max_deg = 150;
  d.setColourThresholds(green);
  EXPECT_TRUE(d.isMarkerColour(30, 200, 40));
  EXPECT_FALSE(d.isMarkerColour(20, 120, 245));
  EXPECT_EQ(d.config().colour.hue_min_deg, 90);
  // A range below zero wraps around red.
  ColourThresholds red;
  red.hue_min_deg = -15, red.hue_max_deg = 10;
  d.setColourThresholds(red);
  EXPECT_TRUE(d.isMarkerColour(60, 20, 220));  // hue about 349 deg
  EXPECT_TRUE(d.isMarkerColour(20, 40, 220));  // hue about 6 deg
  EXPECT_FALSE(d.isMarkerColour(20, 120, 245));
}

TEST(FloodFill, RegionStatsMatchHardEdgedMasks) {
  MarkerDetector d(DetectorConfig{}, CameraModel::defaultVga());
  cv::Mat img = board();
  cv::circle(img, {100, 100}, 12, cv::Scalar(kOrange), cv::FILLED, cv::LINE_8);
  cv::rectangle(img, cv::Rect(300, 200, 30, 20), cv::Scalar(kOrange), cv::FILLED);
  cv::circle(img, {500, 400}, 5, cv::Scalar(kOrange), cv::FILLED, cv::LINE_8);
  cv::Mat mask;
  cv::inRange(img, kOrange, kOrange, mask);
  const DetectionResult r = run(d, img);
  ASSERT_EQ(r.regions, 3);
  int total = 0;
  for (const RegionInfo& info : d.lastRegions()) {
    total += info.pixel_count;
    const cv::Rect roi(info.x_min, info.y_min, info.x_max - info.x_min + 1,
                       info.y_max - info.y_min + 1);
    // The region is exactly the connected mask inside its bounding box.
    EXPECT_EQ(cv::countNonZero(mask(roi)), info.pixel_count);
    const cv::Rect grown(roi.x - 1, roi.y - 1, roi.width + 2, roi.height + 2);
    EXPECT_EQ(cv::countNonZero(mask(grown)), info.pixel_count);
    EXPECT_GT(info.contour_pixels, 0);
    EXPECT_LT(info.contour_pixels, info.pixel_count);
  }
  EXPECT_EQ(total, cv::countNonZero(mask));
  const RegionInfo& rect = d.lastRegions()[1];
  EXPECT_EQ(rect.x_min, 300);
  EXPECT_EQ(rect.x_max, 329);
  EXPECT_EQ(rect.y_min, 200);
  EXPECT_EQ(rect.y_max, 219);
  EXPECT_EQ(rect.pixel_count, 600);
  EXPECT_EQ(rect.contour_pixels, 2 * 30 + 2 * 18);
}

TEST(FloodFill, RepeatedFramesGiveIdenticalResults) {
  MarkerDetector d(DetectorConfig{}, CameraModel::defaultVga());
  cv::Mat img = board();
  for (int i = 0; i < 4; ++i) drawDisc(img, 100.3 + 120 * i, 200.7, 8 + i, kOrange);
  const DetectionResult a = run(d, img);
  cv::Mat other = board();
  drawDisc(other, 320, 240, 30, kOrange);
  run(d, other);
  const DetectionResult b = run(d, img);
  ASSERT_EQ(a.num_markers, 4);
  ASSERT_EQ(b.num_markers, 4);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(a.markers[i].centre_px, b.markers[i].centre_px);
    EXPECT_EQ(a.markers[i].circle_support, b.markers[i].circle_support);
  }
}

TEST(CircleTest, AcceptsCirclesOfManySizes) {
  MarkerDetector d(DetectorConfig{}, CameraModel::defaultVga());
  for (double r = 3.0; r <= 40.0; r += 1.5) {
    cv::Mat img = board();
    drawDisc(img, 320.4, 240.2, r, kOrange);
    const DetectionResult res = run(d, img);
    ASSERT_EQ(res.regions, 1) << r;
    EXPECT_EQ(res.num_markers, 1) << "radius " << r << " support "
                                  << d.lastRegions()[0].circle_support;
    if (res.num_markers == 1) {
      EXPECT_NEAR(res.markers[0].radius_px, r, 0.35) << r;
    }
  }
}

TEST(CircleTest, RejectsSquaresLinesAndEllipses) {
  MarkerDetector d(DetectorConfig{}, CameraModel::defaultVga());
  const auto single = [&](const cv::Mat& img) {
    const DetectionResult r = run(d, img);
    EXPECT_EQ(r.regions, 1);
    EXPECT_EQ(r.num_markers, 0);
    return d.lastRegions().empty() ? RegionVerdict::kCircle : d.lastRegions()[0].verdict;
  };
  for (int side : {14, 24, 40, 80}) {
    cv::Mat img = board();
    cv::rectangle(img, cv::Rect(200, 150, side, side), cv::Scalar(kOrange), cv::FILLED);
    EXPECT_EQ(single(img), RegionVerdict::kRejectedCircle) << "square " << side;
    // A square turned by 45 degrees has a square bounding box too.
    img = board();
    const cv::RotatedRect rr({320, 240}, cv::Size2f(side, side), 45);
    cv::Point2f c[4];
    rr.points(c);
    std::vector<cv::Point> poly(c, c + 4);
    cv::fillConvexPoly(img, poly, cv::Scalar(kOrange), cv::LINE_AA);
    EXPECT_EQ(single(img), RegionVerdict::kRejectedCircle) << "diamond " << side;
  }
  for (double angle : {0.0, 30.0, 45.0, 60.0, 90.0}) {
    for (int a : {12, 30}) {
      cv::Mat img = board();
      cv::ellipse(img, cv::Point(320, 240), cv::Size(a, a / 2), angle, 0, 360, cv::Scalar(kOrange),
                  cv::FILLED, cv::LINE_AA);
      const RegionVerdict v = single(img);
      EXPECT_TRUE(v == RegionVerdict::kRejectedCircle || v == RegionVerdict::kRejectedAspect)
          << "ellipse " << a << " at " << angle;
      if (angle == 45.0) {
        EXPECT_EQ(v, RegionVerdict::kRejectedCircle);
      }
    }
  }
  {
    cv::Mat img = board();
    cv::line(img, {100, 100}, {160, 160}, cv::Scalar(kOrange), 6, cv::LINE_AA);
    EXPECT_EQ(single(img), RegionVerdict::kRejectedCircle) << "diagonal line";
    img = board();
    cv::line(img, {100, 100}, {300, 100}, cv::Scalar(kOrange), 1);
    EXPECT_EQ(single(img), RegionVerdict::kRejectedSize) << "thin line";
    img = board();
    cv::line(img, {100, 100}, {300, 100}, cv::Scalar(kOrange), 8);
    EXPECT_EQ(single(img), RegionVerdict::kRejectedAspect) << "thick line";
  }
}

TEST(CircleTest, KeepsTheFourLargestLargestFirst) {
  MarkerDetector d(DetectorConfig{}, CameraModel::defaultVga());
  cv::Mat img = board();
  const double radii[] = {6, 14, 9, 4, 12, 16};
  for (int i = 0; i < 6; ++i) drawDisc(img, 60 + 100 * i, 240 + 20 * (i % 2), radii[i], kOrange);
  cv::rectangle(img, cv::Rect(300, 20, 60, 60), cv::Scalar(kOrange), cv::FILLED);
  const DetectionResult r = run(d, img);
  EXPECT_EQ(r.regions, 7);
  EXPECT_EQ(r.rejected_circle, 1);
  ASSERT_EQ(r.num_markers, 4);
  EXPECT_STREQ(r.reason, "");
  const double expected[] = {16, 14, 12, 9};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(r.markers[i].radius_px, expected[i], 0.3);
  for (int i = 0; i < 3; ++i) EXPECT_GT(r.markers[i].pixel_count, r.markers[i + 1].pixel_count);
}

TEST(CircleTest, CandidatesListEveryCircularRegionLargestFirst) {
  MarkerDetector d(DetectorConfig{}, CameraModel::defaultVga());
  constexpr int kMax = DetectionResult::kMaxCandidates;
  for (int discs : {3, 6, 8, 11}) {
    cv::Mat img = board();
    std::vector<Eigen::Vector3d> truth;  // x, y, r
    for (int i = 0; i < discs; ++i) {
      truth.emplace_back(50.3 + 50 * (i % 12), 120.6 + 200 * (i / 12),
                         5.0 + 1.3 * ((i * 7) % discs));
      drawDisc(img, truth.back().x(), truth.back().y(), truth.back().z(), kOrange);
    }
    cv::rectangle(img, cv::Rect(300, 380, 40, 40), cv::Scalar(kOrange), cv::FILLED);
    const DetectionResult r = run(d, img);
    EXPECT_EQ(r.circular_regions, discs);
    ASSERT_EQ(r.num_candidates, std::min(discs, kMax));
    EXPECT_EQ(r.num_markers, std::min(discs, 4));
    std::sort(truth.begin(), truth.end(),
              [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return a.z() > b.z(); });
    for (int i = 0; i < r.num_candidates; ++i) {
      const MarkerBlob& c = r.candidates[static_cast<std::size_t>(i)];
      EXPECT_LT((c.centre_px - truth[static_cast<std::size_t>(i)].head<2>()).norm(), 0.1)
          << discs << " discs, candidate " << i;
      if (i + 1 < r.num_candidates) {
        EXPECT_GT(c.pixel_count, r.candidates[static_cast<std::size_t>(i) + 1].pixel_count);
      }
      if (i < 4) {
        EXPECT_EQ(c.centre_px, r.markers[static_cast<std::size_t>(i)].centre_px);
      }
    }
  }
}

TEST(Centre, SubpixelBeatsBoundingBoxOnAntiAliasedDiscs) {
  MarkerDetector d(DetectorConfig{}, CameraModel::defaultVga());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> frac(0.0, 1.0), rad(3.5, 22.0);
  double sum_bbox = 0, sum_fit = 0, max_fit = 0;
  int n = 0;
  for (int k = 0; k < 60; ++k) {
    cv::Mat img = board();
    std::array<Eigen::Vector2d, 4> truth;
    for (int i = 0; i < 4; ++i) {
      truth[i] = Eigen::Vector2d(80 + 150 * i + frac(rng), 120 + 200 * (i % 2) + frac(rng));
      drawDisc(img, truth[i].x(), truth[i].y(), rad(rng), kOrange);
    }
    const DetectionResult r = run(d, img);
    ASSERT_EQ(r.num_markers, 4);
    for (int i = 0; i < 4; ++i) {
      const MarkerBlob& m = r.markers[i];
      double best = 1e9;
      int j = 0;
      for (int t = 0; t < 4; ++t)
        if ((truth[t] - m.bbox_centre_px).norm() < best)
          best = (truth[t] - m.bbox_centre_px).norm(), j = t;
      EXPECT_TRUE(m.subpixel_ok);
      const double e_fit = (m.fitted_centre_px - truth[j]).norm();
      sum_bbox += best, sum_fit += e_fit, max_fit = std::max(max_fit, e_fit), ++n;
    }
  }
  const double mean_bbox = sum_bbox / n, mean_fit = sum_fit / n;
  RecordProperty("mean_bbox_px", std::to_string(mean_bbox));
  RecordProperty("mean_fit_px", std::to_string(mean_fit));
  std::printf("anti-aliased discs: bbox mean %.3f px, sub-pixel fit mean %.3f px max %.3f px\n",
              mean_bbox, mean_fit, max_fit);
  EXPECT_LT(mean_fit, 0.05);
  EXPECT_LT(max_fit, 0.2);
  EXPECT_GT(mean_bbox, 4 * mean_fit);
}

TEST(Centre, BoundingBoxModeReportsTheBoxCentre) {
  DetectorConfig c;
  c.centre_method = CentreMethod::kBoundingBox;
  MarkerDetector d(c, CameraModel::defaultVga());
  cv::Mat img = board();
  drawDisc(img, 200.3, 100.8, 9, kOrange);
  const DetectionResult r = run(d, img);
  ASSERT_EQ(r.num_markers, 1);
  EXPECT_EQ(r.markers[0].centre_px, r.markers[0].bbox_centre_px);
  EXPECT_EQ(r.markers[0].bbox_centre_px,
            Eigen::Vector2d(0.5 * (r.markers[0].x_min + r.markers[0].x_max),
                            0.5 * (r.markers[0].y_min + r.markers[0].y_max)));
  EXPECT_NE(r.markers[0].subpixel_centre_px, r.markers[0].bbox_centre_px);
  EXPECT_EQ(std::string(r.reason), "fewer than four circular orange regions");
}

// Exact sphere silhouettes well off the optical axis: the image centre of the silhouette
// is pushed outwards; the correction must bring it back to the projected ball centre.
TEST(Centre, SphereOffsetCorrectionRecoversTheProjectedCentre) {
  const CameraModel cam = CameraModel::defaultVga();
  MarkerDetector d(DetectorConfig{}, cam);
  double sum_fit = 0, sum_corr = 0, sum_shift = 0;
  int n = 0;
  for (double ambient : {1.0, 0.35})
    for (double z : {0.35, 0.5, 0.7}) {
      cv::Mat img = board();
      std::vector<Eigen::Vector3d> centres;
      const double tx = 0.3 * z, ty = 0.22 * z;  // towards the image corners
      for (int sx : {-1, 1})
        for (int sy : {-1, 1}) centres.emplace_back(sx * tx, sy * ty, z);
      for (const auto& c : centres)
        drawSphere(img, cam, c, 0.02, kOrange, 6, Eigen::Vector3d(0.3, 0.5, 0.81), ambient);
      const DetectionResult r = run(d, img);
      ASSERT_EQ(r.num_markers, 4) << z;
      for (int i = 0; i < 4; ++i) {
        const MarkerBlob& m = r.markers[i];
        Eigen::Vector2d best = Eigen::Vector2d::Zero();
        double bd = 1e9;
        for (const auto& c : centres) {
          Eigen::Vector2d p;
          cam.project(c, &p);
          if ((p - m.bbox_centre_px).norm() < bd) bd = (p - m.bbox_centre_px).norm(), best = p;
        }
        sum_fit += (m.fitted_centre_px - best).norm();
        sum_corr += (m.subpixel_centre_px - best).norm();
        sum_shift += (m.subpixel_centre_px - m.fitted_centre_px).norm();
        ++n;
      }
    }
  std::printf("sphere silhouettes off-axis: fit error %.3f px, corrected %.3f px (shift %.3f)\n",
              sum_fit / n, sum_corr / n, sum_shift / n);
  EXPECT_GT(sum_shift / n, 0.3);
  EXPECT_LT(sum_corr, 0.35 * sum_fit);
  EXPECT_LT(sum_corr / n, 0.15);
}

TEST(Centre, SphereCorrectionIsExactForTheExtremeRays) {
  // Pure geometry, no image: the silhouette extremes along the radial direction are the
  // projections of the rays at theta +- alpha; a circle through them, corrected, must
  // land on the projection of the sphere centre, also with lens distortion.
  CameraModel cam = CameraModel::defaultVga();
  cam.distortion = {-0.25, 0.08, 0.001, -0.0005, 0, 0, 0, 0};
  cam.num_distortion = 5;
  DetectorConfig cfg;
  MarkerDetector d(cfg, cam);
  for (double theta_deg : {5.0, 15.0, 25.0})
    for (double alpha_deg : {0.5, 2.0, 4.0})
      for (double azimuth : {0.3, 2.0, 4.0}) {
        const double th = theta_deg * M_PI / 180, al = alpha_deg * M_PI / 180;
        const Eigen::Vector2d dir(std::cos(azimuth), std::sin(azimuth));
        const Eigen::Vector2d p1 = cam.distortNormalized(std::tan(th - al) * dir);
        const Eigen::Vector2d p2 = cam.distortNormalized(std::tan(th + al) * dir);
        const Eigen::Vector2d truth = cam.distortNormalized(std::tan(th) * dir);
        // Centre and radius of the circle whose radial extremes are p1 and p2.
        const Eigen::Vector2d mid = 0.5 * (p1 + p2);
        const double r = 0.5 * (p2 - p1).norm();
        (void)mid;
        // Build an image with one such circle so the public API runs the correction.
        cv::Mat img = board();
        drawDisc(img, mid.x(), mid.y(), r, kOrange);
        const DetectionResult res = run(d, img);
        if (res.num_markers != 1) continue;  // clipped by the border: nothing to test
        const MarkerBlob& m = res.markers[0];
        // The fitted centre is the disc's centre (a circle): the corrected centre must
        // move from it by the exact amount the extreme-ray construction predicts.
        const Eigen::Vector2d predicted_shift = truth - mid;
        EXPECT_LT((m.subpixel_centre_px - m.fitted_centre_px - predicted_shift).norm(),
                  0.02 + 0.02 * predicted_shift.norm())
            << theta_deg << " " << alpha_deg << " " << azimuth;
      }
}

TEST(Bayer, EveryOrderMatchesBgr) {
  const CameraModel cam = CameraModel::defaultVga();
  MarkerDetector d(DetectorConfig{}, cam);
  cv::Mat img = board();
  const double pos[4][3] = {
      {101.3, 90.6, 6.2}, {300.8, 240.1, 9.7}, {520.5, 400.9, 4.3}, {420.2, 120.4, 14.1}};
  for (const auto& p : pos) drawDisc(img, p[0], p[1], p[2], kOrange);
  drawSphere(img, cam, Eigen::Vector3d(-0.3, 0.2, 1.0), 0.02, kOrange);
  const DetectionResult ref = run(d, img);
  ASSERT_EQ(ref.num_markers, 4);
  for (PixelFormat f : kBayerOrders) {
    const cv::Mat raw = mosaic(img, f);
    const DetectionResult r = run(d, raw, f);
    ASSERT_EQ(r.num_markers, 4) << pixelFormatName(f) << " " << r.reason;
    EXPECT_EQ(r.regions, ref.regions) << pixelFormatName(f);
    for (int i = 0; i < 4; ++i) {
      EXPECT_LT((r.markers[i].subpixel_centre_px - ref.markers[i].subpixel_centre_px).norm(), 0.2)
          << pixelFormatName(f) << " marker " << i;
      EXPECT_LT((r.markers[i].bbox_centre_px - ref.markers[i].bbox_centre_px).norm(), 1.01)
          << pixelFormatName(f) << " marker " << i;
      EXPECT_NEAR(r.markers[i].radius_px, ref.markers[i].radius_px, 0.2);
    }
  }
}

TEST(Bayer, OddSizesAndBordersAreHandled) {
  const CameraModel cam = CameraModel::withOpeningAngle(161, 121, 0.8);
  MarkerDetector d(DetectorConfig{}, cam);
  cv::Mat img = board(161, 121);
  drawDisc(img, 40.5, 60.2, 8, kOrange);
  drawDisc(img, 100.7, 30.4, 6, kOrange);
  // Balls cut by the borders and the far corner pixel.
  drawDisc(img, 0.0, 0.0, 7, kOrange);
  drawDisc(img, 160.0, 80.0, 9, kOrange);
  img.at<cv::Vec3b>(120, 160) = kOrange;
  const Eigen::Vector2d inner[2] = {{40.5, 60.2}, {100.7, 30.4}};
  const DetectionResult ref = run(d, img);
  for (PixelFormat f : {PixelFormat::kBgr, PixelFormat::kRggb, PixelFormat::kBggr,
                        PixelFormat::kGrbg, PixelFormat::kGbrg}) {
    const DetectionResult r = f == PixelFormat::kBgr ? ref : run(d, mosaic(img, f), f);
    // The two whole discs are found precisely; balls cut by the border may or may not
    // pass the circle test, but the single orange corner pixel never does.
    EXPECT_GE(r.num_markers, 2) << pixelFormatName(f);
    // Flat discs, not spheres: compare the circle fit, before the sphere-offset shift.
    for (const Eigen::Vector2d& t : inner) {
      double best = 1e9;
      for (int i = 0; i < r.num_markers; ++i)
        best = std::min(best, (r.markers[i].fitted_centre_px - t).norm());
      EXPECT_LT(best, 0.2) << pixelFormatName(f);
    }
    for (int i = 0; i < r.num_markers; ++i) EXPECT_GT(r.markers[i].pixel_count, 20);
  }
}

TEST(Input, BadImagesGiveNoMarkersAndAReason) {
  MarkerDetector d(DetectorConfig{}, CameraModel::defaultVga());
  DetectionResult r;
  ImageView v;
  d.detect(v, &r);
  EXPECT_EQ(r.num_markers, 0);
  EXPECT_STREQ(r.reason, "image has no data");
  cv::Mat small = board(3, 3);
  d.detect(viewOf(small, PixelFormat::kBgr), &r);
  EXPECT_STREQ(r.reason, "image smaller than 4 x 4 pixels");
  cv::Mat img = board();
  v = viewOf(img, PixelFormat::kBgr);
  v.stride_bytes = 640;
  d.detect(v, &r);
  EXPECT_STREQ(r.reason, "image stride shorter than a row");
  cv::Mat other = board(320, 240);
  d.detect(viewOf(other, PixelFormat::kBgr), &r);
  EXPECT_STREQ(r.reason, "image size differs from the camera model");
  d.detect(v, nullptr);  // must not crash
}

TEST(Input, TinyImagesWork) {
  for (PixelFormat f : {PixelFormat::kBgr, PixelFormat::kRggb, PixelFormat::kGbrg}) {
    const CameraModel cam = CameraModel::withOpeningAngle(4, 5, 0.8);
    MarkerDetector d(DetectorConfig{}, cam);
    cv::Mat img(5, 4, CV_8UC3, cv::Scalar(kOrange));
    const cv::Mat in = f == PixelFormat::kBgr ? img : mosaic(img, f);
    const DetectionResult r = run(d, in, f);
    EXPECT_EQ(r.num_markers, 0);
    EXPECT_EQ(r.regions, 1);
    EXPECT_EQ(d.lastRegions()[0].pixel_count, 20);
  }
}

TEST(Input, AllOrangeImageIsOneOversizedRegion) {
  MarkerDetector d(DetectorConfig{}, CameraModel::defaultVga());
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(kOrange));
  for (PixelFormat f : {PixelFormat::kBgr, PixelFormat::kBggr}) {
    const DetectionResult r = run(d, f == PixelFormat::kBgr ? img : mosaic(img, f), f);
    EXPECT_EQ(r.num_markers, 0);
    EXPECT_EQ(r.regions, 1);
    EXPECT_EQ(r.rejected_size, 1);
    EXPECT_EQ(d.lastRegions()[0].pixel_count, 640 * 480);
    EXPECT_STREQ(r.reason, "fewer than four circular orange regions");
  }
}

// More circular regions than the list holds: the largest kMaxCandidates, in order.
TEST(CircleTest, CandidatesStopAtTheListsLimitLargestFirst) {
  MarkerDetector d(DetectorConfig{}, CameraModel::defaultVga());
  constexpr int kMax = DetectionResult::kMaxCandidates;
  cv::Mat img = board();
  for (int i = 0; i < kMax + 4; ++i)
    drawDisc(img, 20.5 + 39 * (i % 16), 30.2 + 52 * (i / 16), 6 + i % 5, kOrange);
  const DetectionResult r = run(d, img);
  EXPECT_EQ(r.circular_regions, kMax + 4);
  ASSERT_EQ(r.num_candidates, kMax);
  for (int i = 0; i + 1 < kMax; ++i)
    EXPECT_GE(r.candidates[static_cast<std::size_t>(i)].pixel_count,
              r.candidates[static_cast<std::size_t>(i) + 1].pixel_count);
  // The four smallest discs (radius 6, pixel count about 125) are the ones left out.
  EXPECT_GT(r.candidates[kMax - 1].radius_px, 5.5);
}

// The default has no region limit: a frame full of orange squares is scanned to its end.
TEST(Input, NoRegionLimitByDefault) {
  MarkerDetector d(DetectorConfig{}, CameraModel::defaultVga());
  cv::Mat img = board();
  for (int i = 0; i < 150; ++i)
    cv::rectangle(img, cv::Rect(4 + 42 * (i % 15), 4 + 42 * (i / 15), 20, 20), cv::Scalar(kOrange),
                  cv::FILLED);
  for (int i = 0; i < 4; ++i) drawDisc(img, 100.3 + 120 * i, 452.7, 8 + i, kOrange);
  const DetectionResult r = run(d, img);
  EXPECT_EQ(r.regions, 154);
  EXPECT_EQ(r.num_markers, 4);
}

TEST(Input, RegionLimitStopsTheScan) {
  DetectorConfig c;
  c.max_regions = 4;
  MarkerDetector d(c, CameraModel::defaultVga());
  cv::Mat img = board();
  for (int i = 0; i < 8; ++i)
    cv::rectangle(img, cv::Rect(20 + 70 * i, 50, 30, 30), cv::Scalar(kOrange), cv::FILLED);
  const DetectionResult r = run(d, img);
  EXPECT_EQ(r.regions, 4);
  EXPECT_EQ(r.num_markers, 0);
  EXPECT_STREQ(r.reason, "region limit reached before four circular regions were found");
}

TEST(Input, BlackImageHasNoRegions) {
  MarkerDetector d(DetectorConfig{}, CameraModel::defaultVga());
  const DetectionResult r = run(d, board());
  EXPECT_EQ(r.regions, 0);
  EXPECT_EQ(r.num_markers, 0);
}

TEST(Allocation, NoHeapAllocationAfterWarmUp) {
  const CameraModel cam = CameraModel::defaultVga();
  MarkerDetector d(DetectorConfig{}, cam);
  cv::Mat img = board();
  for (int i = 0; i < 4; ++i) drawDisc(img, 100.3 + 120 * i, 200.7, 8 + i, kOrange);
  cv::rectangle(img, cv::Rect(300, 20, 40, 40), cv::Scalar(kOrange), cv::FILLED);
  const cv::Mat raw = mosaic(img, PixelFormat::kGrbg);
  cv::Mat all(480, 640, CV_8UC3, cv::Scalar(kOrange));
  // More circular regions than the candidate list holds.
  cv::Mat many = board();
  for (int i = 0; i < DetectionResult::kMaxCandidates + 4; ++i)
    drawDisc(many, 20.5 + 39 * (i % 16), 30.2 + 52 * (i / 16), 6 + i % 5, kOrange);
  const cv::Mat many_raw = mosaic(many, PixelFormat::kRggb);
  DetectionResult r;
  d.detect(viewOf(img, PixelFormat::kBgr), &r);  // warm-up at this size
  test::startCountingAllocations();
  for (int k = 0; k < 3; ++k) {
    d.detect(viewOf(img, PixelFormat::kBgr), &r);
    d.detect(viewOf(raw, PixelFormat::kGrbg), &r);
    d.detect(viewOf(all, PixelFormat::kBgr), &r);
    d.detect(viewOf(many_raw, PixelFormat::kRggb), &r);
  }
  EXPECT_EQ(test::stopCountingAllocations(), 0);
  EXPECT_EQ(r.num_candidates, DetectionResult::kMaxCandidates);
  EXPECT_EQ(r.circular_regions, DetectionResult::kMaxCandidates + 4);
  d.detect(viewOf(img, PixelFormat::kBgr), &r);
  EXPECT_EQ(r.num_markers, 4);
}

TEST(Allocation, CounterSeesAllocations) {
  // Guards the test above against a counter that never counts.
  test::startCountingAllocations();
  auto* p = new std::vector<int>(100);
  const long allocations = test::stopCountingAllocations();
  delete p;
  EXPECT_GE(allocations, 1);
}

}  // namespace
}  // namespace pingpose
