#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "pingpose/gs/gains.hpp"

namespace pingpose::gs {
namespace {

const char* kAgentConfig = R"(
control:
  roll: {kp: 0.75, ki: 0.25, kd: 0.55, integral_limit: 0.1, derivative_cutoff_hz: 8.0}
  pitch: {kp: 0.7, ki: 0.2, kd: 0.5, integral_limit: 0.1}
  yaw: {kp: 2.0, ki: 0.3, kd: 0.0, integral_limit: 0.3}
  thrust: {kp: 6.0, ki: 3.0, kd: 3.5, integral_limit: 2.0}
  mass_kg: 0.5
  gravity_m_s2: 10.0
  max_tilt_rad: 0.3
  max_yaw_rate_rad_s: 0.9
  thrust_min_n: 1.0
  thrust_max_n: 11.0
)";

TEST(Gains, FromAgentConfigWithTheControllersLimits) {
  auto g = gainsFromAgentConfig(kAgentConfig);
  ASSERT_TRUE(g) << g.error();
  EXPECT_DOUBLE_EQ(g.value()[protocol::Axis::kPitch].kp, 0.7);
  EXPECT_DOUBLE_EQ(g.value()[protocol::Axis::kRoll].integral_limit, 0.1);
  EXPECT_DOUBLE_EQ(g.value()[protocol::Axis::kRoll].output_max, 0.3);
  EXPECT_DOUBLE_EQ(g.value()[protocol::Axis::kYaw].output_min, -0.9);
  EXPECT_DOUBLE_EQ(g.value()[protocol::Axis::kThrust].output_min, -4.0);
  EXPECT_DOUBLE_EQ(g.value()[protocol::Axis::kThrust].output_max, 6.0);
  EXPECT_FALSE(gainsFromAgentConfig("camera: {}\n"));
}

TEST(Gains, PresetRoundTripsThroughAFile) {
  auto g = gainsFromAgentConfig(kAgentConfig).value();
  g[protocol::Axis::kYaw].kd = 0.125;
  const auto path = std::filesystem::temp_directory_path() / "pingpose_gs_test_preset.yaml";
  ASSERT_FALSE(saveGainPreset(path.string(), g));
  auto back = loadGainPreset(path.string());
  ASSERT_TRUE(back) << back.error();
  EXPECT_EQ(back.value(), g);
  std::filesystem::remove(path);
  EXPECT_FALSE(loadGainPreset(path.string()));
}

TEST(Gains, PresetErrorsNameTheKey) {
  auto g = gainsFromAgentConfig(kAgentConfig).value();
  std::string yaml = gainsToPresetYaml(g);
  auto bad = gainsFromPresetYaml(yaml + "extra: 1\n");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("extra"), std::string::npos);
  g[protocol::Axis::kThrust].kp = -1;
  bad = gainsFromPresetYaml(gainsToPresetYaml(g));
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("thrust.kp"), std::string::npos) << bad.error();
  bad = gainsFromPresetYaml("roll: {kp: 1}\n");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("roll.ki"), std::string::npos) << bad.error();
}

TEST(Gains, PercentStepsScaleGainsNotLimits) {
  AxisGains a{
      .kp = 1.0, .ki = 0.5, .kd = 0.2, .output_min = -1, .output_max = 1, .integral_limit = 0.3};
  const AxisGains up = scaleGains(a, 10);
  EXPECT_DOUBLE_EQ(up.kp, 1.1);
  EXPECT_DOUBLE_EQ(up.ki, 0.55);
  EXPECT_DOUBLE_EQ(up.kd, 0.22);
  EXPECT_DOUBLE_EQ(up.integral_limit, 0.3);
  EXPECT_DOUBLE_EQ(scaleGains(a, -200).kp, 0.0);
  const auto cmd = toCommand(protocol::Axis::kThrust, a);
  EXPECT_TRUE(cmd.limits_given);
  EXPECT_EQ(cmd.axis, protocol::Axis::kThrust);
  EXPECT_DOUBLE_EQ(cmd.integral_limit, 0.3);
}

}  // namespace
}  // namespace pingpose::gs
