// The pingpose-estimate command-line contract (docs/estimate-tool.md), run as a process.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "pingpose/sim/renderer.hpp"

namespace pingpose {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int status = -1;
  std::string out, err;
};

// A directory of this test's own: ctest runs the tests of this file as parallel processes,
// and a shared one let them read each other's half-written images and stderr.
fs::path testDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return fs::temp_directory_path() /
         ("pingpose_cli_" + std::string(info->name()) + "_" + std::to_string(getpid()));
}

CliRun run(const std::string& args) {
  const fs::path dir = testDir();
  fs::create_directories(dir);
  const std::string err_path = (dir / "stderr.txt").string();
  const std::string cmd = std::string(PINGPOSE_ESTIMATE_BIN) + " " + args + " 2>" + err_path;
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  std::ifstream e(err_path);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  return r;
}

class EstimateCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testDir();
    fs::create_directories(dir_);
    camera_ = std::string(PINGPOSE_RESOURCE_DIR) + "/cameras/default-vga.yaml";
    sim::Renderer r(CameraModel::defaultVga(), Pattern{}, sim::RenderConfig{});
    cv::Mat img;
    r.render(sim::cameraFromVehicle(makeT_world_body({1.6, 0.1, 0.8}, 0, 0, kPi)), 1, &img,
             &truth_);
    raw_ = (dir_ / "hover_rggb.png").string();
    cv::imwrite(raw_, img);
    sim::RenderConfig bgr_config;
    bgr_config.format = PixelFormat::kBgr;
    sim::Renderer rb(CameraModel::defaultVga(), Pattern{}, bgr_config);
    rb.render(sim::cameraFromVehicle(makeT_world_body({1.6, 0.1, 0.8}, 0, 0, kPi)), 1, &img,
              &truth_);
    bgr_ = (dir_ / "hover_bgr.png").string();
    cv::imwrite(bgr_, img);
    black_ = (dir_ / "black.png").string();
    cv::imwrite(black_, cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)));
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path dir_;
  std::string camera_, raw_, bgr_, black_;
  sim::RenderTruth truth_;
};

TEST_F(EstimateCli, OneJsonLinePerImageWithTheContractFields) {
  const CliRun r = run("--camera " + camera_ + " " + raw_ + " " + bgr_ + " " + black_);
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  std::vector<std::string> all;
  while (std::getline(lines, line)) all.push_back(line);
  ASSERT_EQ(all.size(), 3u) << r.out;
  for (const char* key :
       {"\"image\":", "\"found\":", "\"confidence\":", "\"position\":", "\"quaternion\":",
        "\"markers\":", "\"reprojection_error_px\":", "\"time_us\":"}) {
    EXPECT_NE(all[0].find(key), std::string::npos) << key << " in " << all[0];
  }
  EXPECT_NE(all[0].find("\"found\":true"), std::string::npos) << all[0];
  EXPECT_NE(all[1].find("\"found\":true"), std::string::npos) << all[1];
  EXPECT_NE(all[2].find("\"found\":false"), std::string::npos) << all[2];
  EXPECT_NE(all[2].find("\"reason\":"), std::string::npos) << all[2];
  // The camera's position in the pattern frame: 1.6 m out along z_P, near the LR line.
  double x, y, z;
  const auto pos = all[0].find("\"position\":[");
  ASSERT_EQ(std::sscanf(all[0].c_str() + pos, "\"position\":[%lf,%lf,%lf]", &x, &y, &z), 3);
  // The camera sits 6 cm in front of the body origin, which faces the pattern.
  EXPECT_NEAR(z, 1.6 - 0.06, 0.01);
}

TEST_F(EstimateCli, PaperModeAndOtherBayerOrderAccepted) {
  const CliRun r = run("--camera " + camera_ + " --mode paper --bayer rggb " + raw_);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"found\":true"), std::string::npos);
  const CliRun wrong = run("--camera " + camera_ + " --bayer gbrg " + raw_);
  EXPECT_EQ(wrong.status, 0);
  EXPECT_NE(wrong.out.find("\"found\":false"), std::string::npos);
}

TEST_F(EstimateCli, UnreadableImageExitsTwoNamingTheFile) {
  const std::string bogus = (dir_ / "not_an_image.png").string();
  std::ofstream(bogus) << "garbage";
  const CliRun r = run("--camera " + camera_ + " " + bogus);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(bogus), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST_F(EstimateCli, InvalidCameraOrPatternFileExitsTwoNamingTheFile) {
  const std::string cam = (dir_ / "bad_camera.yaml").string();
  std::ofstream(cam) << "image_width: 640\n";
  CliRun r = run("--camera " + cam + " " + raw_);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(cam), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("image_height"), std::string::npos) << r.err;

  const std::string pat = (dir_ / "bad_pattern.yaml").string();
  std::ofstream(pat) << "ball_diameter: 0.04\nmarkers:\n  L: [0, -0.2, 0]\n";
  r = run("--camera " + camera_ + " --pattern " + pat + " " + raw_);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(pat), std::string::npos) << r.err;
}

TEST_F(EstimateCli, WithoutACameraTheDefaultRigIsUsedAndSaidOnStderr) {
  const CliRun r = run(raw_);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"found\":true"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("no --camera given: using the default rig (640x480"), std::string::npos)
      << r.err;
  // The same pose as with the default rig's calibration file (which rounds fx to 0.1 mpx).
  const CliRun with_file = run("--camera " + camera_ + " " + raw_);
  const auto position = [](const std::string& out) {
    std::array<double, 3> p{};
    const char* at = out.c_str() + out.find("\"position\":[");
    EXPECT_EQ(std::sscanf(at, "\"position\":[%lf,%lf,%lf]", &p[0], &p[1], &p[2]), 3) << out;
    return p;
  };
  const auto a = position(r.out), b = position(with_file.out);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], 1e-6);
}

TEST_F(EstimateCli, AMissingImageGivesOurLineOnlyNotOpenCvsWarning) {
  const std::string missing = (dir_ / "no_such_frame.png").string();
  const CliRun r = run("--camera " + camera_ + " " + missing);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("imread_"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST_F(EstimateCli, BadArgumentsExitTwo) {
  EXPECT_EQ(run("").status, 2);
  EXPECT_EQ(run("--camera " + camera_).status, 2);
  EXPECT_EQ(run("--camera " + camera_ + " --bayer xyz " + raw_).status, 2);
  EXPECT_EQ(run("--camera " + camera_ + " --mode fast " + raw_).status, 2);
}

}  // namespace
}  // namespace pingpose
