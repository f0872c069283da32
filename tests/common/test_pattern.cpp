#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "pingpose/common/pattern.hpp"

namespace pingpose {
namespace {

std::string writeTemp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("pingpose_test_" + name);
  std::ofstream(p) << text;
  return p.string();
}

std::string patternYaml(const std::string& L, const std::string& M, const std::string& R,
                        const std::string& S) {
  return "ball_diameter: 0.040\nmarkers:\n  L: " + L + "\n  M: " + M + "\n  R: " + R +
         "\n  S: " + S + "\n";
}

TEST(Pattern, DefaultFileLoadsAndIsCanonical) {
  auto p = loadPatternFile(defaultPatternPath());
  ASSERT_TRUE(p.ok()) << p.error();
  EXPECT_TRUE(p->T_pattern_canonical().isApprox(Eigen::Isometry3d::Identity()));
  const auto order = p->sortOrder();
  EXPECT_EQ(order[0], 0);
  EXPECT_EQ(order[1], 1);
  EXPECT_EQ(order[2], 2);
  EXPECT_EQ(order[3], 3);
}

TEST(Pattern, MissingMarkerNamesKey) {
  const auto f = writeTemp(
      "p1.yaml",
      "ball_diameter: 0.04\nmarkers:\n  L: [0, -0.2, 0]\n  M: [0.15, 0, 0]\n  R: [0, 0.2, 0]\n");
  auto p = loadPatternFile(f);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().find("'S'"), std::string::npos) << p.error();
  EXPECT_NE(p.error().find(f), std::string::npos);
}

TEST(Pattern, NotThreeNumbers) {
  auto p = loadPatternFile(writeTemp(
      "p2.yaml", patternYaml("[0, -0.2]", "[0.15, 0, 0]", "[0, 0.2, 0]", "[0.15, 0.3, 0]")));
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().find("markers.L"), std::string::npos) << p.error();
  auto q = loadPatternFile(writeTemp(
      "p2b.yaml", patternYaml("[0, -0.2, x]", "[0.15, 0, 0]", "[0, 0.2, 0]", "[0.15, 0.3, 0]")));
  ASSERT_FALSE(q.ok());
  EXPECT_NE(q.error().find("'L'"), std::string::npos) << q.error();
}

// Balls off the board are allowed (resources/patterns/post-m.yaml), up to |LR| off the plane
// of L, M, R; beyond, the error names S.
TEST(Pattern, BallsOffTheBoard) {
  auto p = loadPatternFile(writeTemp(
      "p3.yaml", patternYaml("[0, -0.2, 0]", "[0.15, 0, 0]", "[0, 0.2, 0]", "[0.15, 0.3, 0.45]")));
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().find("markers.S"), std::string::npos) << p.error();
  EXPECT_NE(p.error().find("off the plane"), std::string::npos) << p.error();
  auto post = loadPatternFile(resourceDir() + "/patterns/post-m.yaml");
  ASSERT_TRUE(post.ok()) << post.error();
  EXPECT_DOUBLE_EQ(post.value().marker(MarkerId::M).z(), 0.20);
}

TEST(Pattern, MOffBisector) {
  auto p = loadPatternFile(writeTemp(
      "p4.yaml", patternYaml("[0, -0.2, 0]", "[0.15, 0.03, 0]", "[0, 0.2, 0]", "[0.15, 0.3, 0]")));
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().find("bisector"), std::string::npos) << p.error();
}

TEST(Pattern, AmbiguousSortOrder) {
  auto p = loadPatternFile(writeTemp(
      "p5.yaml", patternYaml("[0, -0.2, 0]", "[0.15, 0, 0]", "[0, 0.2, 0]", "[0.15, 0.21, 0]")));
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().find("ambiguous"), std::string::npos) << p.error();
}

TEST(Pattern, GeneralPlacementHasCanonicalFrame) {
  // The default pattern, rotated and shifted: still valid, canonical frame recovers it.
  Pattern p;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  T.translation() = Eigen::Vector3d(0.5, -0.1, 2.0);
  const Pattern def;
  for (int i = 0; i < 4; ++i) p.markers_m[i] = T * def.markers_m[i];
  EXPECT_FALSE(p.validate().has_value());
  EXPECT_TRUE(p.T_pattern_canonical().isApprox(T, 1e-12));
}

}  // namespace
}  // namespace pingpose
