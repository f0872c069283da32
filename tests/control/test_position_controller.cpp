#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "pingpose/common/transforms.hpp"
#include "pingpose/control/position_controller.hpp"
#include "pingpose/sim/quadrotor.hpp"

namespace pingpose {
namespace {

constexpr double kDt = 1.0 / 60;

TEST(PositionControllerConfig, DefaultsValidateAndErrorsNameTheKey) {
  EXPECT_FALSE(PositionControllerConfig{}.validate());
  PositionControllerConfig c;
  c.pitch.kd = -1;
  ASSERT_TRUE(c.validate());
  EXPECT_NE(c.validate()->find("pitch.kd: must be >= 0"), std::string::npos);
  c = PositionControllerConfig{};
  c.thrust_max_n = 3.0;  // below the hover thrust
  ASSERT_TRUE(c.validate());
  EXPECT_NE(c.validate()->find("thrust_max_n"), std::string::npos);
}

// The sign test the whole loop depends on: a position error ahead, to the left, or above
// must accelerate the simulated vehicle towards it, whatever the heading.
TEST(PositionController, ErrorAheadLeftOrAboveAcceleratesTheSimulatorTowardsIt) {
  for (double yaw : {0.0, 0.5 * kPi, kPi, -2.0}) {
    const Eigen::Vector3d forward(std::cos(yaw), std::sin(yaw), 0);
    const Eigen::Vector3d left(-std::sin(yaw), std::cos(yaw), 0);
    for (const Eigen::Vector3d& dir : {forward, left, Eigen::Vector3d(0, 0, 1)}) {
      sim::Quadrotor q(sim::QuadrotorParams{}, sim::WindParams::calm(), 1);
      const Eigen::Vector3d start(1.0, -0.5, 1.0);
      q.reset(start, yaw);
      PositionController pc;
      const PositionSetpoint sp{start + 0.3 * dir, yaw};
      // The state estimate is the truth here (velocity included).
      for (int k = 0; k < 30; ++k)
        q.step(pc.update(q.state().T_world_body(), sp, kDt, q.state().velocity_world_m_s), kDt);
      const Eigen::Vector3d v = q.state().velocity_world_m_s;
      EXPECT_GT(v.dot(dir), 0.1) << "yaw " << yaw << " dir " << dir.transpose();
      // Across the error, horizontally: nothing; vertically a few cm/s while the tilt
      // compensation's extra thrust leads the tilt (motor lag).
      const Eigen::Vector3d across = v - v.dot(dir) * dir;
      EXPECT_LT(across.head<2>().norm(), 0.01) << "yaw " << yaw << " v " << v.transpose();
      EXPECT_LT(std::abs(across.z()), 0.08) << "yaw " << yaw << " v " << v.transpose();
    }
  }
}

TEST(PositionController, ZeroErrorGivesLevelHoverThrustCompensatedForTilt) {
  PositionController pc;
  const double hover = pc.config().hoverThrust_n();
  const Eigen::Vector3d p(1.6, 0, 0.8);
  VehicleCommand c = pc.update(makeT_world_body(p, 0, 0, kPi), {p, kPi}, kDt);
  EXPECT_TRUE(c.motors_on);
  EXPECT_DOUBLE_EQ(c.roll_rad, 0.0);
  EXPECT_DOUBLE_EQ(c.pitch_rad, 0.0);
  EXPECT_DOUBLE_EQ(c.yaw_rate_rad_s, 0.0);
  EXPECT_DOUBLE_EQ(c.thrust_n, hover);
  pc.reset();
  c = pc.update(makeT_world_body(p, 0.2, -0.1, kPi), {p, kPi}, kDt);
  EXPECT_NEAR(c.thrust_n, hover / (std::cos(0.2) * std::cos(-0.1)), 1e-9);
}

TEST(PositionController, CommandsStayWithinTheLimits) {
  PositionController pc;
  const auto& cfg = pc.config();
  const Eigen::Vector3d p(0, 0, 1);
  for (const Eigen::Vector3d& sp : {Eigen::Vector3d(50, -50, 40), Eigen::Vector3d(-50, 50, -40)}) {
    pc.reset();
    for (int k = 0; k < 100; ++k) {
      const VehicleCommand c = pc.update(makeT_world_body(p, 0, 0, 0.3), {sp, -2.5}, kDt);
      EXPECT_LE(std::abs(c.roll_rad), cfg.max_tilt_rad + 1e-12);
      EXPECT_LE(std::abs(c.pitch_rad), cfg.max_tilt_rad + 1e-12);
      EXPECT_LE(std::abs(c.yaw_rate_rad_s), cfg.max_yaw_rate_rad_s + 1e-12);
      EXPECT_GE(c.thrust_n, cfg.thrust_min_n);
      EXPECT_LE(c.thrust_n, cfg.thrust_max_n);
    }
    EXPECT_TRUE(pc.status().pitch.saturated);
    EXPECT_TRUE(pc.status().thrust.saturated);
  }
}

TEST(PositionController, YawErrorIsWrappedTheShortWay) {
  PositionController pc;
  const Eigen::Vector3d p(1.6, 0, 0.8);
  // Heading -pi + 0.1, target pi: turn clockwise (negative rate) by 0.1 rad.
  const VehicleCommand c = pc.update(makeT_world_body(p, 0, 0, -kPi + 0.1), {p, kPi}, kDt);
  EXPECT_LT(c.yaw_rate_rad_s, 0.0);
  EXPECT_NEAR(pc.status().yaw_error_rad, -0.1, 1e-9);
  EXPECT_NEAR(c.yaw_rate_rad_s, pc.config().yaw.kp * -0.1 + pc.status().yaw.i, 1e-9);
}

TEST(PositionController, TurningInPlaceCreatesNoFakeVelocity) {
  // With the state estimate's (zero) velocity, and with none.
  for (const auto& velocity : {std::optional<Eigen::Vector3d>(Eigen::Vector3d::Zero()),
                               std::optional<Eigen::Vector3d>()}) {
    PositionController pc;
    const Eigen::Vector3d p(1.6, 0.3, 0.8);
    double max_tilt_cmd = 0;
    for (int k = 0; k < 120; ++k) {
      const double yaw = wrapAngle(0.05 * k);
      const VehicleCommand c = pc.update(makeT_world_body(p, 0, 0, yaw), {p, yaw}, kDt, velocity);
      max_tilt_cmd = std::max({max_tilt_cmd, std::abs(c.roll_rad), std::abs(c.pitch_rad)});
    }
    EXPECT_LT(max_tilt_cmd, 1e-9) << (velocity ? "with" : "without") << " a velocity";
  }
}

TEST(PositionController, LiveGainChangeIsBumpless) {
  PositionController pc;
  const Eigen::Vector3d p(0, 0, 1);
  const PositionSetpoint sp{Eigen::Vector3d(0.05, 0, 1), 0};
  VehicleCommand c;
  for (int k = 0; k < 60; ++k) c = pc.update(makeT_world_body(p, 0, 0, 0), sp, kDt);
  PidGains g = pc.config().pitch;
  g.ki *= 5;
  pc.setGains(Axis::kPitch, g);
  const VehicleCommand after = pc.update(makeT_world_body(p, 0, 0, 0), sp, kDt);
  EXPECT_NEAR(after.pitch_rad - c.pitch_rad, g.ki * 0.05 * kDt, 1e-9);
  EXPECT_DOUBLE_EQ(pc.config().pitch.ki, g.ki);
  // The limits still come from the config, not from the gains passed in.
  EXPECT_DOUBLE_EQ(pc.pid(Axis::kPitch).gains().output_max, pc.config().max_tilt_rad);
}

TEST(PositionController, NonFinitePoseHoldsTheLastCommand) {
  PositionController pc;
  const Eigen::Vector3d p(0, 0, 1);
  const VehicleCommand c = pc.update(makeT_world_body(p, 0, 0, 0), {{0.1, 0.1, 1.1}, 0.2}, kDt);
  Eigen::Isometry3d bad = makeT_world_body(p, 0, 0, 0);
  bad.translation().x() = std::numeric_limits<double>::quiet_NaN();
  const VehicleCommand held = pc.update(bad, {{0.1, 0.1, 1.1}, 0.2}, kDt);
  EXPECT_DOUBLE_EQ(held.pitch_rad, c.pitch_rad);
  EXPECT_DOUBLE_EQ(held.thrust_n, c.thrust_n);
  EXPECT_EQ(pc.status().pitch.rejected_inputs, 1);
}

}  // namespace
}  // namespace pingpose
