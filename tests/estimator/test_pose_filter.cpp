#include <gtest/gtest.h>

#include <random>

#include "pingpose/common/transforms.hpp"
#include "pingpose/estimator/pose_filter.hpp"

namespace pingpose {
namespace {

Eigen::Isometry3d at(const Eigen::Vector3d& p, double yaw) {
  return makeT_world_body(p, 0, 0, yaw);
}

TEST(PoseFilter, TracksConstantVelocityAndSmoothsNoise) {
  PoseFilter f;
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 0.006);
  const Eigen::Vector3d v(0.3, -0.2, 0.1);
  double raw_err = 0, filt_err = 0;
  int n = 0;
  for (int i = 0; i < 600; ++i) {
    const double t = i / 60.0;
    const Eigen::Vector3d truth = Eigen::Vector3d(1.6, 0, 0.8) + v * t;
    // z, y, x: the order of function arguments is unspecified (GCC: last to first on x86-64, first
    // to last on aarch64), and this is the x86-64 order.
    const double nz = noise(rng), ny = noise(rng), nx = noise(rng);
    const Eigen::Vector3d meas = truth + Eigen::Vector3d(nx, ny, nz);
    f.update(t, at(meas, 3.0));
    if (i > 120) {
      raw_err += (meas - truth).norm();
      filt_err += (f.predict(t).T_world_body.translation() - truth).norm();
      ++n;
    }
  }
  EXPECT_LT(filt_err / n, 0.6 * raw_err / n);
  EXPECT_NEAR(f.predict(10.0).velocity_world_m_s.x(), 0.3, 0.05);
  EXPECT_NEAR(f.predict(10.0).velocity_world_m_s.y(), -0.2, 0.05);
  // Prediction extrapolates with the velocity.
  const double t_last = 599 / 60.0;
  const Eigen::Vector3d ahead = f.predict(t_last + 0.02).T_world_body.translation() -
                                f.predict(t_last).T_world_body.translation();
  EXPECT_NEAR(ahead.x(), 0.3 * 0.02, 0.002);
}

TEST(PoseFilter, GateRefusesASingleJumpThenRestartsOnPersistentOnes) {
  PoseFilter f;
  for (int i = 0; i < 60; ++i) ASSERT_TRUE(f.update(i / 60.0, at({1.6, 0, 0.8}, 3.0)));
  // A one-frame flip of 20 cm is refused.
  EXPECT_FALSE(f.update(1.0, at({1.6, 0.2, 0.9}, 3.0)));
  EXPECT_TRUE(f.update(1.0 + 1 / 60.0, at({1.6, 0, 0.8}, 3.0)));
  EXPECT_NEAR(f.predict(1.0 + 1 / 60.0).T_world_body.translation().y(), 0.0, 1e-3);
  // A real move (the estimates agree with each other) is taken after max_refused frames.
  bool accepted = false;
  int refused = 0;
  for (int i = 0; i < 6 && !accepted; ++i) {
    accepted = f.update(1.1 + i / 60.0, at({1.6, 0.5, 0.8}, 3.0));
    refused += !accepted;
  }
  EXPECT_TRUE(accepted);
  EXPECT_EQ(refused, PoseFilterConfig{}.max_refused);
  EXPECT_NEAR(f.predict(1.2).T_world_body.translation().y(), 0.5, 1e-3);
}

TEST(PoseFilter, YawWrapsAtPi) {
  PoseFilter f;
  for (int i = 0; i < 120; ++i) {
    const double yaw = wrapAngle(kPi - 0.3 + 0.6 * i / 120.0);  // crosses +-pi
    f.update(i / 60.0, at({1.6, 0, 0.8}, yaw));
  }
  const double yaw = rollPitchYaw(f.predict(119 / 60.0).T_world_body.linear())[2];
  EXPECT_NEAR(wrapAngle(yaw - wrapAngle(kPi + 0.3 - 0.6 / 120)), 0.0, 0.01);
  EXPECT_GT(f.predict(119 / 60.0).yaw_rate_rad_s, 0.2);
}

TEST(PoseFilter, InvalidAfterAGapAndIgnoresNonFinite) {
  PoseFilter f;
  EXPECT_FALSE(f.predict(0.0).valid);
  f.update(0.0, at({1, 0, 1}, 0));
  EXPECT_TRUE(f.predict(0.1).valid);
  EXPECT_FALSE(f.predict(1.0).valid);
  Eigen::Isometry3d bad = at({1, 0, 1}, 0);
  bad.translation().x() = std::nan("");
  EXPECT_FALSE(f.update(0.1, bad));
}

}  // namespace
}  // namespace pingpose
