#include <gtest/gtest.h>

#include <cmath>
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

// The reader's wording of a key's range.
std::string describe(const ConfigKeyRange& k) {
  if (k.integer)
    return IntRange{static_cast<long long>(k.range.lo), static_cast<long long>(k.range.hi)}
        .describe();
  return k.range.describe();
}

// Values just outside each end of a range that has one.
std::vector<double> outsideValues(const ConfigKeyRange& k) {
  std::vector<double> v;
  const Range& r = k.range;
  if (std::isfinite(r.lo)) v.push_back(r.lo_open ? r.lo : r.lo - 1.0);
  if (std::isfinite(r.hi)) v.push_back(r.hi_open ? r.hi : r.hi + 1.0);
  return v;
}

TEST(AgentConfig, EveryOutOfRangeKeyIsNamedAndBlamesTheCommandLine) {
  const auto keys = configRanges();
  ASSERT_GT(keys.size(), 100u);
  int checked = 0;
  for (const auto& k : keys) {
    for (double x : outsideValues(k)) {
      const std::string value = formatLimit(x);
      const std::string assignment =
          k.key + "=" + (k.vector ? "[" + value + ", " + value + ", " + value + "]" : value);
      auto c = loadAgentConfig("", {assignment});
      ASSERT_FALSE(c.ok()) << assignment << " was accepted";
      const std::string expected = "--set " + assignment + ": " + k.key + ": " +
                                   (k.vector ? "each element " : "") + describe(k);
      EXPECT_EQ(c.error(), expected);
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(AgentConfig, InRangeEndsOfEveryRangeAreNotRefusedByTheReader) {
  // Closed ends are accepted by the range itself; only cross-field rules may refuse them.
  for (const auto& k : configRanges()) {
    const Range& r = k.range;
    if (std::isfinite(r.lo) && !r.lo_open) {
      EXPECT_TRUE(r.contains(r.lo)) << k.key;
    }
    if (std::isfinite(r.hi) && !r.hi_open) {
      EXPECT_TRUE(r.contains(r.hi)) << k.key;
    }
  }
}

TEST(AgentConfig, ErrorsBlameWhereTheValueCameFrom) {
  // A cross-field rule (validate()) on a value from the command line.
  auto dt = loadAgentConfig("", {"flight.max_dt_s=0.001"});
  ASSERT_FALSE(dt.ok());
  EXPECT_EQ(dt.error(), "--set flight.max_dt_s=0.001: flight.max_dt_s: must be >= nominal_dt_s");
  auto listen = loadAgentConfig("", {"link.listen=nohost"}, {"--listen nohost"});
  ASSERT_FALSE(listen.ok());
  EXPECT_EQ(listen.error(), "--listen nohost: link.listen: expected HOST:PORT, not 'nohost'");
  // The same value from a file names the file.
  const auto f = writeTemp("grid.yaml", "estimator:\n  detector:\n    grid_step_px: 0\n");
  auto file = loadAgentConfig(f);
  ASSERT_FALSE(file.ok());
  EXPECT_EQ(file.error(), f + ": estimator.detector.grid_step_px: must be in 1..64");
  // Limits print as the shortest round-trip number.
  auto kp = loadAgentConfig("", {"control.roll.kp=-1"});
  ASSERT_FALSE(kp.ok());
  EXPECT_EQ(kp.error(), "--set control.roll.kp=-1: control.roll.kp: must be >= 0");
}

TEST(AgentConfig, ValidateNamesTheFullKeyOfTheSameRanges) {
  AgentConfig c;
  c.estimator.detector.rht_iterations = 20000;
  ASSERT_TRUE(c.validate());
  EXPECT_EQ(*c.validate(), "estimator.detector.rht_iterations: must be in 1..10000");
  c = AgentConfig{};
  c.sim.vehicle.mass_kg = 0;
  EXPECT_EQ(*c.validate(), "sim.vehicle.mass_kg: must be > 0");
  c = AgentConfig{};
  c.estimator.mount.tilt_up_rad = 2;
  EXPECT_EQ(c.validate()->rfind("mount.tilt_up_rad: must be in (", 0), 0u) << *c.validate();
  c = AgentConfig{};
  c.sim.render.ball_bgr.x() = 2;
  EXPECT_EQ(*c.validate(), "sim.render.ball_bgr: each element must be in [0, 1]");
}

}  // namespace
}  // namespace pingpose::agent
