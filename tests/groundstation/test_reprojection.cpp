#include <gtest/gtest.h>

#include "pingpose/gs/reprojection.hpp"

namespace pingpose::gs {
namespace {

// The paper's hover pose facing the pattern: the pattern projects into the image, L M R S
// sorted by v (docs/frames.md), and scaling to a quarter-size thumbnail divides by 4.
TEST(Reprojection, HoverPoseSeesThePatternSortedByRow) {
  RigModel rig;
  protocol::StateMessage s;
  s.pose_valid = true;
  s.position_m = {1.6, 0.0, 0.8};
  s.rpy_rad = {0, 0, kPi};
  const ThumbnailOverlay full = computeOverlay(s, rig, 640, 480);
  ASSERT_TRUE(full.reprojected_valid);
  for (int i = 0; i < 4; ++i) {
    EXPECT_GT(full.reprojected_px[i].x(), 0);
    EXPECT_LT(full.reprojected_px[i].x(), 640);
    EXPECT_GT(full.reprojected_px[i].y(), 0);
    EXPECT_LT(full.reprojected_px[i].y(), 480);
  }
  EXPECT_LT(full.reprojected_px[0].y(), full.reprojected_px[1].y());
  EXPECT_LT(full.reprojected_px[1].y(), full.reprojected_px[2].y());
  EXPECT_LT(full.reprojected_px[2].y(), full.reprojected_px[3].y());
  const ThumbnailOverlay thumb = computeOverlay(s, rig, 160, 120);
  ASSERT_TRUE(thumb.reprojected_valid);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(thumb.reprojected_px[i].x(), (full.reprojected_px[i].x() + 0.5) / 4 - 0.5, 1e-9);
    EXPECT_NEAR(thumb.reprojected_px[i].y(), (full.reprojected_px[i].y() + 0.5) / 4 - 0.5, 1e-9);
  }
  EXPECT_FALSE(thumb.measured_valid);
}

// Reprojection agrees with the forward model used to make the marker pixels.
TEST(Reprojection, MatchesMeasuredPixelsOfTheSamePose) {
  RigModel rig;
  const Eigen::Isometry3d T_world_body = makeT_world_body({1.2, 0.3, 0.6}, 0.05, -0.03, 3.0);
  const Eigen::Isometry3d T_camera_world = (T_world_body * rig.mount.T_body_camera()).inverse();
  protocol::StateMessage s;
  s.pose_valid = true;
  s.markers_valid = true;
  s.position_m = {1.2, 0.3, 0.6};
  s.rpy_rad = {0.05, -0.03, 3.0};
  const auto world = rig.markersWorld();
  for (int i = 0; i < 4; ++i) {
    Eigen::Vector2d uv;
    ASSERT_TRUE(rig.camera.project(T_camera_world * world[i], &uv));
    s.markers_px[i] = {uv.x(), uv.y()};
  }
  const ThumbnailOverlay o = computeOverlay(s, rig, 320, 240);
  ASSERT_TRUE(o.measured_valid && o.reprojected_valid);
  for (int i = 0; i < 4; ++i) EXPECT_LT((o.measured_px[i] - o.reprojected_px[i]).norm(), 1e-9);
}

TEST(Reprojection, FacingAwayIsNotValid) {
  protocol::StateMessage s;
  s.pose_valid = true;
  s.position_m = {1.6, 0.0, 0.8};
  s.rpy_rad = {0, 0, 0};
  EXPECT_FALSE(computeOverlay(s, RigModel{}, 160, 120).reprojected_valid);
}

TEST(Reprojection, RigFromAgentConfig) {
  auto rig = rigFromAgentConfig(
      "mount: {position_body_m: [0.1, 0.0, 0.02], tilt_up_rad: 0.2}\n"
      "pattern: {file: '', origin_world_m: [0, 0, 1.5]}\n");
  ASSERT_TRUE(rig) << rig.error();
  EXPECT_DOUBLE_EQ(rig->mount.tilt_up_rad, 0.2);
  EXPECT_DOUBLE_EQ(rig->placement.origin_world_m.z(), 1.5);
  EXPECT_FALSE(rigFromAgentConfig("mount: {position_body_m: [1, 2]}\n"));
}

}  // namespace
}  // namespace pingpose::gs
