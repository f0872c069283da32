// The whole estimator on rendered images with known truth, and on real photographs.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "pingpose/eval/accuracy.hpp"

namespace pingpose {
namespace {

ImageView viewOf(const cv::Mat& m, PixelFormat f) {
  return ImageView{m.data, m.cols, m.rows, static_cast<int>(m.step[0]), f};
}

const Eigen::Isometry3d kHoverBody = makeT_world_body({1.6, 0.0, 0.8}, 0.03, -0.02, kPi + 0.1);

// The target, mean |error| <= 1 cm per axis and <= 0.5 deg per angle over the
// operating range, holds on full-colour frames, also with the wrong (> 10 cm) frames
// counted, and on raw Bayer frames, whose sub-pixel centres are noisier (0.048 vs 0.042 px:
// one colour sample per pixel), which the small pattern's flat tilt direction at 2.5-3.5 m
// turns into 0.9-1 cm in z (docs/benchmarks.md): there the wrong frames, counted in,
// take it to 1 cm and just above on some seeds, so that mean gets a little room.
// Since issue 14 the confidence includes the pose's conditioning: the frames far out whose
// position is uncertain by more than about 5 cm (2.5-3.5 m) are not reported (found
// 96-97 %), and no wrong pose is.
TEST(Estimator, AccuracyOverOperatingRangeOnBgrFramesMeetsTheTarget) {
  eval::AccuracyOptions opt;
  opt.frames = 200;
  opt.seed = 2026;
  opt.render.format = PixelFormat::kBgr;
  const eval::AccuracyReport r =
      eval::measureAccuracy(CameraModel::defaultVga(), Pattern{}, EstimatorConfig{}, opt);
  std::cout << eval::AccuracyReport::markdownHeader() << r.markdownRow("BGR") << std::endl;
  ASSERT_GE(r.frames, 190);
  EXPECT_GE(r.found, r.frames * 94 / 100);
  EXPECT_EQ(r.wrong, 0);
  EXPECT_EQ(r.gross, 0);
  for (int k = 0; k < 3; ++k) EXPECT_LE(r.error[k].mean, 0.01) << "axis " << k;
  for (int k = 0; k < 3; ++k) EXPECT_LE(r.error_all[k].mean, 0.01) << "axis " << k;
  for (int k = 3; k < 6; ++k) EXPECT_LE(r.error[k].mean, degToRad(0.5)) << "angle " << k - 3;
}

TEST(Estimator, AccuracyOverOperatingRangeOnRawBayerFramesMeetsTheTarget) {
  eval::AccuracyOptions opt;
  opt.frames = 200;
  opt.seed = 2026;
  const eval::AccuracyReport r =
      eval::measureAccuracy(CameraModel::defaultVga(), Pattern{}, EstimatorConfig{}, opt);
  std::cout << eval::AccuracyReport::markdownHeader() << r.markdownRow("rggb") << std::endl;
  ASSERT_GE(r.frames, 190);
  EXPECT_GE(r.found, r.frames * 94 / 100);
  EXPECT_EQ(r.wrong, 0);  // the least-squares optima far off at 2.8-3.5 m are not reported
  EXPECT_EQ(r.gross, 0);
  for (int k = 0; k < 3; ++k) EXPECT_LE(r.error[k].mean, 0.01) << "axis " << k;
  EXPECT_LE(r.error_all[2].mean, 0.012);
  EXPECT_LE(r.centre_error_px.mean, 0.055);
  for (int k = 3; k < 6; ++k) EXPECT_LE(r.error[k].mean, degToRad(0.5)) << "angle " << k - 3;
}

TEST(Estimator, SubpixelCentresBeatBoundingBoxCentres) {
  eval::AccuracyOptions opt;
  opt.frames = 80;
  EstimatorConfig bbox;
  bbox.detector.centre_method = CentreMethod::kBoundingBox;
  const auto sub =
      eval::measureAccuracy(CameraModel::defaultVga(), Pattern{}, EstimatorConfig{}, opt);
  const auto box = eval::measureAccuracy(CameraModel::defaultVga(), Pattern{}, bbox, opt);
  std::cout << eval::AccuracyReport::markdownHeader() << sub.markdownRow("sub-pixel")
            << box.markdownRow("bounding box") << std::endl;
  EXPECT_LT(sub.centre_error_px.mean, box.centre_error_px.mean);
  EXPECT_LT(sub.error[0].mean, box.error[0].mean);
}

TEST(Estimator, EveryBayerOrderAndBgrGiveTheSamePose) {
  const CameraModel cam = CameraModel::defaultVga();
  const Eigen::Isometry3d Tcp = sim::cameraFromVehicle(kHoverBody);
  for (PixelFormat f : {PixelFormat::kRggb, PixelFormat::kBggr, PixelFormat::kGrbg,
                        PixelFormat::kGbrg, PixelFormat::kBgr}) {
    sim::RenderConfig rc;
    rc.format = f;
    sim::Renderer renderer(cam, Pattern{}, rc);
    Estimator est(cam, Pattern{}, EstimatorConfig{});
    // Ten noise draws: one frame's error is noise (at 1.6 m its norm is 0.5 cm on average
    // for every raw order, 0.26 cm on BGR, and up to 1.6 cm over 30 draws).
    double sum = 0;
    for (int seed = 1; seed <= 10; ++seed) {
      cv::Mat img;
      sim::RenderTruth truth;
      renderer.render(Tcp, seed, &img, &truth);
      const Estimate& e = est.process(viewOf(img, f));
      ASSERT_TRUE(e.found) << pixelFormatName(f) << " seed " << seed << ": " << e.reason;
      const double err = (e.T_world_body.translation() - kHoverBody.translation()).norm();
      EXPECT_LT(err, 0.02) << pixelFormatName(f) << " seed " << seed;
      sum += err;
      // Telling the estimator the wrong order must not produce a confident pose: the
      // colours are wrong and the balls are not orange any more.
      if (f == PixelFormat::kRggb && seed == 1) {
        const Estimate& wrong = est.process(viewOf(img, PixelFormat::kBggr));
        EXPECT_FALSE(wrong.found);
      }
    }
    EXPECT_LT(sum / 10, 0.008) << pixelFormatName(f);
  }
}

TEST(Estimator, VehiclePoseMatchesTruthAtHover) {
  const CameraModel cam = CameraModel::defaultVga();
  sim::Renderer renderer(cam, Pattern{}, sim::RenderConfig{});
  cv::Mat img;
  sim::RenderTruth truth;
  renderer.render(sim::cameraFromVehicle(kHoverBody), 9, &img, &truth);
  Estimator est(cam, Pattern{}, EstimatorConfig{});
  const Estimate& e = est.process(viewOf(img, PixelFormat::kRggb));
  ASSERT_TRUE(e.found) << e.reason;
  EXPECT_GT(e.confidence, 0.9);
  const Eigen::Vector3d rpy = rollPitchYaw(e.T_world_body.linear());
  EXPECT_NEAR(rpy[0], 0.03, degToRad(0.5));
  EXPECT_NEAR(rpy[1], -0.02, degToRad(0.5));
  EXPECT_NEAR(wrapAngle(rpy[2] - (kPi + 0.1)), 0.0, degToRad(0.5));
  for (int m = 0; m < 4; ++m) EXPECT_LT((e.pose.image_px[m] - truth.marker_px[m]).norm(), 0.5);
}

TEST(Estimator, FifthLooseBallAndOrangeClutterDoNotFoolIt) {
  const CameraModel cam = CameraModel::defaultVga();
  const Eigen::Isometry3d Tcp = sim::cameraFromVehicle(kHoverBody);
  // The same view without and with a loose ball nearer to the camera than the pattern (so
  // it is the largest circular region) and flat orange clutter on the wall.
  sim::RenderConfig plain;
  sim::RenderConfig cluttered;
  cluttered.distractors.push_back({Eigen::Vector3d(0.2, -0.35, 0.45), 0.04, {0.02, 0.30, 0.95}});
  cluttered.clutter_patches.push_back(
      {Eigen::Vector2d(-0.3, 0.7), Eigen::Vector2d(0.3, 0.12), {0.02, 0.30, 0.95}});
  cluttered.clutter_patches.push_back(
      {Eigen::Vector2d(0.5, -0.6), Eigen::Vector2d(0.1, 0.1), {0.02, 0.35, 0.9}});
  cv::Mat a, b;
  sim::RenderTruth truth;
  sim::Renderer(cam, Pattern{}, plain).render(Tcp, 3, &a, &truth);
  sim::Renderer(cam, Pattern{}, cluttered).render(Tcp, 3, &b, &truth);
  Estimator est(cam, Pattern{}, EstimatorConfig{});
  const Estimate ea = est.process(viewOf(a, PixelFormat::kRggb));
  const Estimate& eb = est.process(viewOf(b, PixelFormat::kRggb));
  ASSERT_TRUE(ea.found) << ea.reason;
  ASSERT_TRUE(eb.found) << eb.reason;
  EXPECT_GE(eb.detection.num_candidates, 5);  // the loose ball is seen
  for (int m = 0; m < 4; ++m)
    EXPECT_LT((eb.pose.image_px[m] - truth.marker_px[m]).norm(), 0.5) << m;
  EXPECT_LT((eb.T_world_body.translation() - ea.T_world_body.translation()).norm(), 0.002);
  EXPECT_LT((eb.T_world_body.translation() - kHoverBody.translation()).norm(), 0.03);
}

// Issue 14, marker selection: 60 loose orange spheres (about 30 circular candidates per
// frame, far more than the old 8) over 12 poses of the operating range. The geometric search
// finds the pattern's own four balls; the paper's four largest regions do not.
TEST(EstimatorSelection, ClutterFramesAreFoundWithThePatternsOwnBalls) {
  const CameraModel cam = CameraModel::defaultVga();
  std::mt19937_64 rng(2027);
  sim::RenderConfig rc;
  sim::Renderer renderer(cam, Pattern{}, rc);
  EstimatorConfig paper_config;
  paper_config.selection.mode = SelectionMode::kPaper;
  Estimator geometry(cam, Pattern{}, EstimatorConfig{});
  Estimator paper(cam, Pattern{}, paper_config);
  int frames = 0, found = 0, paper_found = 0, many = 0;
  for (int i = 0; i < 12; ++i) {
    Eigen::Isometry3d Twb, Tcp;
    eval::OperatingRange range;
    range.distance_max_m = 2.5;  // within the conditioning's reach (docs/estimator-math.md)
    ASSERT_TRUE(eval::samplePose(range, cam, Pattern{}, CameraMount{}, PatternPlacement{}, &rng,
                                 &Twb, &Tcp));
    eval::placeDistractors(60, cam, Tcp, renderer.truthFor(Tcp), 500 + i, &rc.distractors);
    renderer.setConfig(rc);
    cv::Mat img;
    sim::RenderTruth truth;
    renderer.render(Tcp, 900 + i, &img, &truth);
    const Estimate& e = geometry.process(viewOf(img, PixelFormat::kRggb));
    ++frames;
    many += e.detection.num_candidates > DetectionResult::kMaxCandidates / 8;
    paper_found += paper.process(viewOf(img, PixelFormat::kRggb)).found;
    if (!e.found) continue;
    ++found;
    for (int m = 0; m < 4; ++m)
      EXPECT_LT((e.pose.image_px[m] - truth.marker_px[m]).norm(), 0.5) << "frame " << i;
    EXPECT_LT((e.T_world_body.translation() - Twb.translation()).norm(), 0.05) << "frame " << i;
  }
  EXPECT_GE(many, frames / 2);  // most frames have more than 16 candidates
  EXPECT_GE(found, frames - 1);
  EXPECT_LE(paper_found, frames / 4);
}

// A fifth ball of the pattern's own size right beside the pattern, at the pattern's range
// (nearer balls were tested above): the four that fit the geometry win, not the largest.
TEST(EstimatorSelection, AFifthBallBesideThePatternIsIgnored) {
  const CameraModel cam = CameraModel::defaultVga();
  const Eigen::Isometry3d Tcp = sim::cameraFromVehicle(kHoverBody);
  for (const Eigen::Vector3d& where :
       {Eigen::Vector3d(0.15, -0.30, 0.0), Eigen::Vector3d(-0.12, 0.10, 0.0),
        Eigen::Vector3d(0.30, 0.15, 0.02)}) {
    sim::RenderConfig rc;
    rc.distractors.push_back({where, 0.04, {0.02, 0.30, 0.95}});
    cv::Mat img;
    sim::RenderTruth truth;
    sim::Renderer(cam, Pattern{}, rc).render(Tcp, 5, &img, &truth);
    Estimator est(cam, Pattern{}, EstimatorConfig{});
    const Estimate& e = est.process(viewOf(img, PixelFormat::kRggb));
    ASSERT_TRUE(e.found) << e.reason << " fifth ball at " << where.transpose();
    EXPECT_EQ(e.detection.num_candidates, 5);
    for (int m = 0; m < 4; ++m) EXPECT_LT((e.pose.image_px[m] - truth.marker_px[m]).norm(), 0.5);
    EXPECT_GT(e.subsets_solved, 1);
  }
}

// Four balls that are not the pattern (loose balls in a pattern-like layout, wrong sizes or
// wrong shape) must not give a pose reported as found, even when a P4P fits them.
TEST(EstimatorSelection, WrongPosesAreNotReportedAsFound) {
  const CameraModel cam = CameraModel::defaultVga();
  // The pattern's layout at 0.75 times its size, nearer than the pattern: a P4P fits it
  // exactly (as the pattern 1 / 0.75 times farther away), and only the balls' sizes tell.
  Pattern shrunk;
  for (auto& m : shrunk.markers_m) m *= 0.75;
  const Eigen::Isometry3d Tcp = sim::cameraFromVehicle(kHoverBody);
  int solved = 0;
  double best_fit = 0;
  for (int seed = 1; seed <= 8; ++seed) {
    // No pattern at all: loose balls where the shrunk pattern's balls would be.
    sim::RenderConfig rc;
    for (const auto& m : shrunk.markers_m)
      rc.distractors.push_back({m + Eigen::Vector3d(0, 0, 0.3), 0.04, {0.02, 0.30, 0.95}});
    rc.ball_bgr = Eigen::Vector3d(0.5, 0.5, 0.5);  // the real pattern's balls are grey
    cv::Mat img;
    sim::Renderer(cam, Pattern{}, rc).render(Tcp, seed, &img, nullptr);
    Estimator est(cam, Pattern{}, EstimatorConfig{});
    const Estimate& e = est.process(viewOf(img, PixelFormat::kRggb));
    EXPECT_FALSE(e.found) << "seed " << seed << " confidence " << e.confidence;
    solved += e.pose.valid;
    best_fit = std::max(best_fit, e.fit_confidence);
  }
  EXPECT_GT(solved, 0);      // a pose was solved and then rejected, not never tried
  EXPECT_GT(best_fit, 0.5);  // and its reprojection alone would have passed
}

// The paper's mode is the four largest regions and the paper's confidence, as before.
TEST(EstimatorSelection, PaperModeKeepsTheFourLargestRegions) {
  const CameraModel cam = CameraModel::defaultVga();
  const Eigen::Isometry3d Tcp = sim::cameraFromVehicle(kHoverBody);
  sim::RenderConfig rc;
  rc.distractors.push_back({Eigen::Vector3d(0.2, -0.35, 0.45), 0.04, {0.02, 0.30, 0.95}});
  cv::Mat plain, fifth;
  sim::RenderTruth truth;
  sim::Renderer(cam, Pattern{}, sim::RenderConfig{}).render(Tcp, 3, &plain, &truth);
  sim::Renderer(cam, Pattern{}, rc).render(Tcp, 3, &fifth, nullptr);
  EstimatorConfig config;
  config.selection.mode = SelectionMode::kPaper;
  Estimator est(cam, Pattern{}, config);
  const Estimate& e = est.process(viewOf(plain, PixelFormat::kRggb));
  ASSERT_TRUE(e.found) << e.reason;
  EXPECT_EQ(e.subsets_solved, 1);
  EXPECT_DOUBLE_EQ(e.confidence, e.pose.confidence);
  const double eps = e.pose.reprojection_error_px;
  EXPECT_DOUBLE_EQ(e.confidence, std::exp(-eps * eps / (14.0 * 14.0)));
  // With a nearer fifth ball the four largest include it: the paper's pose is off or refused.
  const Estimate& f = est.process(viewOf(fifth, PixelFormat::kRggb));
  EXPECT_EQ(f.subsets_solved, 1);
  bool uses_loose_ball = false;
  for (int m = 0; m < 4; ++m) {
    double best = 1e9;
    for (int k = 0; k < 4; ++k)
      best = std::min(best, (f.pose.image_px[m] - truth.marker_px[k]).norm());
    uses_loose_ball = uses_loose_ball || best > 2.0;
  }
  EXPECT_TRUE(uses_loose_ball || !f.pose.valid);
}

TEST(Estimator, NoPoseOnRealPhotographsWithoutThePattern) {
  const std::string dir = "/usr/share/doc/opencv-doc/examples/data/";
  const char* names[] = {"smarties.png",  "orange.jpg",      "fruits.jpg",  "baboon.jpg",
                         "HappyFish.jpg", "butterfly.jpg",   "messi5.jpg",  "apple.jpg",
                         "building.jpg",  "lena.jpg",        "board.jpg",   "home.jpg",
                         "pic1.png",      "detect_blob.png", "ellipses.jpg"};
  int tested = 0;
  for (const char* n : names) {
    const std::string path = dir + n;
    if (!std::filesystem::exists(path)) continue;
    cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << path;
    ++tested;
    const CameraModel cam = CameraModel::withOpeningAngle(img.cols, img.rows, degToRad(48));
    Estimator est(cam, Pattern{}, EstimatorConfig{});
    const Estimate& e = est.process(viewOf(img, PixelFormat::kBgr));
    EXPECT_FALSE(e.found) << n << " gave a pose with confidence " << e.confidence;
  }
  // smarties, orange and fruits must be there (installed by scripts/install-deps.sh).
  EXPECT_GE(tested, 3);
}

TEST(Estimator, BlackFrameAndWrongSizeGiveReasons) {
  const CameraModel cam = CameraModel::defaultVga();
  Estimator est(cam, Pattern{}, EstimatorConfig{});
  cv::Mat black(480, 640, CV_8UC1, cv::Scalar(0));
  const Estimate& e = est.process(viewOf(black, PixelFormat::kRggb));
  EXPECT_FALSE(e.found);
  EXPECT_STRNE(e.reason, "");
  cv::Mat small(240, 320, CV_8UC1, cv::Scalar(0));
  const Estimate& s = est.process(viewOf(small, PixelFormat::kRggb));
  EXPECT_FALSE(s.found);
  EXPECT_NE(std::string(s.reason).find("size"), std::string::npos);
}

TEST(Estimator, SortAxisOfTheDefaultMountIsImageV) {
  EXPECT_EQ(sortAxisFor(CameraMount{}, PatternPlacement{}, Pattern{}), SortAxis::kVAscending);
}

}  // namespace
}  // namespace pingpose
