#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <yaml-cpp/yaml.h>

#include <set>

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
  g[protocol::Axis::kRoll].kp = 0.123456789;
  const auto path = std::filesystem::temp_directory_path() / "pingpose_gs_test_preset.yaml";
  ASSERT_FALSE(saveGainPreset(path.string(), g));
  // The output limits are not in a preset: they stay the base's.
  auto back = loadGainPreset(path.string(), g);
  ASSERT_TRUE(back) << back.error();
  EXPECT_EQ(back.value(), g);
  GainSet other = g;
  other[protocol::Axis::kThrust].output_min = -2;
  other[protocol::Axis::kThrust].kp = 99;
  back = loadGainPreset(path.string(), other);
  ASSERT_TRUE(back) << back.error();
  EXPECT_DOUBLE_EQ(back.value()[protocol::Axis::kThrust].output_min, -2);
  EXPECT_DOUBLE_EQ(back.value()[protocol::Axis::kThrust].kp, 6.0);
  std::filesystem::remove(path);
  EXPECT_FALSE(loadGainPreset(path.string()));
}

// A preset is a partial agent configuration: control.<axis>.{kp, ki, kd, integral_limit}
// and nothing else (test_gs_agent_config loads one with the agent's configuration reader).
TEST(Gains, PresetHasExactlyTheAgentsControlKeys) {
  const auto g = gainsFromAgentConfig(kAgentConfig).value();
  const YAML::Node root = YAML::Load(gainsToPresetYaml(g));
  ASSERT_TRUE(root.IsMap());
  ASSERT_EQ(root.size(), 1u);
  const YAML::Node control = root["control"];
  ASSERT_TRUE(control && control.IsMap());
  std::set<std::string> axes;
  for (const auto& kv : control) {
    axes.insert(kv.first.as<std::string>());
    std::set<std::string> keys;
    for (const auto& k : kv.second) keys.insert(k.first.as<std::string>());
    EXPECT_EQ(keys, (std::set<std::string>{"kp", "ki", "kd", "integral_limit"}))
        << kv.first.as<std::string>();
  }
  EXPECT_EQ(axes, (std::set<std::string>{"roll", "pitch", "yaw", "thrust"}));
  EXPECT_DOUBLE_EQ(control["thrust"]["ki"].as<double>(), 3.0);
  EXPECT_DOUBLE_EQ(control["roll"]["integral_limit"].as<double>(), 0.1);
}

// Presets saved before the agent's layout: every axis at the top level with its output
// limits, the integral limit under its old name (integrator_limit) or the new one.
TEST(Gains, OldPresetsStillLoad) {
  const std::string old_layout = R"(
roll: {kp: 0.8, ki: 0.2, kd: 0.5, output_min: -0.3, output_max: 0.3, integrator_limit: 0.12}
pitch: {kp: 0.8, ki: 0.2, kd: 0.5, output_min: -0.3, output_max: 0.3, integrator_limit: 0.12}
yaw: {kp: 2, ki: 0.3, kd: 0, output_min: -1, output_max: 1, integral_limit: 0.3}
thrust: {kp: 6, ki: 3, kd: 3.5, output_min: -4, output_max: 5, integrator_limit: 2}
)";
  auto g = gainsFromPresetYaml(old_layout);
  ASSERT_TRUE(g) << g.error();
  EXPECT_DOUBLE_EQ(g.value()[protocol::Axis::kRoll].integral_limit, 0.12);
  EXPECT_DOUBLE_EQ(g.value()[protocol::Axis::kYaw].integral_limit, 0.3);
  EXPECT_DOUBLE_EQ(g.value()[protocol::Axis::kThrust].output_max, 5);
  // Not both names at once; the old name only in the old layout.
  auto bad = gainsFromPresetYaml(
      "roll: {kp: 1, ki: 0, kd: 0, output_min: -1, output_max: 1, integral_limit: 1, "
      "integrator_limit: 1}\n");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("both"), std::string::npos) << bad.error();
  std::string yaml = gainsToPresetYaml(gainsFromAgentConfig(kAgentConfig).value());
  const auto at = yaml.find("integral_limit");
  yaml.replace(at, std::string("integral_limit").size(), "integrator_limit");
  bad = gainsFromPresetYaml(yaml);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("control.roll.integrator_limit"), std::string::npos) << bad.error();
}

TEST(Gains, PresetErrorsNameTheKey) {
  auto g = gainsFromAgentConfig(kAgentConfig).value();
  std::string yaml = gainsToPresetYaml(g);
  auto bad = gainsFromPresetYaml(yaml + "extra: 1\n");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("extra"), std::string::npos);
  bad = gainsFromPresetYaml(yaml + "  mass_kg: 1\n");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("control.mass_kg"), std::string::npos) << bad.error();
  g[protocol::Axis::kThrust].kp = -1;
  bad = gainsFromPresetYaml(gainsToPresetYaml(g));
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("thrust.kp"), std::string::npos) << bad.error();
  bad = gainsFromPresetYaml("control: {roll: {kp: 1}}\n");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("control.roll.ki"), std::string::npos) << bad.error();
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
