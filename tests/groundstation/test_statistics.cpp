#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pingpose/common/transforms.hpp"
#include "pingpose/gs/statistics.hpp"

namespace pingpose::gs {
namespace {

protocol::StateMessage hover(double t_s, double ex, double ey, double ez, double eyaw,
                             protocol::FlightState fs = protocol::FlightState::kHovering) {
  protocol::StateMessage s;
  s.time_us = static_cast<std::uint64_t>(std::llround(t_s * 1e6));
  s.flight_state = fs;
  s.pose_valid = true;
  s.setpoint_position_m = {1.6, 0.0, 0.8};
  s.setpoint_yaw_rad = 3.14159;
  s.position_m = {1.6 + ex, ey, 0.8 + ez};
  s.rpy_rad = {0, 0, wrapAngle(3.14159 + eyaw)};
  return s;
}

TEST(ErrorStats, MeanAndStdOfAbsoluteErrorOverTheWindow) {
  TelemetryStore store;
  // 20 s of taking off (ignored), then 60 s of hover with alternating +-e errors: |e| is
  // constant, so mean = e, std = 0 ... except x which alternates 0.1 and 0.3.
  int k = 0;
  for (double t = 0; t < 20; t += 1.0 / 60, ++k)
    store.add(hover(t, 1, 1, 1, 1, protocol::FlightState::kTakingOff));
  for (double t = 20; t < 80; t += 1.0 / 60, ++k) {
    const double sign = (k % 2) ? 1.0 : -1.0;
    store.add(hover(t, (k % 2) ? 0.1 : -0.3, sign * 0.05, sign * 0.02, sign * 0.1));
  }
  ErrorStatsOptions opt;
  const ErrorStats s = computeErrorStats(store, opt);
  EXPECT_NEAR(static_cast<double>(s.samples), 30 * 60, 2);
  EXPECT_FALSE(s.against_truth);
  EXPECT_NEAR(s.mean[0], 0.2, 1e-3);
  EXPECT_NEAR(s.stddev[0], 0.1, 1e-3);
  EXPECT_NEAR(s.mean[1], 0.05, 1e-3);
  EXPECT_NEAR(s.stddev[1], 0.0, 1e-3);
  EXPECT_NEAR(s.mean[2], 0.02, 1e-3);
  // Yaw near +-pi: the error is wrapped, not ~2 pi.
  EXPECT_NEAR(s.mean[3], 0.1, 1e-3);
  // The whole flight counts the take-off too when hovering_only is off.
  opt.window_s = 1000;
  opt.hovering_only = false;
  EXPECT_GT(computeErrorStats(store, opt).mean[1], 0.2);
}

TEST(ErrorStats, PrefersTruthWhenPresent) {
  TelemetryStore store;
  for (int i = 0; i < 600; ++i) {
    auto s = hover(i / 60.0, 0.5, 0.5, 0.5, 0.5);
    s.truth = protocol::StateMessage::Truth{{1.61, 0.0, 0.8}, {0, 0, 3.14159}};
    store.add(s);
  }
  const ErrorStats s = computeErrorStats(store, {});
  EXPECT_TRUE(s.against_truth);
  EXPECT_NEAR(s.mean[0], 0.01, 1e-4);
  ErrorStatsOptions est;
  est.prefer_truth = false;
  EXPECT_NEAR(computeErrorStats(store, est).mean[0], 0.5, 1e-4);
}

TEST(ErrorStats, EmptyWhenNothingQualifies) {
  TelemetryStore store;
  EXPECT_EQ(computeErrorStats(store, {}).samples, 0u);
  store.add(hover(0, 0, 0, 0, 0, protocol::FlightState::kIdle));
  EXPECT_EQ(computeErrorStats(store, {}).samples, 0u);
}

// A second-order response to a ramped setpoint change: known overshoot and settling.
TEST(StepResponse, MeasuresRiseOvershootAndSettling) {
  TelemetryStore store;
  const double dt = 1.0 / 60;
  double x = 0, v = 0;
  const double wn = 4.0, zeta = 0.4;  // overshoot exp(-zeta pi / sqrt(1 - zeta^2)) = 25.4 %
  std::mt19937 rng(3);
  for (int i = 0; i < 60 * 12; ++i) {
    const double t = i * dt;
    const double sp = t < 2.0 ? 0.0 : 1.0;  // a clean step at t = 2 s
    auto s = hover(t, 0, 0, 0, 0);
    s.setpoint_position_m[1] = sp;
    s.position_m[1] = x;
    store.add(s);
    // semi-implicit Euler of x'' = wn^2 (sp - x) - 2 zeta wn x'
    v += dt * (wn * wn * (sp - x) - 2 * zeta * wn * v);
    x += dt * v;
  }
  const auto r = latestStepResponse(store, ErrorAxis::kY);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->step_time_s, 2.0, dt);
  EXPECT_DOUBLE_EQ(r->from, 0.0);
  EXPECT_DOUBLE_EQ(r->to, 1.0);
  ASSERT_TRUE(r->overshoot_percent);
  EXPECT_NEAR(*r->overshoot_percent, 25.4, 3.0);
  ASSERT_TRUE(r->rise_time_s);
  EXPECT_GT(*r->rise_time_s, 0.2);
  EXPECT_LT(*r->rise_time_s, 0.5);
  ASSERT_TRUE(r->settling_time_s);
  // 5 % band: about 4 / (zeta wn) = 2.5 s for the envelope.
  EXPECT_GT(*r->settling_time_s, 1.0);
  EXPECT_LT(*r->settling_time_s, 3.0);
  // No step in x.
  EXPECT_FALSE(latestStepResponse(store, ErrorAxis::kX));
}

TEST(StepResponse, SetpointInitialisedOnTheGroundIsNoStep) {
  TelemetryStore store;
  for (int i = 0; i < 300; ++i) {
    const double t = i / 60.0;
    // Idle with setpoint 0, then hovering with the setpoint at the hover point.
    auto s = hover(t, 0, 0, 0, 0,
                   t < 1 ? protocol::FlightState::kArmed : protocol::FlightState::kHovering);
    if (t < 1) s.setpoint_position_m = {0, 0, 0};
    store.add(s);
  }
  EXPECT_FALSE(latestStepResponse(store, ErrorAxis::kX));
  EXPECT_FALSE(latestStepResponse(store, ErrorAxis::kZ));
}

TEST(StepResponse, ARampIsOneStepAndNotSettledWhileOutside) {
  TelemetryStore store;
  const double dt = 1.0 / 60;
  for (int i = 0; i < 60 * 4; ++i) {
    const double t = i * dt;
    // Setpoint ramps 0.8 -> 1.2 m over 1 s starting at t = 1; the vehicle never follows.
    const double sp = t < 1 ? 0.8 : (t < 2 ? 0.8 + 0.4 * (t - 1) : 1.2);
    auto s = hover(t, 0, 0, 0, 0);
    s.setpoint_position_m[2] = sp;
    s.position_m[2] = 0.8;
    store.add(s);
  }
  const auto r = latestStepResponse(store, ErrorAxis::kZ);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->step_time_s, 1.0, 2 * dt);
  EXPECT_NEAR(r->to, 1.2, 1e-6);
  EXPECT_NEAR(r->from, 0.8, 1e-6);
  EXPECT_FALSE(r->rise_time_s);
  EXPECT_FALSE(r->settling_time_s);
}

