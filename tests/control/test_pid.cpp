#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "pingpose/common/transforms.hpp"
#include "pingpose/control/pid.hpp"

namespace pingpose {
namespace {

constexpr double kDt = 0.01;

TEST(Pid, ProportionalIntegralDerivativeTermsAddUp) {
  Pid pid(PidGains{.kp = 2.0, .ki = 1.0, .kd = 0.5});
  pid.update(1.0, 0.0, kDt);  // first step: no derivative yet
  EXPECT_DOUBLE_EQ(pid.status().p, 2.0);
  EXPECT_DOUBLE_EQ(pid.status().i, 1.0 * 1.0 * kDt);
  EXPECT_DOUBLE_EQ(pid.status().d, 0.0);
  const double out = pid.update(1.0, 0.1, kDt);  // measurement moved 0.1 in 0.01 s: rate 10
  EXPECT_NEAR(pid.status().d, -0.5 * 10.0, 1e-9);
  EXPECT_NEAR(out, pid.status().p + pid.status().i + pid.status().d, 1e-12);
}

TEST(Pid, IntegralIsClampedToItsLimit) {
  Pid pid(PidGains{.kp = 0.0, .ki = 10.0, .integral_limit = 0.3});
  for (int k = 0; k < 1000; ++k) pid.update(1.0, 0.0, kDt);
  EXPECT_DOUBLE_EQ(pid.status().i, 0.3);
  for (int k = 0; k < 1000; ++k) pid.update(-1.0, 0.0, kDt);
  EXPECT_DOUBLE_EQ(pid.status().i, -0.3);
}

TEST(Pid, NoIntegrationWhileSaturatedInTheErrorsDirection) {
  Pid pid(PidGains{.kp = 5.0, .ki = 1.0, .output_min = -1.0, .output_max = 1.0});
  // Error 1 -> P alone is 5, far above the limit: the integral must not grow.
  for (int k = 0; k < 500; ++k) pid.update(1.0, 0.0, kDt);
  EXPECT_TRUE(pid.status().saturated);
  EXPECT_DOUBLE_EQ(pid.status().output, 1.0);
  EXPECT_DOUBLE_EQ(pid.status().i, 0.0);
  // An error of the other sign unwinds at once (integration towards the unsaturated side).
  pid.update(-0.1, 0.0, kDt);
  EXPECT_LT(pid.status().i, 0.0);
  EXPECT_FALSE(pid.status().saturated);
}

TEST(Pid, WindupRecoveryIsImmediateAfterLongSaturation) {
  // With conditional integration the output leaves the limit as soon as the error changes
  // sign; a naive integrator would stay saturated for seconds.
  Pid pid(PidGains{.kp = 1.0, .ki = 2.0, .output_min = -0.5, .output_max = 0.5});
  for (int k = 0; k < 1000; ++k) pid.update(2.0, 0.0, kDt);
  const double out = pid.update(-0.2, 0.0, kDt);
  EXPECT_LT(out, 0.5);
  EXPECT_LT(out, 0.0);
}

TEST(Pid, OutputStaysWithinLimits) {
  Pid pid(PidGains{.kp = 100.0, .ki = 10.0, .kd = 10.0, .output_min = -0.2, .output_max = 0.3});
  for (int k = 0; k < 200; ++k) {
    const double out = pid.update(std::sin(0.1 * k) * 5, std::cos(0.13 * k), kDt);
    EXPECT_GE(out, -0.2);
    EXPECT_LE(out, 0.3);
  }
}

TEST(Pid, SetpointStepGivesNoDerivativeKick) {
  Pid pid(PidGains{.kp = 1.0, .kd = 2.0});
  pid.update(0.0, 0.0, kDt);
  pid.update(0.0, 0.0, kDt);
  const double out = pid.update(1.0, 0.0, kDt);  // setpoint step, measurement still
  EXPECT_DOUBLE_EQ(pid.status().d, 0.0);
  EXPECT_DOUBLE_EQ(out, 1.0);
}

TEST(Pid, SuppliedMeasurementRateReplacesTheDifference) {
  Pid pid(PidGains{.kp = 0.0, .kd = 2.0});
  pid.update(0.0, 0.0, kDt, 0.25);
  EXPECT_DOUBLE_EQ(pid.status().d, -0.5);
  pid.update(0.0, 5.0, kDt, 0.25);  // a jump in the measurement does not matter
  EXPECT_DOUBLE_EQ(pid.status().d, -0.5);
}

TEST(Pid, DerivativeLowPassHasTheConfiguredTimeConstant) {
  const double cutoff_hz = 2.0;
  Pid pid(PidGains{.kp = 0.0, .kd = 1.0, .derivative_cutoff_hz = cutoff_hz});
  pid.update(0.0, 0.0, kDt, 0.0);
  // Rate steps from 0 to 1: the filtered derivative reaches 63 % after tau = 1/(2 pi fc).
  const double tau = 1.0 / (2.0 * kPi * cutoff_hz);
  const int steps = static_cast<int>(std::round(tau / kDt));
  for (int k = 0; k < steps; ++k) pid.update(0.0, 0.0, kDt, 1.0);
  EXPECT_NEAR(-pid.status().d, 1.0 - std::exp(-steps * kDt / tau), 1e-9);
  EXPECT_NEAR(-pid.status().d, 0.63, 0.03);
  // Noise at the Nyquist rate is attenuated strongly.
  double max_abs = 0;
  for (int k = 0; k < 200; ++k) {
    pid.update(0.0, 0.0, kDt, (k % 2 ? 1.0 : -1.0));
    if (k > 100) max_abs = std::max(max_abs, std::abs(pid.status().d));
  }
  EXPECT_LT(max_abs, 0.15);
}

TEST(Pid, NonFiniteInputIsIgnoredAndCounted) {
  Pid pid(PidGains{.kp = 1.0, .ki = 1.0, .kd = 1.0});
  const double before = pid.update(0.5, 0.0, kDt);
  const double integral = pid.status().i;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_DOUBLE_EQ(pid.update(nan, 0.0, kDt), before);
  EXPECT_DOUBLE_EQ(pid.update(0.5, inf, kDt), before);
  EXPECT_DOUBLE_EQ(pid.update(0.5, 0.0, nan), before);
  EXPECT_DOUBLE_EQ(pid.update(0.5, 0.0, 0.0), before);
  EXPECT_DOUBLE_EQ(pid.update(0.5, 0.0, kDt, nan), before);
  EXPECT_EQ(pid.status().rejected_inputs, 5);
  EXPECT_DOUBLE_EQ(pid.status().i, integral);
  // The next finite input continues from the held state (no derivative spike).
  pid.update(0.5, 0.0, kDt);
  EXPECT_DOUBLE_EQ(pid.status().d, 0.0);
}

TEST(Pid, AngleErrorWrapsAroundPi) {
  Pid pid(PidGains{.kp = 1.0, .wrap_angle = true});
  // Setpoint just below +pi, measurement just above -pi: the short way is -0.2 rad.
  const double out = pid.update(kPi - 0.1, -kPi + 0.1, kDt);
  EXPECT_NEAR(out, -0.2, 1e-12);
  // And the other way round.
  Pid pid2(PidGains{.kp = 1.0, .wrap_angle = true});
  EXPECT_NEAR(pid2.update(-kPi + 0.1, kPi - 0.1, kDt), 0.2, 1e-12);
  // Without wrapping it would be the long way.
  Pid raw(PidGains{.kp = 1.0});
  EXPECT_NEAR(raw.update(kPi - 0.1, -kPi + 0.1, kDt), 2 * kPi - 0.2, 1e-12);
}

TEST(Pid, WrappedMeasurementCrossingPiGivesNoDerivativeSpike) {
  Pid pid(PidGains{.kp = 0.0, .kd = 1.0, .wrap_angle = true});
  pid.update(0.0, kPi - 0.01, kDt);
  pid.update(0.0, -kPi + 0.01, kDt);  // moved +0.02 rad across the cut
  EXPECT_NEAR(pid.status().d, -0.02 / kDt, 1e-9);
}

TEST(Pid, IntegralGainChangeIsBumpless) {
  PidGains g{.kp = 1.0, .ki = 2.0, .kd = 0.1};
  Pid pid(g);
  for (int k = 0; k < 100; ++k) pid.update(0.2, 0.0, kDt);
  const double before = pid.output();
  g.ki = 8.0;  // quadruple ki live
  pid.setGains(g);
  const double after = pid.update(0.2, 0.0, kDt);
  // Only this step's increment ki_new * e * dt may differ.
  EXPECT_NEAR(after - before, 8.0 * 0.2 * kDt, 1e-12);
  g.ki = 0.0;
  pid.setGains(g);
  EXPECT_NEAR(pid.update(0.2, 0.0, kDt), after, 1e-12);  // ki = 0 freezes the integral
}

TEST(Pid, LoweringTheIntegralLimitClampsTheStoredIntegral) {
  PidGains g{.ki = 1.0};
  Pid pid(g);
  for (int k = 0; k < 100; ++k) pid.update(1.0, 0.0, kDt);
  EXPECT_NEAR(pid.status().i, 1.0, 1e-9);
  g.integral_limit = 0.25;
  pid.setGains(g);
  pid.update(0.0, 0.0, kDt);
  EXPECT_DOUBLE_EQ(pid.status().i, 0.25);
}

TEST(Pid, ResetIntegralKeepsGainsAndClearsOnlyTheIntegral) {
  Pid pid(PidGains{.kp = 1.0, .ki = 1.0});
  for (int k = 0; k < 10; ++k) pid.update(1.0, 0.0, kDt);
  pid.resetIntegral();
  EXPECT_DOUBLE_EQ(pid.update(1.0, 0.0, kDt), 1.0 + 1.0 * kDt);
}

TEST(PidGains, ValidateNamesTheKey) {
  PidGains g{.kp = -1.0};
  ASSERT_TRUE(g.validate("control.pitch"));
  EXPECT_NE(g.validate("control.pitch")->find("control.pitch.kp"), std::string::npos);
  PidGains limits{.output_min = 1.0, .output_max = 0.0};
  ASSERT_TRUE(limits.validate());
  EXPECT_NE(limits.validate()->find("pid.output_min"), std::string::npos);
  EXPECT_FALSE(PidGains{}.validate());
}

}  // namespace
}  // namespace pingpose
