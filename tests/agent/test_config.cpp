#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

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

namespace pingpose::agent {
namespace {

// The parameter manager's schema: every key of the file, each with a description from
// default.yaml, its type and default from the visitFields() lists, its unit and which
// keys the agent sets live.
TEST(ConfigSchema, EveryKeyHasADescriptionAndItsDefault) {
  auto schema = loadConfigSchema();
  ASSERT_TRUE(schema.ok()) << schema.error();
  const auto& keys = schema.value();
  // Every numeric key of configRanges() is in it, with the same range.
  const auto ranges = configRanges();
  std::size_t numeric = 0;
  for (const auto& k : keys) {
    EXPECT_FALSE(k.description.empty()) << k.key << ": no comment in default.yaml";
    if (k.range) ++numeric;
  }
  EXPECT_EQ(numeric, ranges.size());
  // The defaults are the file's values: the defaults given back as overrides load the same.
  auto loaded = loadAgentConfig(defaultConfigPath());
  ASSERT_TRUE(loaded.ok()) << loaded.error();
  std::vector<std::string> overrides;
  for (const auto& k : keys) overrides.push_back(k.key + "=" + k.default_value);
  auto from_defaults = loadAgentConfig("", overrides);
  ASSERT_TRUE(from_defaults.ok()) << from_defaults.error();
  EXPECT_EQ(dumpAgentConfig(from_defaults.value()), dumpAgentConfig(loaded.value()));
}

TEST(ConfigSchema, UnitsRangesAndLiveKeys) {
  auto schema = loadConfigSchema();
  ASSERT_TRUE(schema.ok()) << schema.error();
  std::map<std::string, ConfigKeySchema> by_key;
  for (const auto& k : schema.value()) by_key[k.key] = k;
  EXPECT_EQ(by_key.at("control.roll.kp").unit, "rad/m");
  EXPECT_EQ(by_key.at("control.thrust.kd").unit, "N s/m");
  EXPECT_EQ(by_key.at("control.yaw.integral_limit").unit, "rad/s");
  EXPECT_EQ(by_key.at("flight.setpoint_speed_xy_m_s").unit, "m/s");
  EXPECT_EQ(by_key.at("sim.vehicle.inertia_kg_m2").unit, "kg m^2");
  EXPECT_EQ(by_key.at("estimator.detector.colour.hue_min_deg").unit, "deg");
  EXPECT_EQ(by_key.at("estimator.min_confidence").unit, "");
  EXPECT_EQ(by_key.at("control.roll.kp").live, "set_gains");
  EXPECT_EQ(by_key.at("control.roll.derivative_cutoff_hz").live, "");
  EXPECT_EQ(by_key.at("estimator.detector.colour.min_value").live, "set_colour_thresholds");
  EXPECT_EQ(by_key.at("link.thumbnail_rate_hz").live, "set_thumbnails");
  EXPECT_EQ(by_key.at("camera.rate_hz").live, "");
  EXPECT_EQ(by_key.at("agent.clock").type, "enum");
  EXPECT_EQ(by_key.at("agent.clock").choices, (std::vector<std::string>{"lockstep", "realtime"}));
  EXPECT_EQ(by_key.at("estimator.detector.grid_step_px").type, "integer");
  EXPECT_EQ(by_key.at("pattern.origin_world_m").default_value, "[0, 0, 1]");
  EXPECT_EQ(by_key.at("camera.calibration_file").default_value, "\"\"");
  EXPECT_EQ(by_key.at("control.roll.kp").description, "proportional gain");

  // The YAML sent by get_schema has them all, ranges with the agent's wording.
  const YAML::Node root = YAML::Load(configSchemaYaml(schema.value()));
  EXPECT_EQ(root["schema_version"].as<int>(), 1);
  ASSERT_EQ(root["keys"].size(), schema.value().size());
  for (const auto& k : root["keys"]) {
    if (k["key"].as<std::string>() == "estimator.detector.grid_step_px") {
      EXPECT_EQ(k["range"].as<std::string>(), "must be in 1..64");
    }
    if (k["key"].as<std::string>() == "control.roll.kp") {
      EXPECT_EQ(k["min"].as<double>(), 0.0);
      EXPECT_FALSE(k["max"]);
      EXPECT_EQ(k["live"].as<std::string>(), "set_gains");
    }
  }
}

TEST(ConfigSchema, PagesHoldEveryKeyOnceInOrder) {
  auto schema = loadConfigSchema();
  ASSERT_TRUE(schema.ok()) << schema.error();
  const auto pages = configSchemaPages(schema.value(), 1000);
  std::string keys;
  for (std::size_t i = 0; i < pages.size(); ++i) {
    const YAML::Node p = YAML::Load(pages[i]);
    EXPECT_EQ(p["page"].as<std::size_t>(), i);
    EXPECT_EQ(p["pages"].as<std::size_t>(), pages.size());
    const std::size_t list = pages[i].find("\nkeys:\n");
    ASSERT_NE(list, std::string::npos);
    EXPECT_LE(pages[i].size() - list - 7, 1000u) << i;
    keys += pages[i].substr(list + 7);
  }
  EXPECT_EQ("schema_version: 1\nkeys:\n" + keys, configSchemaYaml(schema.value()));
}

TEST(ConfigSchema, CommentsAreReadByFullKey) {
  const auto c = configComments(
      "a:                 # section\n"
      "  b: 1             # the b\n"
      "  c:\n"
      "    d: \"x # y\"     # the d\n"
      "e: 2\n");
  EXPECT_EQ(c.at("a"), "section");
  EXPECT_EQ(c.at("a.b"), "the b");
  EXPECT_EQ(c.at("a.c.d"), "the d");
  EXPECT_EQ(c.count("e"), 0u);
}

}  // namespace
}  // namespace pingpose::agent
