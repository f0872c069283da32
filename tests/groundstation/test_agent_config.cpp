// The ground station against the agent's own configuration code (pingpose_agent): a saved
// gain preset is a configuration the agent loads (--config), and the visibility envelope the
// ground station builds from get_config is the one the agent checks set-points with.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "pingpose/agent/agent.hpp"
#include "pingpose/agent/config.hpp"
#include "pingpose/gs/gains.hpp"
#include "pingpose/gs/parameters.hpp"
#include "pingpose/gs/visibility.hpp"

namespace pingpose::gs {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(AgentConfig, ASavedGainPresetLoadsInTheAgent) {
  auto loaded = agent::loadAgentConfig(agent::defaultConfigPath());
  ASSERT_TRUE(loaded) << loaded.error();
  auto gains = gainsFromAgentConfig(agent::dumpAgentConfig(loaded.value()));
  ASSERT_TRUE(gains) << gains.error();
  GainSet g = gains.value();
  g[protocol::Axis::kRoll] = scaleGains(g[protocol::Axis::kRoll], 12.5);
  g[protocol::Axis::kThrust].kp = 6.789012345;
  g[protocol::Axis::kYaw].integral_limit = 0.4;
  const auto path = std::filesystem::temp_directory_path() /
                    ("pingpose_gs_preset_agent_" + std::to_string(::getpid()) + ".yaml");
  ASSERT_FALSE(saveGainPreset(path.string(), g));
  auto c = agent::loadAgentConfig(path.string());
  std::filesystem::remove(path);
  ASSERT_TRUE(c) << c.error();
  const PidGains* loops[4] = {&c.value().control.roll, &c.value().control.pitch,
                              &c.value().control.yaw, &c.value().control.thrust};
  for (int a = 0; a < protocol::kAxisCount; ++a) {
    const AxisGains& want = g.axes[static_cast<std::size_t>(a)];
    EXPECT_NEAR(loops[a]->kp, want.kp, 1e-8 * want.kp) << a;
    EXPECT_NEAR(loops[a]->ki, want.ki, 1e-8 * want.ki) << a;
    EXPECT_NEAR(loops[a]->kd, want.kd, 1e-8 * want.kd) << a;
    EXPECT_NEAR(loops[a]->integral_limit, want.integral_limit, 1e-8 * want.integral_limit) << a;
  }
  // What the preset does not name stays the agent's default.
  EXPECT_EQ(c.value().control.max_tilt_rad, loaded.value().control.max_tilt_rad);
  EXPECT_EQ(c.value().control.roll.derivative_cutoff_hz,
            loaded.value().control.roll.derivative_cutoff_hz);
}

// get_config's YAML (dumpAgentConfig) -> envelopeFromAgentConfig gives the agent's envelope:
// the same margins and the same verdicts as its EnvelopeGuard (the flight manager gives it
// the target's heading: facing the pattern in yaw_towards_pattern mode), with the defaults
// and with every envelope-related key changed.
void expectTheAgentsEnvelope(const std::vector<std::string>& overrides) {
  SCOPED_TRACE(::testing::PrintToString(overrides));
  auto c = agent::loadAgentConfig(agent::defaultConfigPath(), overrides);
  ASSERT_TRUE(c) << c.error();
  const agent::EnvelopeGuard guard(c.value());
  auto model = envelopeFromAgentConfig(agent::dumpAgentConfig(c.value()));
  ASSERT_TRUE(model) << model.error();
  const EnvelopeModel& m = model.value();
  EXPECT_EQ(m.enabled, c.value().envelope_enabled);
  const bool facing = c.value().flight.yaw_towards_pattern;
  EXPECT_EQ(m.facesPattern(), facing);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& b : c.value().pattern.markers_m)
    centre += c.value().estimator.placement.T_world_pattern() * b / 4.0;
  auto agentHeading = [&](const Eigen::Vector3d& p, double yaw) {
    return wrapAngle(facing ? std::atan2(centre.y() - p.y(), centre.x() - p.x()) : yaw);
  };
  const VisibilityEnvelope gs = m.envelope();
  const GridAxis x{-0.5, 5.5, 49}, y{-3.5, 3.5, 57}, z{0.0, 3.0, 25};
  std::vector<float> a, b;
  for (double yaw : {kPi, 0.85 * kPi}) {
    ASSERT_TRUE(gs.topView(x, y, 0.9, yaw, &a));
    ASSERT_TRUE(guard.envelope().topView(x, y, 0.9, yaw, &b));
    EXPECT_EQ(a, b);
    ASSERT_TRUE(gs.sideView(x, z, 0.2, yaw, &a));
    ASSERT_TRUE(guard.envelope().sideView(x, z, 0.2, yaw, &b));
    EXPECT_EQ(a, b);
  }
  // The views' grids: at the set-point's yaw, or each point facing the pattern.
  const SetpointPose from{{1.6, 0.0, 0.9}, kPi};
  const VisibilityGrid top = topViewGrid(m, gs, from, 0.25);
  ASSERT_FALSE(top.margin_px.empty());
  EXPECT_EQ(top.facing, facing);
  for (int j = 0; j < top.b.count; j += 3)
    for (int i = 0; i < top.a.count; i += 3) {
      const Eigen::Vector3d p(top.a.at(i), top.b.at(j), 0.9);
      EXPECT_FLOAT_EQ(top.margin_px[static_cast<std::size_t>(j) * top.a.count + i],
                      static_cast<float>(guard.envelope().marginPx(p, agentHeading(p, kPi))))
          << p.transpose();
    }
  for (const Eigen::Vector3d& to :
       {Eigen::Vector3d(1.9, 0.2, 1.0), Eigen::Vector3d(1.4, 1.5, 1.0),
        Eigen::Vector3d(3.5, -1.0, 0.4), Eigen::Vector3d(2.2, 1.2, 1.1)})
    EXPECT_EQ(checkTarget(m, gs, from, {to, 0.9 * kPi}),
              guard.checkMove(from.position_m, from.yaw_rad, to, agentHeading(to, 0.9 * kPi)))
        << to.transpose();
}

