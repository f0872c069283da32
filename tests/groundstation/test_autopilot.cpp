// The vehicle's autopilot in the ground station's core, without Qt: the session keeps its
// latest status (forgotten when the agent restarts) and marks the vehicle's events; the
// panel model gives the rows and levels the window shows; the status arrives through a live
// LinkClient and through a replayed session.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "pingpose/gs/autopilot_panel.hpp"
#include "pingpose/gs/link_client.hpp"
#include "pingpose/gs/replay_source.hpp"
#include "pingpose/gs/session.hpp"
#include "pingpose/session/synthetic.hpp"
#include "test_agent.hpp"

namespace pingpose::gs {
namespace {

namespace fs = std::filesystem;
using protocol::AutopilotStatus;

AutopilotStatus px4Engaged(std::uint64_t time_us) {
  AutopilotStatus a;
  a.time_us = time_us;
  a.connected = true;
  a.armed = true;
  a.system_status = protocol::AutopilotSystemStatus::kActive;
  a.landed_state = protocol::LandedState::kInAir;
  a.custom_mode = 393216;
  a.battery_voltage_v = 16.2;
  a.battery_remaining_pct = 87;
  a.autopilot = "PX4";
  a.mode = "OFFBOARD";
  a.phase = "engaged";
  a.link = "udp-listen:0.0.0.0:14540";
  return a;
}

protocol::StateMessage stateAt(std::uint64_t time_us) {
  protocol::StateMessage s;
  s.time_us = time_us;
  s.flight_state = protocol::FlightState::kHovering;
  return s;
}

TEST(AutopilotSession, KeepsTheLatestStatusAndMarksTheVehiclesEvents) {
  GroundSession s;
  EXPECT_FALSE(s.autopilot());
  EXPECT_FALSE(s.autopilotAgeS());
  s.ingest(stateAt(1'000'000));
  s.ingest(px4Engaged(1'000'000));
  ASSERT_TRUE(s.autopilot());
  EXPECT_EQ(s.autopilot()->mode, "OFFBOARD");
  EXPECT_EQ(s.autopilotVersion(), 1u);
  EXPECT_EQ(*s.autopilotAgeS(), 0.0);
  s.ingest(stateAt(2'500'000));
  EXPECT_DOUBLE_EQ(*s.autopilotAgeS(), 1.5);

  s.ingest(protocol::Event{2'500'000, protocol::Severity::kWarning,
                           "vehicle: autopilot: Preflight Fail: Accel uncalibrated"});
  s.ingest(protocol::Event{2'500'000, protocol::Severity::kInfo, "pattern found"});
  ASSERT_EQ(s.events().size(), 2u);
  EXPECT_TRUE(s.events()[0].vehicle);
  EXPECT_FALSE(s.events()[0].local);
  EXPECT_FALSE(s.events()[1].vehicle);

  // The agent restarted (its clock went back): its old autopilot is not shown as current.
  s.ingest(stateAt(10'000));
  EXPECT_FALSE(s.autopilot());
  EXPECT_EQ(s.autopilotVersion(), 2u);
  s.ingest(px4Engaged(20'000));
  EXPECT_TRUE(s.autopilot());

  // So after a new session id (a restart the clock does not show).
  LinkStatus l;
  l.state = LinkStatus::State::kConnected;
  l.session_id = 1;
  s.ingest(l);
  l.session_id = 2;
  s.ingest(l);
  EXPECT_FALSE(s.autopilot());
}

TEST(AutopilotPanelModel, AnEngagedPx4) {
  const AutopilotPanel p = autopilotPanel(px4Engaged(0), 0.2, kAutopilotStaleS);
  ASSERT_TRUE(p.present);
  EXPECT_EQ(p.headline, "PX4 OFFBOARD ARMED 87 %");
  EXPECT_EQ(p.headline_level, PanelLevel::kGood);
  std::vector<std::string> keys;
  for (const auto& r : p.rows) keys.push_back(r.key);
  EXPECT_EQ(keys, (std::vector<std::string>{"link", "autopilot", "mode", "armed", "system",
                                            "landed", "battery", "phase", "transport"}));
  EXPECT_EQ(p.row("link")->value, "up");
  EXPECT_EQ(p.row("link")->level, PanelLevel::kGood);
  EXPECT_EQ(p.row("autopilot")->value, "PX4");
  EXPECT_EQ(p.row("mode")->value, "OFFBOARD (custom_mode 393216)");
  EXPECT_EQ(p.row("armed")->value, "ARMED");
  EXPECT_EQ(p.row("armed")->level, PanelLevel::kGood);  // the agent has it
  EXPECT_EQ(p.row("system")->value, "active");
  EXPECT_EQ(p.row("landed")->value, "in the air");
  EXPECT_EQ(p.row("battery")->value, "16.20 V, 87 %");
  EXPECT_EQ(p.row("battery")->level, PanelLevel::kGood);
  EXPECT_EQ(p.row("phase")->value, "engaged");
  EXPECT_EQ(p.row("transport")->value, "udp-listen:0.0.0.0:14540");
  EXPECT_EQ(p.row("nothing"), nullptr);
}

TEST(AutopilotPanelModel, LostStaleWaitingAndLowBatteryAreCalledOut) {
  EXPECT_FALSE(autopilotPanel(std::nullopt, std::nullopt, kAutopilotStaleS).present);

  AutopilotStatus lost = px4Engaged(0);
  lost.connected = false;
  auto p = autopilotPanel(lost, 0.0, kAutopilotStaleS);
  EXPECT_EQ(p.headline, "AUTOPILOT LOST");
  EXPECT_EQ(p.headline_level, PanelLevel::kBad);
  EXPECT_EQ(p.row("link")->value, "LOST: the autopilot's heartbeat stopped");
  EXPECT_EQ(p.row("link")->level, PanelLevel::kBad);
  // The last known values stay, not vouched for.
  EXPECT_EQ(p.row("armed")->value, "ARMED");
  EXPECT_EQ(p.row("armed")->level, PanelLevel::kNeutral);
  EXPECT_EQ(p.row("battery")->level, PanelLevel::kNeutral);

  p = autopilotPanel(px4Engaged(0), 4.25, kAutopilotStaleS);
  EXPECT_EQ(p.headline, "AUTOPILOT STALE");
  EXPECT_EQ(p.row("link")->value, "no status from the agent for 4.2 s");
  EXPECT_EQ(p.row("link")->level, PanelLevel::kBad);
  EXPECT_EQ(p.row("phase")->level, PanelLevel::kNeutral);

  p = autopilotPanel(px4Engaged(0), 0.0, kAutopilotStaleS, /*agent_link_lost=*/true);
  EXPECT_EQ(p.headline, "AUTOPILOT STALE");
  EXPECT_EQ(p.row("link")->value, "unknown: the link to the agent is lost");
  EXPECT_EQ(p.row("link")->level, PanelLevel::kBad);

  AutopilotStatus waiting;
  waiting.link = "serial:/dev/ttyAMA0:921600";
  waiting.phase = "idle";
  p = autopilotPanel(waiting, 0.0, kAutopilotStaleS);
  EXPECT_EQ(p.headline, "autopilot: no heartbeat");
  EXPECT_EQ(p.row("link")->level, PanelLevel::kWarning);
  EXPECT_EQ(p.row("autopilot")->value, "-");
  EXPECT_EQ(p.row("mode")->value, "-");
  EXPECT_EQ(p.row("battery")->value, "unknown");
  EXPECT_EQ(p.row("battery")->level, PanelLevel::kNeutral);
  EXPECT_EQ(p.row("phase")->level, PanelLevel::kNeutral);

  AutopilotStatus low = px4Engaged(0);
  low.battery_remaining_pct = 22;
  EXPECT_EQ(autopilotPanel(low, 0.0, kAutopilotStaleS).row("battery")->level, PanelLevel::kWarning);
  low.battery_remaining_pct = 9;
  p = autopilotPanel(low, 0.0, kAutopilotStaleS);
  EXPECT_EQ(p.row("battery")->level, PanelLevel::kBad);
  EXPECT_EQ(p.headline_level, PanelLevel::kBad);

  // Armed while the agent does not have the vehicle (a pilot, the autopilot on its own).
  AutopilotStatus pilot = px4Engaged(0);
  pilot.phase = "idle";
  pilot.mode = "POSCTL";
  p = autopilotPanel(pilot, 0.0, kAutopilotStaleS);
  EXPECT_EQ(p.row("armed")->level, PanelLevel::kWarning);
  EXPECT_EQ(p.headline, "PX4 POSCTL ARMED 87 %");

  AutopilotStatus critical = px4Engaged(0);
  critical.system_status = protocol::AutopilotSystemStatus::kCritical;
  critical.phase = "arming";
  p = autopilotPanel(critical, 0.0, kAutopilotStaleS);
  EXPECT_EQ(p.row("system")->level, PanelLevel::kBad);
  EXPECT_EQ(p.row("phase")->level, PanelLevel::kWarning);
}

TEST(AutopilotLinkClient, TheStatusArrivesAsAnItem) {
  const std::string key_path =
      (fs::temp_directory_path() / ("pingpose_gs_ap_" + std::to_string(::getpid()) + ".key"))
          .string();
  fs::remove(key_path);
  auto key = protocol::loadOrCreateKeyFile(key_path);
  ASSERT_TRUE(key) << key.error();
  test::TestAgent agent(key.value());
  LinkClientConfig c;
  c.agent_port = agent.port();
  c.key_path = key_path;
  LinkClient client(c);
  ASSERT_FALSE(client.start());
  GroundSession session;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  std::vector<TelemetryItem> items;
  while (!session.autopilot() && std::chrono::steady_clock::now() < deadline) {
    // Telemetry goes to stations heard from: keep sending until one arrives.
    if (agent.link().groundStationCount(std::chrono::steady_clock::now()) > 0)
      agent.link().sendAutopilotStatus(px4Engaged(42));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    items.clear();
    client.drain(items);
    session.ingest(items);
  }
  ASSERT_TRUE(session.autopilot());
  EXPECT_EQ(session.autopilot()->time_us, 42u);
  EXPECT_EQ(session.autopilot()->link, "udp-listen:0.0.0.0:14540");
  client.stop();
  fs::remove(key_path);
}

TEST(AutopilotReplay, TheSessionShowsTheStatusOfThePlaybackTime) {
  const fs::path path =
      fs::temp_directory_path() / ("pingpose_gs_ap_" + std::to_string(::getpid()) + ".ppsession");
  fs::remove(path);
  session::SessionWriterConfig wc;
  wc.background_flush = false;
  wc.sync_on_close = false;
  {
    auto writer = session::SessionWriter::create(path.string(), wc);
    ASSERT_TRUE(writer) << writer.error();
    session::SyntheticSessionConfig sc;
    sc.duration_s = 20;
    sc.thumbnail_rate_hz = 0;
    sc.with_autopilot = true;
    ASSERT_TRUE(session::writeSyntheticSession(*writer.value(), sc));
    writer.value()->close();
  }
  auto reader = session::SessionReader::open(path.string());
  ASSERT_TRUE(reader) << reader.error();
  ReplaySource replay(reader.value());
  GroundSession gs;
  std::vector<TelemetryItem> items;
  // Hovering (the synthetic flight hovers from 20 % to 75 % of its length).
  replay.seek(replay.startUs() + 10'000'000);
  replay.drain(items);
  gs.ingest(items);
  ASSERT_TRUE(gs.autopilot());
  EXPECT_EQ(gs.autopilot()->phase, "engaged");
  EXPECT_EQ(gs.autopilot()->landed_state, protocol::LandedState::kInAir);
  const auto latest = reader.value()->latestOf(session::ItemKind::kAutopilot, replay.timeUs());
  ASSERT_TRUE(latest);
  EXPECT_EQ(gs.autopilot()->time_us,
            std::get<AutopilotStatus>(reader.value()->item(*latest)->value).time_us);
  EXPECT_LE(*gs.autopilotAgeS(), 1.0);
  bool vehicle_event = false;
  for (const auto& e : gs.events()) vehicle_event = vehicle_event || e.vehicle;
  EXPECT_TRUE(vehicle_event);
  fs::remove(path);
}

}  // namespace
}  // namespace pingpose::gs
