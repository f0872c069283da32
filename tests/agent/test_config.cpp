#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "pingpose/agent/config.hpp"

namespace pingpose::agent {
namespace {

std::string writeTemp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("pingpose_agent_" + name);
  std::ofstream(p) << text;
  return p.string();
}

TEST(AgentConfig, DefaultFileLoadsAndMatchesBuiltInDefaults) {
  auto c = loadAgentConfig(defaultConfigPath());
  ASSERT_TRUE(c.ok()) << c.error();
  EXPECT_FALSE(c->validate().has_value());
  // Every key of the documented default file equals the built-in default.
  const AgentConfig built_in;
  EXPECT_EQ(dumpAgentConfig(c.value()), dumpAgentConfig(built_in));
}

TEST(AgentConfig, DumpReadsBackToTheSameConfig) {
  auto c = loadAgentConfig(
      "", {"control.roll.kp=0.9", "sim.wind.gust_rate_hz=0.3", "estimator.pose.root_policy=paper"});
  ASSERT_TRUE(c.ok()) << c.error();
  const std::string dumped = dumpAgentConfig(c.value());
  const auto f = writeTemp("dumped.yaml", dumped);
  auto back = loadAgentConfig(f);
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(dumpAgentConfig(back.value()), dumped);
  EXPECT_NE(dumped.find("root_policy: paper"), std::string::npos);
}

TEST(AgentConfig, UnknownKeyIsNamed) {
  const auto f = writeTemp("unknown.yaml", "control:\n  roll:\n    kp: 1\n    kq: 2\n");
  auto c = loadAgentConfig(f);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().find(f), std::string::npos) << c.error();
  EXPECT_NE(c.error().find("control.roll.kq: unknown key"), std::string::npos) << c.error();
}

TEST(AgentConfig, OutOfRangeAndWrongTypeNamed) {
  auto neg = loadAgentConfig("", {"control.pitch.kd=-1"});
  ASSERT_FALSE(neg.ok());
  EXPECT_NE(neg.error().find("control.pitch.kd"), std::string::npos) << neg.error();
  auto word = loadAgentConfig("", {"sim.vehicle.mass_kg=heavy"});
  ASSERT_FALSE(word.ok());
  EXPECT_NE(word.error().find("sim.vehicle.mass_kg"), std::string::npos) << word.error();
  auto src = loadAgentConfig("", {"camera.source=webcam"});
  ASSERT_FALSE(src.ok());
  EXPECT_NE(src.error().find("camera.source"), std::string::npos) << src.error();
  auto policy = loadAgentConfig("", {"estimator.pose.root_policy=magic"});
  ASSERT_FALSE(policy.ok());
  EXPECT_NE(policy.error().find("estimator.pose.root_policy: unknown value 'magic'"),
            std::string::npos)
      << policy.error();
}

TEST(AgentConfig, OverridesApply) {
  auto c = loadAgentConfig(defaultConfigPath(), {"control.roll.kp=0.9", "sim.seed=42"});
  ASSERT_TRUE(c.ok()) << c.error();
  EXPECT_DOUBLE_EQ(c->control.roll.kp, 0.9);
  EXPECT_EQ(c->sim.seed, 42u);
}

TEST(AgentConfig, MissingCameraOrPatternFileNamed) {
  auto cam = loadAgentConfig("", {"camera.calibration_file=/nonexistent/cam.yaml"});
  ASSERT_FALSE(cam.ok());
  EXPECT_NE(cam.error().find("/nonexistent/cam.yaml"), std::string::npos);
  auto pat = loadAgentConfig("", {"pattern.file=/nonexistent/p.yaml"});
  ASSERT_FALSE(pat.ok());
  EXPECT_NE(pat.error().find("/nonexistent/p.yaml"), std::string::npos);
}

}  // namespace
}  // namespace pingpose::agent