// Take-off and landing ramps are no steps: after hover step x 1.6 -> 2.0, a landing (z
// 0.8 -> -0.04 while landing) leaves the table at the x step and without a z step.
TEST(StepResponse, TakeOffAndLandingAreNoSteps) {
  TelemetryStore store;
  const double dt = 1.0 / 60;
  auto at = [&](double t, protocol::FlightState fs, double sp_x, double sp_z) {
    auto s = hover(t, 0, 0, 0, 0, fs);
    s.setpoint_position_m[0] = sp_x;
    s.setpoint_position_m[2] = sp_z;
    s.position_m[0] = sp_x;
    s.position_m[2] = sp_z;
    store.add(s);
  };
  double t = 0;
  for (; t < 1; t += dt) at(t, protocol::FlightState::kArmed, 1.6, 0.0);
  for (; t < 3; t += dt)  // take-off: the set-point climbs 0 -> 0.8 m
    at(t, protocol::FlightState::kTakingOff, 1.6, std::min(0.8, 0.4 * (t - 1)));
  for (; t < 5; t += dt) at(t, protocol::FlightState::kHovering, 1.6, 0.8);
  for (; t < 9; t += dt) at(t, protocol::FlightState::kHovering, 2.0, 0.8);  // the x step
  for (; t < 12; t += dt)  // landing: the set-point sinks to 4 cm below the ground
    at(t, protocol::FlightState::kLanding, 2.0, std::max(-0.04, 0.8 - 0.4 * (t - 9)));
  for (; t < 13; t += dt) at(t, protocol::FlightState::kLanded, 2.0, -0.04);
  EXPECT_FALSE(latestStepResponse(store, ErrorAxis::kZ));
  const auto x = latestStepResponse(store, ErrorAxis::kX);
  ASSERT_TRUE(x);
  EXPECT_NEAR(x->step_time_s, 5.0, 2 * dt);
  EXPECT_NEAR(x->to, 2.0, 1e-6);
}

}  // namespace
}  // namespace pingpose::gs
