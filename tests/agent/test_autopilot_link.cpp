// The vehicle's autopilot on the ground-station link and in the onboard log: the agent flies
// the simulated PX4 behind real UDP (vehicle.type mavlink, sim.autopilot.type px4) in
// lockstep, the link server sends its status (on change, at 1 Hz) and its events
// ("vehicle: ..."); with the simulator as the vehicle nothing of it goes out.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "link_rig.hpp"
#include "pingpose/agent/onboard_log.hpp"
#include "pingpose/agent/sim_world.hpp"
#include "pingpose/session/reader.hpp"

namespace pingpose::agent {
namespace {

const std::vector<std::string> kPx4 = {"agent.clock=lockstep", "vehicle=mavlink",
                                       "vehicle.mavlink.url=udp-listen:127.0.0.1:0",
                                       "sim.autopilot.type=px4"};

struct Received {
  std::vector<protocol::AutopilotStatus> statuses;
  std::vector<protocol::Event> events;
  bool anyEvent(const std::string& prefix) const {
    return std::any_of(events.begin(), events.end(),
                       [&](const auto& e) { return e.text.rfind(prefix, 0) == 0; });
  }
};

void listen(Rig& rig, Received* r) {
  rig.gs->onAutopilotStatus([r](const protocol::AutopilotStatus& a) { r->statuses.push_back(a); });
  rig.gs->onEvent([r](const protocol::Event& e) { r->events.push_back(e); });
}

TEST(AutopilotLink, TheStatusGoesOutOnChangeAndAtOneHertzAndTheEventsAsVehicleEvents) {
  Rig rig(false, kPx4);
  Received got;
  listen(rig, &got);
  for (int i = 0; i < 180; ++i) rig.tick();  // 3 s on the ground
  ASSERT_FALSE(got.statuses.empty());
  const auto& idle = got.statuses.back();
  EXPECT_TRUE(idle.connected);
  EXPECT_EQ(idle.autopilot, "PX4");
  EXPECT_FALSE(idle.armed);
  EXPECT_EQ(idle.phase, "idle");
  EXPECT_EQ(idle.landed_state, protocol::LandedState::kOnGround);
  EXPECT_NEAR(idle.battery_voltage_v, 12.6, 0.01);
  EXPECT_EQ(idle.link.rfind("udp-listen:127.0.0.1:", 0), 0u) << idle.link;
  EXPECT_TRUE(got.anyEvent("vehicle: autopilot found: PX4")) << got.events.size();

  // Hand-over: arm streams set-points, asks for OFFBOARD, then arms the autopilot.
  const auto ack = command(rig, protocol::ArmCmd{}, 60, false);
  ASSERT_TRUE(ack && ack->status == protocol::AckStatus::kAccepted);
  for (int i = 0; i < 600 && !(got.statuses.back().phase == "engaged"); ++i) rig.tick();
  const auto& engaged = got.statuses.back();
  EXPECT_EQ(engaged.phase, "engaged");
  EXPECT_TRUE(engaged.armed);
  EXPECT_EQ(engaged.mode, "OFFBOARD");
  EXPECT_EQ(engaged.custom_mode, 393216u);
  EXPECT_TRUE(got.anyEvent("vehicle: autopilot: mode OFFBOARD"));
  EXPECT_TRUE(got.anyEvent("vehicle: autopilot engaged"));
  const std::vector<std::string> phases = [&] {
    std::vector<std::string> p;
    for (const auto& s : got.statuses)
      if (p.empty() || p.back() != s.phase) p.push_back(s.phase);
    return p;
  }();
  EXPECT_EQ(phases, (std::vector<std::string>{"idle", "streaming set-points",
                                              "control mode requested", "arming", "engaged"}));
  for (int i = 0; i < 120; ++i) rig.tick();

  // At least at 1 Hz (agent time); more often only for a change, far below the tick rate.
  for (std::size_t k = 1; k < got.statuses.size(); ++k)
    EXPECT_LE(got.statuses[k].time_us - got.statuses[k - 1].time_us, 1000000u) << k;
  const double seconds = static_cast<double>(rig.ticks) / 60.0;
  EXPECT_GE(static_cast<double>(got.statuses.size()), seconds - 1);
  EXPECT_LE(static_cast<double>(got.statuses.size()), seconds + 12);
}

TEST(AutopilotLink, TheSimulatedVehicleHasNoAutopilotToReport) {
  Rig rig(false, {"agent.clock=lockstep"});
  Received got;
  listen(rig, &got);
  ASSERT_TRUE(command(rig, protocol::ArmCmd{}, 60, false));
  for (int i = 0; i < 180; ++i) rig.tick();
  ASSERT_TRUE(rig.gs->latestState().has_value());
  EXPECT_TRUE(got.statuses.empty());
  EXPECT_FALSE(rig.gs->latestAutopilot().has_value());
  EXPECT_FALSE(got.anyEvent("vehicle: "));
  EXPECT_TRUE(got.anyEvent("flight state idle -> armed"));
}

TEST(AutopilotLink, TheOnboardLogHoldsTheStatusAndTheVehicleEvents) {
  auto c = loadAgentConfig(defaultConfigPath(), kPx4);
  ASSERT_TRUE(c.ok()) << c.error();
  const fs::path path =
      fs::temp_directory_path() / ("pingpose_autopilot_" + std::to_string(getpid()) + ".ppsession");
  fs::remove(path);
  auto rt = AgentRuntime::create(c.value());
  ASSERT_TRUE(rt.ok()) << rt.error();
  TelemetryBuilder telemetry(&rt.value()->agent(), rt.value()->sim(), 0.0, 160, 120, 70);
  std::size_t sent = 0;
  {
    auto log = OnboardLog::create(path.string(), c.value());
    ASSERT_TRUE(log.ok()) << log.error();
    for (int i = 0; i < 300; ++i) {
      if (i == 60) {
        ASSERT_TRUE(rt.value()->agent().flight().arm().accepted);
      }
      ASSERT_TRUE(rt.value()->step(true));
      const TelemetryOutput& out = telemetry.build(rt.value()->agent().last());
      if (out.autopilot) ++sent;
      log.value()->write(out);
    }
  }
  auto r = session::SessionReader::open(path.string());
  ASSERT_TRUE(r.ok()) << r.error();
  const auto& s = *r.value();
  EXPECT_GE(sent, 5u);
  EXPECT_EQ(s.countOf(session::ItemKind::kAutopilot), sent);
  const auto last = s.item(s.itemsOf(session::ItemKind::kAutopilot).back());
  ASSERT_TRUE(last);
  EXPECT_EQ(std::get<protocol::AutopilotStatus>(last->value).autopilot, "PX4");
  bool vehicle_event = false;
  for (std::size_t i : s.itemsOf(session::ItemKind::kEvent))
    vehicle_event = vehicle_event ||
                    std::get<protocol::Event>(s.item(i)->value).text.rfind("vehicle: ", 0) == 0;
  EXPECT_TRUE(vehicle_event);
  fs::remove(path);
}

// The simulator's vehicle with a scripted autopilot report.
class ScriptedAutopilot final : public VehicleLink {
 public:
  explicit ScriptedAutopilot(SimWorld* world) : sim_(world) {}
  void send(const VehicleCommand& c, std::uint64_t t) override { sim_.send(c, t); }
  std::string describe() const override { return "scripted autopilot"; }
  const AutopilotReport* autopilotReport() const override { return &report; }
  AutopilotReport report;

