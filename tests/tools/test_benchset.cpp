// The benchmark set of ordinary images (onboard/tools/eval/benchset.hpp): reproducible by
// seed, every condition's frames as it promises, and the estimator's figures on a small
// subset. Uses opencv-doc's photographs (scripts/install-deps.sh installs the package).
#include <gtest/gtest.h>

#include <cmath>

#include "pingpose/eval/benchset.hpp"

namespace pingpose::eval {
namespace {

const std::vector<Photo>& photos() {
  static const std::vector<Photo> p = [] {
    auto r = loadPhotos(defaultPhotoPaths());
    EXPECT_TRUE(r) << r.error();
    return r ? r.value() : std::vector<Photo>{};
  }();
  return p;
}

const BenchCondition& condition(const std::string& name) {
  static const std::vector<BenchCondition> all = standardConditions();
  for (const BenchCondition& c : all)
    if (c.name == name) return c;
  ADD_FAILURE() << "no condition " << name;
  return all.front();
}

TEST(BenchSet, SameSeedSameFrameWhateverWasMadeBeforeOtherSeedOtherFrame) {
  ASSERT_FALSE(photos().empty());
  BenchSet a(photos(), 5), b(photos(), 5), c(photos(), 6);
  const BenchCondition& jpeg = condition("jpeg-80");
  for (int i = 0; i < 3; ++i) b.frame(condition("distractors"), i);
  const BenchFrame fa = a.frame(jpeg, 3), fb = b.frame(jpeg, 3), fc = c.frame(jpeg, 3);
  ASSERT_EQ(fa.image.size(), fb.image.size());
  EXPECT_EQ(cv::norm(fa.image, fb.image, cv::NORM_INF), 0.0);
  EXPECT_TRUE(fa.T_camera_pattern.isApprox(fb.T_camera_pattern, 0.0));
  EXPECT_GT(cv::norm(fa.image, fc.image, cv::NORM_L1), 0.0);
}

TEST(BenchSet, EveryConditionMakesWhatItSays) {
  ASSERT_FALSE(photos().empty());
  BenchSet set(photos(), 1);
  for (const BenchCondition& c : standardConditions()) {
    SCOPED_TRACE(c.name);
    const BenchFrame f = set.frame(c, 0);
    const CameraModel& cam = set.camera(c);
    ASSERT_EQ(f.image.cols, cam.width_px);
    ASSERT_EQ(f.image.rows, cam.height_px);
    EXPECT_EQ(f.format, c.effects.outputFormat());
    EXPECT_EQ(f.image.channels(), isBayer(f.format) ? 1 : 3);
    EXPECT_EQ(f.has_pattern, c.pattern);
    EXPECT_EQ(cam.hasDistortion(), c.distorted_lens);
    // Distance and off-axis angle within the condition's range, every ball in the image.
    const Eigen::Vector3d eye = f.T_camera_pattern.inverse().translation();
    EXPECT_GE(f.distance_m, c.distance_min_m);
    EXPECT_LE(f.distance_m, c.distance_max_m);
    EXPECT_NEAR(eye.norm(), f.distance_m, c.motion_blur ? 0.05 : 1e-9);
    EXPECT_LE(std::acos(eye.z() / eye.norm()), c.off_axis_max_rad + 0.02);
    for (const Eigen::Vector3d& m : set.pattern(c).markers_m) {
      Eigen::Vector2d uv;
      ASSERT_TRUE(cam.project(f.T_camera_pattern * m, &uv));
      EXPECT_GE(uv.x(), 0);
      EXPECT_LT(uv.x(), cam.width_px);
      EXPECT_GE(uv.y(), 0);
      EXPECT_LT(uv.y(), cam.height_px);
      // A lossless BGR frame shows an orange ball there (red over green over blue).
      if (c.name == "png") {
        const cv::Vec3b p =
            f.image.at<cv::Vec3b>(int(std::lround(uv.y())), int(std::lround(uv.x())));
        EXPECT_GT(p[2], 120);
        EXPECT_GT(p[2], p[1]);
        EXPECT_GT(p[1], p[0]);
      }
    }
  }
  EXPECT_EQ(set.pattern(condition("custom-pattern")).ball_diameter_m,
            customPattern().ball_diameter_m);
  // A pattern the estimator and the renderer accept (the renderer asserts it).
  EXPECT_FALSE(customPattern().validate()) << *customPattern().validate();
}

// The estimator on a few frames: lossless frames found and accurate (without the region
// limit, which this set's photographs often reach), photographs without the pattern give no
// pose.
TEST(BenchSet, SmallSubsetFoundAccurateAndNoFalsePositives) {
  ASSERT_FALSE(photos().empty());
  BenchSet set(photos(), 1);
  EstimatorConfig config;
  config.detector.max_regions = 100000;
  const ConditionReport png = runCondition(&set, condition("png"), config, 12);
  EXPECT_EQ(png.frames, 12);
  EXPECT_GE(png.found, 11);
  EXPECT_EQ(png.gross, 0);
  for (int k = 0; k < 3; ++k) EXPECT_LT(png.mean_error[k], 0.01) << k;
  for (int k = 3; k < 6; ++k) EXPECT_LT(png.mean_error[k], degToRad(0.5)) << k;
  EXPECT_GT(png.median_us, 0.0);
  const ConditionReport none = runCondition(&set, condition("no-pattern"), EstimatorConfig{}, 12);
  EXPECT_EQ(none.frames, 12);
  EXPECT_EQ(none.found, 0);
  EXPECT_EQ(none.false_positives, 0);
}

TEST(BenchSet, AMissingPhotographIsNamed) {
  const auto r = loadPhotos({"/nonexistent/wood.jpg"});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("/nonexistent/wood.jpg"), std::string::npos) << r.error();
}

}  // namespace
}  // namespace pingpose::eval
