#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "pingpose/common/camera.hpp"

namespace pingpose {
namespace {

std::string dataPath(const std::string& name) {
  return std::string(PINGPOSE_TEST_DATA_DIR) + "/" + name;
}

std::string writeTemp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("pingpose_test_" + name);
  std::ofstream(p) << text;
  return p.string();
}

TEST(Camera, DefaultMatchesConventions) {
  const CameraModel c = CameraModel::defaultVga();
  EXPECT_NEAR(c.fx_px, 320.0 / std::tan(24.0 * M_PI / 180.0), 1e-9);
  EXPECT_DOUBLE_EQ(c.cx_px, 319.5);
  EXPECT_DOUBLE_EQ(c.cy_px, 239.5);
  EXPECT_FALSE(c.validate().has_value());
}

TEST(Camera, ReadsOpenCvFileStorageYaml) {
  auto c = loadCameraFile(dataPath("opencv_calibration.yaml"));
  ASSERT_TRUE(c.ok()) << c.error();
  EXPECT_EQ(c->width_px, 640);
  EXPECT_NEAR(c->fx_px, 712.34567890123456, 1e-9);
  EXPECT_NEAR(c->fy_px, 713.34567890123456, 1e-9);
  EXPECT_NEAR(c->cy_px, 241.5, 1e-12);
  EXPECT_EQ(c->num_distortion, 5);
  EXPECT_NEAR(c->distortion[4], -0.01, 1e-15);
}

TEST(Camera, ReadsRosCameraInfoYaml) {
  auto c = loadCameraFile(dataPath("ros_camera_info.yaml"));
  ASSERT_TRUE(c.ok()) << c.error();
  EXPECT_EQ(c->width_px, 752);
  EXPECT_NEAR(c->cx_px, 375.2, 1e-12);
  EXPECT_NEAR(c->distortion[0], -0.28, 1e-15);
}

TEST(Camera, DefaultResourceFileLoads) {
  auto c = loadCameraFile(std::string(PINGPOSE_RESOURCE_DIR) + "/cameras/default-vga.yaml");
  ASSERT_TRUE(c.ok()) << c.error();
  EXPECT_NEAR(c->fx_px, CameraModel::defaultVga().fx_px, 1e-3);
}

TEST(Camera, ErrorsNameFileAndKey) {
  auto missing = loadCameraFile("/nonexistent/cam.yaml");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().find("/nonexistent/cam.yaml"), std::string::npos);

  const std::string p = writeTemp("nok.yaml", "image_width: 640\nimage_height: 480\n");
  auto nok = loadCameraFile(p);
  ASSERT_FALSE(nok.ok());
  EXPECT_NE(nok.error().find("camera_matrix"), std::string::npos) << nok.error();
  EXPECT_NE(nok.error().find(p), std::string::npos);

  const std::string bad = writeTemp(
      "badk.yaml", "image_width: 640\nimage_height: 480\ncamera_matrix:\n  data: [1, 2, 3]\n");
  auto badk = loadCameraFile(bad);
  ASSERT_FALSE(badk.ok());
  EXPECT_NE(badk.error().find("camera_matrix.data"), std::string::npos) << badk.error();

  const std::string neg = writeTemp(
      "neg.yaml",
      "image_width: -5\nimage_height: 480\ncamera_matrix:\n  data: [700,0,320,0,700,240,0,0,1]\n");
  auto n = loadCameraFile(neg);
  ASSERT_FALSE(n.ok());
  EXPECT_NE(n.error().find("image_width"), std::string::npos) << n.error();

  const std::string syntax = writeTemp("syntax.yaml", "image_width: [640\n");
  EXPECT_FALSE(loadCameraFile(syntax).ok());
}

TEST(Camera, UndistortInvertsDistort) {
  auto c = loadCameraFile(dataPath("ros_camera_info.yaml"));
  ASSERT_TRUE(c.ok());
  for (double u = 0; u < 752; u += 47) {
    for (double v = 0; v < 480; v += 31) {
      const Eigen::Vector2d uv(u, v);
      const Eigen::Vector2d xy = c->undistortPixel(uv);
      const Eigen::Vector2d back = c->distortNormalized(xy);
      EXPECT_LT((back - uv).norm(), 1e-6) << u << "," << v;
    }
  }
}

TEST(Camera, ProjectAndBearingAgree) {
  auto c = loadCameraFile(dataPath("opencv_calibration.yaml"));
  ASSERT_TRUE(c.ok());
  const Eigen::Vector3d p(0.3, -0.2, 1.7);
  Eigen::Vector2d uv;
  ASSERT_TRUE(c->project(p, &uv));
  EXPECT_LT((c->bearing(uv) - p.normalized()).norm(), 1e-9);
  EXPECT_FALSE(c->project(Eigen::Vector3d(0, 0, -1), &uv));
}

}  // namespace
}  // namespace pingpose