 private:
  SimVehicle sim_;
};

TEST(AutopilotLink, ABatteryChangeAloneIsRateLimitedAnyOtherChangeGoesOutInItsTick) {
  auto c = loadAgentConfig(defaultConfigPath(), {"agent.clock=lockstep"});
  ASSERT_TRUE(c.ok()) << c.error();
  SimWorld world(c.value(), c.value().sim);
  SimCamera camera(&world);
  ScriptedAutopilot vehicle(&world);
  LockstepClock clock;
  Agent agent(c.value(), &camera, &vehicle, &clock);
  TelemetryBuilder telemetry(&agent, nullptr, 0.0, 160, 120, 70);
  vehicle.report.connected = true;
  vehicle.report.autopilot = "ArduPilot";
  vehicle.report.mode = "STABILIZE";
  std::vector<std::uint64_t> sent_us;
  std::vector<std::string> sent_modes;
  std::vector<bool> with_heartbeat;
  for (int i = 0; i < 180; ++i) {
    vehicle.report.battery_v = 16.8 - 0.01 * i;  // a new reading every tick
    if (i == 91) vehicle.report.mode = "GUIDED_NOGPS";
    const auto t_us = frameTimeUs(static_cast<std::uint64_t>(i), c.value().camera.rate_hz);
    clock.waitUntilUs(t_us);
    ASSERT_TRUE(agent.tick(true, t_us));
    const TelemetryOutput& out = telemetry.build(agent.last());
    if (!out.autopilot) continue;
    sent_us.push_back(out.autopilot->time_us);
    sent_modes.push_back(out.autopilot->mode);
    with_heartbeat.push_back(out.heartbeat.has_value());
    EXPECT_NEAR(out.autopilot->battery_voltage_v, vehicle.report.battery_v, 1e-12);
  }
  // 3 s of a battery reading per tick: 10 Hz, plus the mode change in its own tick and the
  // 1 Hz ones with the heartbeat.
  ASSERT_GE(sent_us.size(), 28u);
  EXPECT_LE(sent_us.size(), 34u);
  const auto mode_at = std::find(sent_modes.begin(), sent_modes.end(), "GUIDED_NOGPS");
  ASSERT_NE(mode_at, sent_modes.end());
  EXPECT_EQ(sent_us[static_cast<std::size_t>(mode_at - sent_modes.begin())],
            frameTimeUs(91, c.value().camera.rate_hz));
  for (std::size_t k = 1; k < sent_us.size(); ++k) {
    if (k == static_cast<std::size_t>(mode_at - sent_modes.begin()) || with_heartbeat[k]) continue;
    EXPECT_GE(sent_us[k] - sent_us[k - 1], kAutopilotMinPeriodUs) << k;
  }
}

TEST(AutopilotLink, MavlinkSeveritiesMapOntoTheFiveEventSeverities) {
  using protocol::Severity;
  const Severity want[8] = {Severity::kCritical, Severity::kCritical, Severity::kCritical,
                            Severity::kError,    Severity::kWarning,  Severity::kInfo,
                            Severity::kInfo,     Severity::kDebug};
  for (int s = 0; s < 8; ++s) EXPECT_EQ(severityFromMavlink(s), want[s]) << s;

  AutopilotReport report;
  report.system_status = 200;  // a MAV_STATE this protocol does not name
  report.landed_state = 9;
  report.battery_remaining_pct = -1;
  const auto a = toAutopilotStatus(report, 5);
  EXPECT_EQ(a.system_status, protocol::AutopilotSystemStatus::kUninit);
  EXPECT_EQ(a.landed_state, protocol::LandedState::kUndefined);
  EXPECT_TRUE(std::isnan(a.battery_remaining_pct));
  EXPECT_TRUE(std::isnan(a.battery_voltage_v));
}

}  // namespace
}  // namespace pingpose::agent
