// Colour calibration (onboard/colour_calib, pingpose-calibrate-colour): a renderer whose balls
// have another hue, seen through a camera with a colour cast, in each Bayer order and BGR:
// the default thresholds miss the pattern, the calibrated ones find it in >= 99 % of frames.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <yaml-cpp/yaml.h>
#include <cstdio>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "pingpose/colour_calib/colour_calibration.hpp"
#include "pingpose/eval/accuracy.hpp"
#include "pingpose/sim/camera_effects.hpp"
#include "pingpose/sim/renderer.hpp"
#include "temp_dir.hpp"

namespace pingpose::colour_calib {
namespace {

// Yellow-orange balls (hue about 45 deg, above the default 6..40) under a cool cast.
sim::RenderConfig yellowBalls() {
  sim::RenderConfig c;
  c.format = PixelFormat::kBgr;
  c.noise = false;
  c.ball_bgr = {0.03, 0.55, 0.80};
  return c;
}
sim::CameraEffects coolCast() {
  sim::CameraEffects fx;
  fx.white_balance_bgr = {1.25, 1.0, 0.85};
  return fx;
}

// Frames over the accuracy sweep's operating range, seeded: rendered and degraded once as
// BGR per seed (shared by the formats' tests), then mosaiced for a Bayer order.
struct Frames {
  std::vector<cv::Mat> mats;
  std::vector<ImageView> views;
};
const std::vector<cv::Mat>& bgrFrames(int n, std::uint64_t seed) {
  static std::map<std::pair<int, std::uint64_t>, std::vector<cv::Mat>> cache;
  std::vector<cv::Mat>& out = cache[{n, seed}];
  if (!out.empty()) return out;
  const CameraModel cam = CameraModel::defaultVga();
  const Pattern pattern;
  sim::Renderer renderer(cam, pattern, yellowBalls());
  std::mt19937_64 rng(seed);
  for (int i = 0; i < n; ++i) {
    Eigen::Isometry3d T_wb, T_cp;
    EXPECT_TRUE(eval::samplePose(eval::OperatingRange{}, cam, pattern, CameraMount{},
                                 PatternPlacement{}, &rng, &T_wb, &T_cp));
    cv::Mat clean, bgr;
    renderer.render(T_cp, seed * 1000 + i, &clean, nullptr);
    sim::applyCameraEffects(clean, coolCast(), seed * 1000 + i, &bgr);
    out.push_back(bgr);
  }
  return out;
}
Frames makeFrames(PixelFormat format, int n, std::uint64_t seed) {
  Frames f;
  for (const cv::Mat& bgr : bgrFrames(n, seed)) {
    cv::Mat m = bgr;
    if (isBayer(format)) sim::mosaic(bgr, format, &m);
    f.mats.push_back(m);
  }
  for (const cv::Mat& m : f.mats)
    f.views.push_back({m.data, m.cols, m.rows, static_cast<int>(m.step[0]), format});
  return f;
}

int countFound(const Frames& f, const EstimatorConfig& config) {
  Estimator est(CameraModel::defaultVga(), Pattern{}, config);
  int found = 0;
  for (const ImageView& v : f.views) found += est.process(v).found;
  return found;
}

// One test over the five formats: the frames are rendered once per process (ctest runs each
// test in a process of its own) and mosaiced for each order.
TEST(ColourCalibration, CastAndOtherHueCalibratedToNinetyNinePercentFoundInEachFormat) {
  for (PixelFormat format : {PixelFormat::kRggb, PixelFormat::kBggr, PixelFormat::kGrbg,
                             PixelFormat::kGbrg, PixelFormat::kBgr}) {
    SCOPED_TRACE(std::string(pixelFormatName(format)));
    const Frames calib = makeFrames(format, 4, 11);
    const Frames test = makeFrames(format, 100, 12);
    const EstimatorConfig defaults;
    // Found counted with the paper's selection and confidence: this measures the colour; the
    // default confidence also refuses the planar pattern's far poses whatever the colour
    // (about 4 % of this range, docs/benchmarks.md "Marker selection").
    EstimatorConfig counting = defaults;
    counting.selection.mode = SelectionMode::kPaper;
    const int before = countFound(test, counting);
    EXPECT_LT(before, 50) << "the default thresholds should miss these balls";

    const auto cal = calibrateColour(calib.views, CameraModel::defaultVga(), Pattern{}, defaults);
    ASSERT_TRUE(cal) << cal.error();
    EXPECT_EQ(cal->frames_found, 4);
    EXPECT_EQ(cal->frames_found_after, 4);
    const ColourThresholds& t = cal->thresholds;
    EXPECT_FALSE(t.validate());
    // Tight: around the balls' hue, and passing far less of the room than the loose search.
    EXPECT_GT(t.hue_max_deg, 40.0);
    EXPECT_LT(t.hue_max_deg - t.hue_min_deg, 60.0);
    EXPECT_LT(cal->background_acceptance, 0.5 * cal->loose_background_acceptance + 1e-3);

    EstimatorConfig calibrated = counting;
    calibrated.detector.colour = t;
    const int after = countFound(test, calibrated);
    std::printf("%s: found %d of 100 with the default box, %d calibrated\n",
                std::string(pixelFormatName(format)).c_str(), before, after);
    EXPECT_GE(after, 99) << "found " << after << " of 100 (before: " << before << "); hue "
                         << t.hue_min_deg << ".." << t.hue_max_deg << " s " << t.min_saturation
                         << " v " << t.min_value;
  }
}

TEST(ColourCalibration, NoPatternAndWrongSizeAreClearErrors) {
  cv::Mat grey(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
  std::vector<ImageView> views{
      {grey.data, grey.cols, grey.rows, static_cast<int>(grey.step[0]), PixelFormat::kBgr}};
  auto r = calibrateColour(views, CameraModel::defaultVga(), Pattern{}, EstimatorConfig{});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("not found in any frame"), std::string::npos) << r.error();
  EXPECT_NE(r.error().find("frame 1"), std::string::npos) << r.error();
  cv::Mat small(100, 100, CV_8UC3, cv::Scalar(0, 0, 0));
  views = {
      {small.data, small.cols, small.rows, static_cast<int>(small.step[0]), PixelFormat::kBgr}};
  r = calibrateColour(views, CameraModel::defaultVga(), Pattern{}, EstimatorConfig{});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("100x100"), std::string::npos) << r.error();
}

// The command line: frames from files, the result in a configuration file the agent reads,
// keeping the file's other keys; an overlay image per frame.
TEST(CalibrateColourCli, WritesTheColourIntoTheConfigAndAnOverlay) {
  test_support::TempDir dir("colourcli");
  const Frames calib = makeFrames(PixelFormat::kGrbg, 3, 21);
  std::string args;
  for (std::size_t i = 0; i < calib.mats.size(); ++i) {
    const std::string p = dir.file("f" + std::to_string(i) + ".png");
    ASSERT_TRUE(cv::imwrite(p, calib.mats[i]));
    args += " " + p;
  }
  const std::string cfg = dir.file("agent.yaml");
  std::ofstream(cfg) << "camera:\n  format: grbg\ncontrol:\n  roll:\n    kp: 0.7\n";
  int status = 0;
  std::string cmd = PINGPOSE_CALIBRATE_COLOUR_BIN;
  for (const std::string& a : {std::string(" --config "), cfg, std::string(" --out "), cfg,
                               std::string(" --overlay "), dir.file("overlay"), args})
    cmd += a;
  const std::string out = test_support::runCommand(cmd + " 2>&1", &status);
  ASSERT_EQ(WEXITSTATUS(status), 0) << out;
  EXPECT_NE(out.find("fitted: hue"), std::string::npos) << out;
  const YAML::Node root = YAML::LoadFile(cfg);
  EXPECT_DOUBLE_EQ(root["control"]["roll"]["kp"].as<double>(), 0.7);
  EXPECT_EQ(root["camera"]["format"].as<std::string>(), "grbg");
  EXPECT_GT(root["estimator"]["detector"]["colour"]["hue_max_deg"].as<double>(), 40.0);
  const cv::Mat overlay = cv::imread(dir.file("overlay/f0-colour.png"));
  EXPECT_EQ(overlay.size(), cv::Size(640, 480));

  // A missing image is named; no file is written then.
  const std::string cfg2 = dir.file("new.yaml");
  cmd = PINGPOSE_CALIBRATE_COLOUR_BIN;
  for (const std::string& a :
       {std::string(" --out "), cfg2, std::string(" "), dir.file("nope.png")})
    cmd += a;
  const std::string err = test_support::runCommand(cmd + " 2>&1", &status);
  EXPECT_NE(WEXITSTATUS(status), 0);
  EXPECT_NE(err.find("nope.png"), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(cfg2));
}

}  // namespace
}  // namespace pingpose::colour_calib
