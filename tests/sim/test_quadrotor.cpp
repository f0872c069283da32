#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "pingpose/common/transforms.hpp"
#include "pingpose/sim/quadrotor.hpp"

namespace pingpose::sim {
namespace {

VehicleCommand hoverCommand(const Quadrotor& q) {
  VehicleCommand c;
  c.motors_on = true;
  c.thrust_n = q.hoverThrust_n();
  return c;
}

double rollOf(const VehicleState& s) {
  return rollPitchYaw(s.q_world_body.toRotationMatrix()).x();
}

TEST(QuadrotorParams, DefaultsValidateAndErrorsNameTheKey) {
  EXPECT_FALSE(QuadrotorParams{}.validate());
  QuadrotorParams p;
  p.mass_kg = 0;
  ASSERT_TRUE(p.validate());
  EXPECT_NE(p.validate()->find("mass_kg: must be > 0"), std::string::npos);
  p = QuadrotorParams{};
  p.integration_rate_hz = 100;
  ASSERT_TRUE(p.validate());
  EXPECT_NE(p.validate()->find("integration_rate_hz: must be >= 500"), std::string::npos);
}

TEST(Quadrotor, FreeFallMatchesGravityAfterTheMotorsSpinDown) {
  QuadrotorParams p;
  p.drag_body_n_s_m.setZero();
  Quadrotor q(p, WindParams::calm(), 1);
  q.reset({0, 0, 100}, 0.3);  // starts in trimmed hover
  VehicleCommand off;         // motors off
  q.step(off, 1.0);
  // Thrust decays as hover * exp(-t / tau_down): it adds g * tau_down of upward speed.
  const double expected_vz = -p.gravity_m_s2 * (1.0 - p.motor_tau_down_s);
  EXPECT_NEAR(q.state().velocity_world_m_s.z(), expected_vz, 1e-3);
  EXPECT_NEAR(q.state().velocity_world_m_s.head<2>().norm(), 0.0, 1e-9);
  EXPECT_LT(q.state().motor_thrust_n[0], 1e-10);
  EXPECT_FALSE(q.state().on_ground);
}

TEST(Quadrotor, HoverThrustWithoutWindStaysPut) {
  Quadrotor q(QuadrotorParams{}, WindParams::calm(), 1);
  const Eigen::Vector3d start(1.6, 0.0, 0.8);
  q.reset(start, kPi);
  for (int k = 0; k < 600; ++k) q.step(hoverCommand(q), 1.0 / 60);
  EXPECT_NEAR(q.state().time_s, 10.0, 1e-9);
  EXPECT_LT((q.state().position_world_m - start).norm(), 1e-6);
  EXPECT_LT(q.state().velocity_world_m_s.norm(), 1e-6);
  EXPECT_LT(q.state().tilt_rad(), 1e-6);
}

TEST(Quadrotor, MotorsSpinUpFasterThanTheySlowDown) {
  Quadrotor q(QuadrotorParams{}, WindParams::calm(), 1);
  auto timeTo63 = [&](double from_n, double to_n) {
    q.reset({0, 0, 50}, 0);
    VehicleCommand c = hoverCommand(q);
    c.thrust_n = 4 * from_n;
    q.step(c, 0.5);  // settle at from_n
    c.thrust_n = 4 * to_n;
    const double target = from_n + 0.632 * (to_n - from_n);
    for (int k = 1; k <= 1000; ++k) {
      q.step(c, 0.0001);
      const double m = q.state().motor_thrust_n[0];
      if ((to_n > from_n && m >= target) || (to_n < from_n && m <= target)) return k * 0.0001;
    }
    return -1.0;
  };
  const double up = timeTo63(1.0, 2.0);
  const double down = timeTo63(2.0, 1.0);
  EXPECT_NEAR(up, QuadrotorParams{}.motor_tau_up_s, 0.0005);
  EXPECT_NEAR(down, QuadrotorParams{}.motor_tau_down_s, 0.0005);
}

TEST(Quadrotor, RollStepResponseTakesAbout40Milliseconds) {
  Quadrotor q(QuadrotorParams{}, WindParams::calm(), 1);
  q.reset({0, 0, 5}, 0.5);
  VehicleCommand c = hoverCommand(q);
  const double step = 0.03;  // small signal: no motor saturation
  c.roll_rad = step;
  double t63 = -1, peak = 0;
  for (int k = 0; k < 300; ++k) {
    q.step(c, 0.001);
    const double roll = rollOf(q.state());
    if (t63 < 0 && roll >= 0.632 * step) t63 = q.state().time_s;
    peak = std::max(peak, roll);
  }
  EXPECT_GT(t63, 0.03);
  EXPECT_LT(t63, 0.05);
  EXPECT_LT(peak, 1.1 * step);
  EXPECT_NEAR(rollOf(q.state()), step, 1e-3);
}

TEST(Quadrotor, PositivePitchAcceleratesForwardAndPositiveRollToTheRight) {
  for (double yaw : {0.0, 1.0, kPi}) {
    Quadrotor q(QuadrotorParams{}, WindParams::calm(), 1);
    q.reset({0, 0, 5}, yaw);
    VehicleCommand c = hoverCommand(q);
    c.pitch_rad = 0.1;
    q.step(c, 0.5);
    const Eigen::Vector3d forward(std::cos(yaw), std::sin(yaw), 0);
    const Eigen::Vector3d left(-std::sin(yaw), std::cos(yaw), 0);
    EXPECT_GT(q.state().velocity_world_m_s.dot(forward), 0.2);
    EXPECT_NEAR(q.state().velocity_world_m_s.dot(left), 0.0, 0.02);
    q.reset({0, 0, 5}, yaw);
    c.pitch_rad = 0;
    c.roll_rad = 0.1;
    q.step(c, 0.5);
    EXPECT_LT(q.state().velocity_world_m_s.dot(left), -0.2);
  }
}

TEST(Quadrotor, YawRateCommandTurnsCounterClockwise) {
  Quadrotor q(QuadrotorParams{}, WindParams::calm(), 1);
  q.reset({0, 0, 5}, 0.0);
  VehicleCommand c = hoverCommand(q);
  c.yaw_rate_rad_s = 0.5;
  q.step(c, 1.0);
  EXPECT_NEAR(q.state().rate_body_rad_s.z(), 0.5, 0.01);
  const double yaw = rollPitchYaw(q.state().q_world_body.toRotationMatrix()).z();
  EXPECT_NEAR(yaw, 0.5 * 1.0, 0.1);  // minus the ~0.1 s spin-up
}

TEST(Quadrotor, RestsOnTheFloorWithoutSinkingOrSliding) {
  QuadrotorParams p;
  Quadrotor q(p, WindParams{}, 3);  // default wind: it must not push the vehicle around
  q.reset({1.0, 2.0, 0.0}, 0.7);
  EXPECT_TRUE(q.state().on_ground);
  EXPECT_DOUBLE_EQ(q.state().position_world_m.z(), p.gear_height_m);
  VehicleCommand c = hoverCommand(q);
  c.thrust_n = 0.9 * q.hoverThrust_n();  // below the weight, tilted command
  c.roll_rad = 0.2;
  for (int k = 0; k < 300; ++k) {
    q.step(c, 1.0 / 60);
    ASSERT_TRUE(q.state().on_ground);
    ASSERT_DOUBLE_EQ(q.state().position_world_m.z(), p.gear_height_m);
  }
  EXPECT_DOUBLE_EQ(q.state().position_world_m.x(), 1.0);
  EXPECT_DOUBLE_EQ(q.state().position_world_m.y(), 2.0);
  EXPECT_FALSE(q.state().crashed);
}

TEST(Quadrotor, LiftsOffWhenThrustExceedsWeightAndLandsGentlyWithoutCrash) {
  QuadrotorParams p;
  Quadrotor q(p, WindParams::calm(), 1);
  q.reset({0, 0, 0}, 0);
  VehicleCommand c = hoverCommand(q);
  c.thrust_n = 1.2 * q.hoverThrust_n();
  q.step(c, 1.0);
  EXPECT_FALSE(q.state().on_ground);
  EXPECT_GT(q.state().position_world_m.z(), p.gear_height_m + 0.3);
  // Sink slowly: 0.95 of the weight gives ~0.5 m/s^2 downwards from rest at the apex.
  c.thrust_n = 0.0;
  while (q.state().velocity_world_m_s.z() > 0) q.step(c, 0.001);
  c.thrust_n = 0.97 * q.hoverThrust_n();
  for (int k = 0; k < 6000 && !q.state().on_ground; ++k) q.step(c, 0.001);
  EXPECT_TRUE(q.state().on_ground);
  EXPECT_FALSE(q.state().crashed) << q.state().crash_reason;
  EXPECT_DOUBLE_EQ(q.state().position_world_m.z(), p.gear_height_m);
}

TEST(Quadrotor, FastTouchdownIsACrash) {
  QuadrotorParams p;
  Quadrotor q(p, WindParams::calm(), 1);
  q.reset({0, 0, 1.5}, 0);
  VehicleCommand off;
  for (int k = 0; k < 200 && !q.state().on_ground; ++k) q.step(off, 0.01);
  ASSERT_TRUE(q.state().on_ground);
  EXPECT_TRUE(q.state().crashed);
  EXPECT_NE(std::strstr(q.state().crash_reason, "touchdown"), nullptr);
  EXPECT_GT(q.state().crash_time_s, 0.4);
  EXPECT_LT(q.state().crash_time_s, 0.7);
  EXPECT_DOUBLE_EQ(q.state().position_world_m.z(), p.gear_height_m);
}

TEST(Quadrotor, TiltOverTheLimitIsACrashAndStopsTheMotors) {
  QuadrotorParams p;
  p.max_angle_command_rad = 1.4;  // let the board accept a suicidal command
  Quadrotor q(p, WindParams::calm(), 1);
  q.reset({0, 0, 3}, 0);
  VehicleCommand c = hoverCommand(q);
  c.roll_rad = 1.3;
  for (int k = 0; k < 100 && !q.state().crashed; ++k) q.step(c, 0.01);
  ASSERT_TRUE(q.state().crashed);
  EXPECT_NE(std::strstr(q.state().crash_reason, "tilt"), nullptr);
  q.step(c, 0.5);
  for (double m : q.state().motor_thrust_n) EXPECT_LT(m, 0.01);
  // The crash flag stays; reset() clears it.
  q.reset({0, 0, 1}, 0);
  EXPECT_FALSE(q.state().crashed);
}

TEST(Quadrotor, MotorsSaturateAtThrustToWeight) {
  QuadrotorParams p;
  Quadrotor q(p, WindParams::calm(), 1);
  q.reset({0, 0, 5}, 0);
  VehicleCommand c = hoverCommand(q);
  c.thrust_n = 100.0;
  q.step(c, 0.5);
  for (double m : q.state().motor_thrust_n) EXPECT_NEAR(m, p.maxMotorThrust_n(), 1e-6);
}

TEST(Quadrotor, StepSubdividesSoOneLongStepEqualsManyShortOnes) {
  Quadrotor a(QuadrotorParams{}, WindParams::calm(), 1);
  Quadrotor b(QuadrotorParams{}, WindParams::calm(), 1);
  a.reset({0, 0, 2}, 0);
  b.reset({0, 0, 2}, 0);
  VehicleCommand c = hoverCommand(a);
  c.pitch_rad = 0.1;
  a.step(c, 0.1);
  for (int k = 0; k < 100; ++k) b.step(c, 0.001);
  EXPECT_LT((a.state().position_world_m - b.state().position_world_m).norm(), 1e-9);
  EXPECT_NEAR(a.state().time_s, b.state().time_s, 1e-12);
}

TEST(Quadrotor, SameSeedAndStepsGiveBitIdenticalStates) {
  auto run = [](uint64_t seed) {
    Quadrotor q(QuadrotorParams{}, WindParams{}, seed);
    q.reset({1.6, 0, 0.8}, kPi);
    VehicleCommand c = hoverCommand(q);
    for (int k = 0; k < 600; ++k) {
      c.roll_rad = 0.05 * std::sin(0.1 * k);
      c.thrust_n = q.hoverThrust_n() * (1.0 + 0.01 * std::cos(0.05 * k));
      q.step(c, 1.0 / 60);
    }
    return q.state();
  };
  const VehicleState a = run(42), b = run(42), c = run(43);
  EXPECT_EQ(std::memcmp(a.position_world_m.data(), b.position_world_m.data(), 3 * sizeof(double)),
            0);
  EXPECT_EQ(
      std::memcmp(a.velocity_world_m_s.data(), b.velocity_world_m_s.data(), 3 * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(a.q_world_body.coeffs().data(), b.q_world_body.coeffs().data(),
                        4 * sizeof(double)),
            0);
  EXPECT_EQ(std::memcmp(a.motor_thrust_n.data(), b.motor_thrust_n.data(), 4 * sizeof(double)), 0);
  EXPECT_NE(a.position_world_m, c.position_world_m);  // the seed matters
}

TEST(Quadrotor, WindPushesTheVehicleThroughDrag) {
  WindParams w = WindParams::calm();
  w.mean_world_m_s = Eigen::Vector3d(1.0, 0, 0);
  Quadrotor q(QuadrotorParams{}, w, 1);
  q.reset({0, 0, 5}, 0.0);
  q.step(hoverCommand(q), 20.0);
  // Terminal drift: the vehicle moves with the air.
  EXPECT_NEAR(q.state().velocity_world_m_s.x(), 1.0, 0.05);
}

}  // namespace
}  // namespace pingpose::sim
