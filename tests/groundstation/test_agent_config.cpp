// The ground station against the agent's own configuration code (pingpose_agent): a saved
// gain preset is a configuration the agent loads (--config), and the visibility envelope the
// ground station builds from get_config is the one the agent checks set-points with.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "pingpose/agent/agent.hpp"
#include "pingpose/agent/config.hpp"
#include "pingpose/gs/gains.hpp"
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
