// pingpose-render's frames and truth, run as processes: pingpose-estimate finds the pose the
// truth gives, and pingpose-calibrate-camera gives back the camera the boards were rendered
// with (docs/render-tool.md, docs/calibration.md).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "pingpose/common/camera.hpp"
#include "temp_dir.hpp"

namespace pingpose {
namespace {

// " DIR/PREFIX_0000.png DIR/PREFIX_0001.png ..." for the first n files pingpose-render wrote.
std::string files(const test_support::TempDir& dir, const char* prefix, int n) {
  std::string out;
  char name[64];
  for (int k = 0; k < n; ++k) {
    std::snprintf(name, sizeof name, "%s_%04d.png", prefix, k);
    out += " ";
    out += dir.file(name);
  }
  return out;
}

std::array<double, 3> positionIn(const std::string& line) {
  std::array<double, 3> p{};
  const auto at = line.find("\"position\":[");
  EXPECT_NE(at, std::string::npos) << line;
  if (at != std::string::npos) {
    EXPECT_EQ(std::sscanf(line.c_str() + at, "\"position\":[%lf,%lf,%lf]", &p[0], &p[1], &p[2]), 3);
  }
  return p;
}

TEST(RenderCli, EstimateFindsThePoseTheTruthGives) {
  test_support::TempDir dir("render-cli");
  int st = 0;
  test_support::runCommand(std::string(PINGPOSE_RENDER_BIN) + " --out " + dir.path().string() +
                               " --count 3 --seed 7 2>/dev/null",
                           &st);
  ASSERT_EQ(WEXITSTATUS(st), 0);
  const std::string images = files(dir, "frame", 3);
  const std::string out = test_support::runCommand(
      std::string(PINGPOSE_ESTIMATE_BIN) + " --camera " + dir.file("camera.yaml") + images, &st);
  ASSERT_EQ(WEXITSTATUS(st), 0) << out;
  std::ifstream truth(dir.file("truth.jsonl"));
  std::istringstream est(out);
  std::string t, e;
  int n = 0;
  while (std::getline(truth, t) && std::getline(est, e)) {
    EXPECT_NE(e.find("\"found\":true"), std::string::npos) << e;
    const auto a = positionIn(t), b = positionIn(e);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], 0.03) << t << "\n" << e;
    ++n;
  }
  EXPECT_EQ(n, 3);
}

TEST(RenderCli, CalibrationGivesBackTheRenderedCamera) {
  test_support::TempDir dir("render-board");
  int st = 0;
  const std::string camera =
      std::string(PINGPOSE_SOURCE_DIR) + "/tests/data/opencv_calibration.yaml";
  test_support::runCommand(std::string(PINGPOSE_RENDER_BIN) + " --out " + dir.path().string() +
                               " --count 8 --board chessboard:8x6:0.025 --camera " + camera +
                               " 2>/dev/null",
                           &st);
  ASSERT_EQ(WEXITSTATUS(st), 0);
  const std::string images = files(dir, "board", 8);
  const std::string out = test_support::runCommand(
      std::string(PINGPOSE_CALIBRATE_BIN) + " --board chessboard:8x6:0.025 --out " +
          dir.file("cv.yaml") + " --ros " + dir.file("ros.yaml") + images + " 2>/dev/null",
      &st);
  ASSERT_EQ(WEXITSTATUS(st), 0) << out;
  EXPECT_NE(out.find("\"views\":8"), std::string::npos) << out;
  const auto truth = loadCameraFile(camera);
  ASSERT_TRUE(truth);
  for (const char* name : {"cv.yaml", "ros.yaml"}) {
    const auto got = loadCameraFile(dir.file(name));
    ASSERT_TRUE(got) << got.error();
    EXPECT_NEAR(got->fx_px, truth->fx_px, 0.005 * truth->fx_px) << name;
    EXPECT_NEAR(got->fy_px, truth->fy_px, 0.005 * truth->fy_px) << name;
    EXPECT_NEAR(got->cx_px, truth->cx_px, 2.0) << name;
    EXPECT_NEAR(got->cy_px, truth->cy_px, 2.0) << name;
  }
}

}  // namespace
}  // namespace pingpose
