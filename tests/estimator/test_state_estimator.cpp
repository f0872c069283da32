#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pingpose/common/transforms.hpp"
#include "pingpose/estimator/state_estimator.hpp"

namespace pingpose {
namespace {

PoseMeasurement seen(double exposure_s, const Eigen::Vector3d& p, double yaw = 3.0) {
  PoseMeasurement m;
  m.found = true;
  m.exposure_time_s = exposure_s;
  m.T_world_body = makeT_world_body(p, 0, 0, yaw);
  m.confidence = 0.9;
  return m;
}

PoseMeasurement unseen(double exposure_s) {
  PoseMeasurement m;
  m.exposure_time_s = exposure_s;
  return m;
}

// With the filter on, the stage is the filter predicted to the tick's time: the same pose,
// velocity and gate decisions as PoseFilter driven by hand, plus the covariance and age.
TEST(StateEstimator, WithTheFilterIsThePoseFilterPredictedToTheTick) {
  StateEstimator stage;
  PoseFilter reference;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.005);
  const double latency_s = 1.0 / 60;
  for (int i = 0; i < 300; ++i) {
    const double exposure = i / 60.0, now = exposure + latency_s;
    Eigen::Vector3d p(1.6 + 0.2 * exposure + noise(rng), noise(rng), 0.8 + noise(rng));
    if (i == 150) p.x() += 0.5;  // one jump: the gate refuses it
    const PoseMeasurement m = seen(exposure, p);
    const StateEstimate& s = stage.update(now, m, std::nullopt);
    const bool accepted = reference.update(exposure, m.T_world_body);
    const FilteredPose fp = reference.predict(now);
    ASSERT_EQ(stage.accepted(), accepted) << i;
    ASSERT_EQ(s.valid, accepted && fp.valid) << i;
    ASSERT_TRUE(s.T_world_body.isApprox(fp.T_world_body, 0)) << i;
    ASSERT_TRUE(s.velocity_world_m_s.has_value());
    ASSERT_EQ(*s.velocity_world_m_s, fp.velocity_world_m_s) << i;
    EXPECT_DOUBLE_EQ(s.confidence, 0.9);
    if (accepted) {
      EXPECT_NEAR(s.age_s, latency_s, 1e-12);
    }
    EXPECT_TRUE((s.position_var_m2.array() > 0).all());
    EXPECT_TRUE((s.velocity_var_m2_s2.array() > 0).all());
    EXPECT_GT(s.yaw_var_rad2, 0);
  }
  // The variance grows with the prediction horizon: a pose gap.
  const double var_now = stage.last().position_var_m2.x();
  const StateEstimate& later = stage.update(300 / 60.0 + 0.2, unseen(300 / 60.0), std::nullopt);
  EXPECT_FALSE(later.valid);
  EXPECT_GT(later.position_var_m2.x(), var_now);
  EXPECT_NEAR(later.age_s, 0.2 + 1.0 / 60, 1e-9);
}

// Filter off: the pose passes through and the velocity is the differenced position,
// low-passed; none on the first pose and after a gap longer than max_difference_gap_s.
TEST(StateEstimator, WithoutTheFilterDifferencesAndLowPassesThePosition) {
  StateEstimatorConfig c;
  c.filter.enabled = false;
  StateEstimator stage(c);
  const Eigen::Vector3d v(0.4, -0.1, 0.2);
  const StateEstimate& first = stage.update(0.0, seen(0.0, {1.6, 0, 0.8}), std::nullopt);
  EXPECT_TRUE(first.valid);
  EXPECT_FALSE(first.velocity_world_m_s.has_value());
  for (int i = 1; i <= 120; ++i) {
    const double t = i / 60.0;
    stage.update(t, seen(t, Eigen::Vector3d(1.6, 0, 0.8) + v * t), std::nullopt);
  }
  ASSERT_TRUE(stage.last().velocity_world_m_s.has_value());
  // Constant velocity: every difference is v, so the low-pass holds it exactly.
  EXPECT_LT((*stage.last().velocity_world_m_s - v).norm(), 1e-9);
  EXPECT_TRUE(stage.last().T_world_body.translation().isApprox(
      Eigen::Vector3d(1.6, 0, 0.8) + v * 2.0, 1e-12));
  // A step of 6 mm in one frame: the low-pass (5 Hz) passes 1 - exp(-2 pi 5 / 60) of it.
  const double t = 121 / 60.0;
  stage.update(t, seen(t, Eigen::Vector3d(1.6, 0, 0.8) + v * t + Eigen::Vector3d(0.006, 0, 0)),
               std::nullopt);
  const double alpha = 1.0 - std::exp(-2.0 * M_PI * 5.0 / 60.0);
  EXPECT_NEAR(stage.last().velocity_world_m_s->x(), v.x() + alpha * 0.006 * 60.0, 1e-9);
  // A gap longer than max_difference_gap_s (0.2 s) restarts the velocity.
  stage.update(t + 0.1, unseen(t + 0.1), std::nullopt);
  stage.update(t + 0.3, seen(t + 0.3, {2, 0, 1}), std::nullopt);
  EXPECT_FALSE(stage.last().velocity_world_m_s.has_value());
}

// The inertial vertical speed: the state's while there is a pose, then dead-reckoned over
// the measured tick intervals (irregular here, as a live camera's are).
TEST(StateEstimator, InertialVerticalSpeedIntegratesOverTheMeasuredIntervals) {
  StateEstimator stage;
  const Eigen::Vector3d up(0, 0, -2.0);  // m/s^2 in W
  for (int i = 0; i < 60; ++i) {
    const double t = i / 60.0;
    stage.update(t, seen(t, {1.6, 0, 0.8}), up);
  }
  ASSERT_TRUE(stage.last().inertial_vertical_velocity_m_s.has_value());
  const double vz0 = *stage.last().inertial_vertical_velocity_m_s;
  EXPECT_NEAR(vz0, stage.last().velocity_world_m_s->z(), 1e-12);
  double t = 59 / 60.0, elapsed = 0;
  for (int i = 0; i < 20; ++i) {
    const double dt = (i % 2) ? 0.005 : 0.03;
    t += dt;
    elapsed += dt;
    stage.update(t, unseen(t), up);
  }
  EXPECT_NEAR(*stage.last().inertial_vertical_velocity_m_s, vz0 - 2.0 * elapsed, 1e-9);
  // Without acceleration from the vehicle there is no inertial speed.
  stage.update(t + 0.01, unseen(t + 0.01), std::nullopt);
  EXPECT_FALSE(stage.last().inertial_vertical_velocity_m_s.has_value());
}

TEST(StateEstimator, ResetForgetsPoseVelocityAndInertialSpeed) {
  StateEstimator stage;
  for (int i = 0; i < 30; ++i)
    stage.update(i / 60.0, seen(i / 60.0, {1.6, 0, 0.8}), Eigen::Vector3d::Zero());
  stage.reset();
  const StateEstimate& s = stage.update(1.0, unseen(1.0), Eigen::Vector3d::Zero());
  EXPECT_FALSE(s.valid);
  EXPECT_FALSE(s.inertial_vertical_velocity_m_s.has_value());
  EXPECT_TRUE(std::isinf(s.age_s));
}

}  // namespace
}  // namespace pingpose