TEST(AgentConfig, TheGroundStationsEnvelopeIsTheAgents) {
  expectTheAgentsEnvelope({});
  expectTheAgentsEnvelope(
      {"mount.tilt_up_rad=0.3", "mount.position_body_m=[0.04,0.01,0.02]",
       "pattern.origin_world_m=[0,0.2,1.1]", "flight.envelope.margin_px=25",
       "flight.envelope.tilt_margin_rad=0.04", "flight.envelope.move_tilt_rad=0.08",
       "flight.envelope.position_tolerance_m=0.05", "flight.envelope.vertical_tolerance_m=0.07",
       "flight.envelope.max_distance_m=3.0", "flight.envelope.path_step_m=0.03",
       "flight.setpoint_speed_xy_m_s=0.3", "flight.takeoff_rate_m_s=0.25",
       "flight.landing_rate_m_s=0.2", "flight.setpoint_yaw_rate_rad_s=0.5",
       "flight.max_height_m=2.0", "link.flight_volume.x_max_m=4", "flight.envelope.enabled=false"});
  expectTheAgentsEnvelope({"flight.yaw_towards_pattern=true"});
}

}  // namespace
}  // namespace pingpose::gs

namespace pingpose::gs {
namespace {

// The parameter manager's model on the agent's real schema and configuration.
struct AgentParams {
  ParameterModel model;
  explicit AgentParams(const std::vector<std::string>& overrides = {}) {
    auto keys = agent::loadConfigSchema();
    EXPECT_TRUE(keys) << keys.error();
    auto schema = parseSchema(agent::configSchemaYaml(keys.value()));
    EXPECT_TRUE(schema) << schema.error();
    model.setSchema(schema.value());
    setAgent(overrides);
  }
  void setAgent(const std::vector<std::string>& overrides) {
    auto c = agent::loadAgentConfig(agent::defaultConfigPath(), overrides);
    EXPECT_TRUE(c) << c.error();
    EXPECT_FALSE(model.setAgentConfig(agent::dumpAgentConfig(c.value())));
  }
  std::size_t at(const std::string& key) const {
    auto i = model.indexOf(key);
    EXPECT_TRUE(i) << key;
    return i.value_or(0);
  }
};

TEST(Parameters, EveryKeyOfTheAgentWithUnitRangeAndDescription) {
  AgentParams p;
  auto keys = agent::loadConfigSchema();
  ASSERT_TRUE(keys);
  ASSERT_EQ(p.model.size(), keys.value().size());
  const ParamSpec& kp = p.model.spec(p.at("control.roll.kp"));
  EXPECT_EQ(kp.unit, "rad/m");
  EXPECT_EQ(kp.live, "set_gains");
  EXPECT_EQ(kp.min, 0.0);
  EXPECT_EQ(kp.range, "must be >= 0");
  EXPECT_EQ(kp.description, "proportional gain");
  const ParamSpec& rate = p.model.spec(p.at("camera.rate_hz"));
  EXPECT_EQ(rate.unit, "Hz");
  EXPECT_EQ(rate.live, "");
  // Every key has the agent's value, and with the defaults none differs from its default.
  for (std::size_t i = 0; i < p.model.size(); ++i) {
    EXPECT_FALSE(p.model.agentValue(i).empty() && p.model.spec(i).type != "text")
        << p.model.spec(i).key;
    EXPECT_FALSE(p.model.differsFromDefault(i))
        << p.model.spec(i).key << " = " << p.model.agentValue(i) << ", default "
        << p.model.spec(i).default_value;
  }
}

TEST(Parameters, TheAgentsPagesMakeTheWholeSchema) {
  auto keys = agent::loadConfigSchema();
  ASSERT_TRUE(keys);
  SchemaPages pages;
  const auto texts = agent::configSchemaPages(keys.value());
  for (std::size_t i = texts.size(); i-- > 0;) ASSERT_FALSE(pages.add(texts[i])) << i;
  ASSERT_TRUE(pages.complete());
  auto whole = parseSchema(agent::configSchemaYaml(keys.value()));
  ASSERT_TRUE(whole);
  const auto specs = pages.specs();
  ASSERT_EQ(specs.size(), whole.value().size());
  for (std::size_t i = 0; i < specs.size(); ++i) {
    EXPECT_EQ(specs[i].key, whole.value()[i].key);
    EXPECT_EQ(specs[i].description, whole.value()[i].description);
  }
}

TEST(Parameters, DifferencesFromTheDefaultsAreSeen) {
  AgentParams p({"control.roll.kp=0.8", "camera.rate_hz=30", "pattern.origin_world_m=[0,0,1.2]"});
  std::vector<std::string> differ;
  for (std::size_t i = 0; i < p.model.size(); ++i)
    if (p.model.differsFromDefault(i)) differ.push_back(p.model.spec(i).key);
  EXPECT_EQ(differ, (std::vector<std::string>{"camera.rate_hz", "pattern.origin_world_m",
                                              "control.roll.kp"}));
}

TEST(Parameters, EditsAreRangeCheckedAndGoLiveOrAfterRestart) {
  AgentParams p;
  // A typed -5 is an error that names the key and the range, and nothing is sent.
  auto e = p.model.edit("control.roll.kp", "-5");
  ASSERT_TRUE(e);
  EXPECT_EQ(*e, "control.roll.kp: must be >= 0, not -5");
  EXPECT_EQ(p.model.errorOf(p.at("control.roll.kp")), e);
  EXPECT_TRUE(p.model.liveCommands().empty());
  EXPECT_TRUE(p.model.toConfigFile(true).error().find("control.roll.kp") != std::string::npos);
  EXPECT_EQ(p.model.edit("agent.clock", "fast"),
            "agent.clock: expected lockstep | realtime, not 'fast'");
  EXPECT_EQ(p.model.edit("pattern.origin_world_m", "[0, 1]"),
            "pattern.origin_world_m: expected 3 numbers, not 2");
  EXPECT_EQ(p.model.edit("estimator.detector.grid_step_px", "2.5"),
            "estimator.detector.grid_step_px: expected a whole number, not '2.5'");
  p.model.revertAll();

  EXPECT_FALSE(p.model.edit("control.roll.kp", "0.9"));
  EXPECT_FALSE(p.model.edit("control.thrust.integral_limit", "2.5"));
  EXPECT_FALSE(p.model.edit("estimator.detector.colour.hue_max_deg", "35"));
  EXPECT_FALSE(p.model.edit("camera.rate_hz", "30"));
  EXPECT_EQ(p.model.editOf(p.at("control.roll.kp")), "0.9");
  EXPECT_EQ(p.model.restartEdits(), (std::vector<std::string>{"camera.rate_hz"}));
  const auto cmds = p.model.liveCommands();
  ASSERT_EQ(cmds.size(), 3u);
  const auto& roll = std::get<protocol::SetGainsCmd>(cmds[0]);
  EXPECT_EQ(roll.axis, protocol::Axis::kRoll);
  EXPECT_EQ(roll.kp, 0.9);
  EXPECT_EQ(roll.ki, 0.4);  // the agent's, not edited
  EXPECT_FALSE(roll.limits_given);
  const auto& thrust = std::get<protocol::SetGainsCmd>(cmds[1]);
  EXPECT_TRUE(thrust.limits_given);
  EXPECT_EQ(thrust.integral_limit, 2.5);
  EXPECT_NEAR(thrust.output_max, 11 - 0.57 * 9.81, 1e-9);
  const auto& colour = std::get<protocol::SetColourThresholdsCmd>(cmds[2]);
  EXPECT_EQ(colour.hue_min_deg, 6);
  EXPECT_EQ(colour.hue_max_deg, 35);
  // Typing the agent's value back is no edit.
  EXPECT_FALSE(p.model.edit("camera.rate_hz", "60.0"));
  EXPECT_TRUE(p.model.restartEdits().empty());
}

TEST(Parameters, ChangesFromTheAgentKeepPendingEditsAndClearAppliedOnes) {
  AgentParams p;
  EXPECT_FALSE(p.model.edit("control.roll.kp", "0.9"));
  EXPECT_FALSE(p.model.edit("control.pitch.kd", "0.7"));
  // Another station set roll.kp to 0.9 and yaw.kp to 3: the roll edit is applied, the pitch
  // edit stays pending, and yaw shows the new value.
  p.setAgent({"control.roll.kp=0.9", "control.yaw.kp=3"});
  EXPECT_FALSE(p.model.editOf(p.at("control.roll.kp")));
  EXPECT_EQ(p.model.editOf(p.at("control.pitch.kd")), "0.7");
  EXPECT_EQ(p.model.agentValue(p.at("control.yaw.kp")), "3");
  EXPECT_TRUE(p.model.differsFromDefault(p.at("control.yaw.kp")));
}

TEST(Parameters, ASavedFileIsAConfigurationTheAgentLoads) {
  AgentParams p({"control.yaw.kp=3"});
  EXPECT_FALSE(p.model.edit("control.roll.kp", "0.9"));
  EXPECT_FALSE(p.model.edit("camera.rate_hz", "30"));
  EXPECT_FALSE(p.model.edit("agent.clock", "realtime"));
  EXPECT_FALSE(p.model.edit("sim.wind.mean_world_m_s", "[0.5, 0, 0]"));
  const auto dir = std::filesystem::temp_directory_path();
  for (bool only_changed : {true, false}) {
    auto text = p.model.toConfigFile(only_changed);
    ASSERT_TRUE(text) << text.error();
    const auto path =
        dir / ("pingpose_gs_params_" + std::to_string(::getpid()) + (only_changed ? "a" : "b"));
    { std::ofstream(path) << text.value(); }
    auto c = agent::loadAgentConfig(path.string());
    std::filesystem::remove(path);
    ASSERT_TRUE(c) << c.error() << "\n" << text.value();
    EXPECT_EQ(c.value().control.roll.kp, 0.9);
    EXPECT_EQ(c.value().control.yaw.kp, 3);
    EXPECT_EQ(c.value().camera.rate_hz, 30);
    EXPECT_EQ(c.value().clock, agent::ClockMode::kRealtime);
    EXPECT_EQ(c.value().sim.wind.mean_world_m_s.x(), 0.5);
    // Only the changed keys, or all; each with its unit, live mark and description.
    EXPECT_EQ(text.value().find("pitch:") == std::string::npos, only_changed) << text.value();
    EXPECT_NE(text.value().find("kp: 0.9  # [rad/m] (live) proportional gain"), std::string::npos)
        << text.value();
  }
}

TEST(Parameters, ALoadedFileBecomesPendingEditsOrIsRefusedWhole) {
  AgentParams p;
  auto bad = p.model.loadConfigFile("control:\n  roll:\n    kp: 0.9\n    kq: 1\n");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error(), "control.roll.kq: unknown key");
  EXPECT_TRUE(p.model.edits().empty());
  bad = p.model.loadConfigFile("camera: {rate_hz: -1}\n");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error(), "camera.rate_hz: must be in (0, 1000], not -1");
  auto n = p.model.loadConfigFile("control:\n  roll: {kp: 0.9, ki: 0.4}\ncamera: {rate_hz: 30}\n");
  ASSERT_TRUE(n) << n.error();
  EXPECT_EQ(n.value(), 2u);  // ki is the agent's already
  EXPECT_EQ(p.model.editOf(p.at("camera.rate_hz")), "30");
}

TEST(Gains, LargeChangesAreListedForConfirmation) {
  auto loaded = agent::loadAgentConfig(agent::defaultConfigPath());
  ASSERT_TRUE(loaded);
  auto g = gainsFromAgentConfig(agent::dumpAgentConfig(loaded.value()));
  ASSERT_TRUE(g);
  GainSet after = g.value();
  after[protocol::Axis::kThrust].kp = 500;
  after[protocol::Axis::kRoll].kd = 0.9;  // x1.5: not large
  after[protocol::Axis::kYaw].kd = 0.1;   // from 0
  EXPECT_EQ(largeGainChanges(g.value(), after),
            (std::vector<std::string>{"yaw.kd 0 -> 0.1", "thrust.kp 6 -> 500"}));
}

}  // namespace
}  // namespace pingpose::gs
