#include <gtest/gtest.h>

#include "pingpose/common/transforms.hpp"

namespace pingpose {
namespace {

TEST(Transforms, WrapAngleHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrapAngle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrapAngle(-kPi), kPi);
  EXPECT_NEAR(wrapAngle(3 * kPi + 0.1), -kPi + 0.1, 1e-12);
  EXPECT_NEAR(wrapAngle(-0.2), -0.2, 1e-15);
  EXPECT_NEAR(wrapAngle(2 * kPi), 0.0, 1e-15);
}

TEST(Transforms, MountLooksForwardTiltedUp) {
  const Eigen::Isometry3d T = CameraMount{}.T_body_camera();
  const Eigen::Vector3d optical_axis_body = T.linear() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(optical_axis_body.x(), std::cos(degToRad(10)), 1e-12);
  EXPECT_NEAR(optical_axis_body.z(), std::sin(degToRad(10)), 1e-12);
  // Camera y is body -y whatever the tilt.
  EXPECT_TRUE((T.linear() * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d(0, -1, 0)));
  EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-12);
}

TEST(Transforms, FacingPatternSortsByImageV) {
  // Vehicle at the hover setpoint facing the pattern: pattern +y maps to image +v.
  const Eigen::Isometry3d T_world_body = makeT_world_body({1.6, 0, 0.8}, 0, 0, kPi);
  const Eigen::Isometry3d T_camera_pattern =
      (T_world_body * CameraMount{}.T_body_camera()).inverse() *
      PatternPlacement{}.T_world_pattern();
  const Eigen::Vector3d y_in_camera = T_camera_pattern.linear() * Eigen::Vector3d::UnitY();
  EXPECT_GT(y_in_camera.y(), 0.99);
  // The pattern is in front of the camera.
  EXPECT_GT(T_camera_pattern.translation().z(), 1.0);
}

TEST(Transforms, RollPitchYawRoundTrip) {
  const Eigen::Matrix3d R = fromRollPitchYaw(0.1, -0.2, 2.9);
  const Eigen::Vector3d rpy = rollPitchYaw(R);
  EXPECT_NEAR(rpy[0], 0.1, 1e-12);
  EXPECT_NEAR(rpy[1], -0.2, 1e-12);
  EXPECT_NEAR(rpy[2], 2.9, 1e-12);
}

}  // namespace
}  // namespace pingpose
