// What the operator must not miss (operator_state.hpp), on constructed sessions: the reason of
// a failsafe, crash or emergency stop from the agent's transition events, the pre-arm
// checklist's texts and levels, the states in which quitting asks, stale data.
#include <gtest/gtest.h>

#include "pingpose/gs/operator_state.hpp"

namespace pingpose::gs {
namespace {

using FS = protocol::FlightState;

protocol::StateMessage state(std::uint64_t t_us, FS fs, bool pose_valid = true) {
  protocol::StateMessage s;
  s.time_us = t_us;
  s.flight_state = fs;
  s.pose_valid = pose_valid;
  s.confidence = pose_valid ? 0.93 : 0.0;
  return s;
}

LinkStatus link(LinkStatus::State st, double rate_hz = 60, double loss = 0) {
  LinkStatus l;
  l.state = st;
  l.state_rate_hz = rate_hz;
  l.loss_percent = loss;
  l.diagnosis = st == LinkStatus::State::kConnected ? protocol::AgentLinkStatus::kConnected
                                                    : protocol::AgentLinkStatus::kLost;
  return l;
}

protocol::Event event(std::uint64_t t_us, const std::string& text) {
  return {t_us, protocol::Severity::kWarning, text};
}

TEST(StateReason, TheAgentsTransitionEventNamesTheFailsafe) {
  GroundSession s;
  s.ingest(link(LinkStatus::State::kConnected));
  s.ingest(state(1000, FS::kHovering));
  EXPECT_FALSE(stateReason(s));  // nothing to explain while hovering
  s.ingest(event(2000, "flight state taking_off -> hovering (take-off height reached)"));
  s.ingest(event(3000,
                 "flight state hovering -> failsafe (failsafe: link silent, holding "
                 "position)"));
  s.ingest(event(3000, "vehicle: battery low"));  // the vehicle's own events are skipped
  s.ingest(state(3000, FS::kFailsafe));
  ASSERT_TRUE(stateReason(s));
  EXPECT_EQ(*stateReason(s), "failsafe: link silent, holding position");
  // Crashed, then reset to idle: no reason shown any more.
  s.ingest(event(4000, "flight state failsafe -> crashed (crash: tilt 95 deg)"));
  s.ingest(state(4000, FS::kCrashed));
  EXPECT_EQ(stateReason(s).value_or(""), "crash: tilt 95 deg");
  s.ingest(event(5000, "flight state crashed -> idle (reset by command)"));
  s.ingest(state(5000, FS::kIdle));
  EXPECT_FALSE(stateReason(s));
  // A latched state whose event came before this station connected: unknown, not a guess.
  GroundSession late;
  late.ingest(state(1000, FS::kEmergencyStopped));
  EXPECT_FALSE(stateReason(late));
}

TEST(PreArmChecklist, PoseLinkAutopilotAndState) {
  GroundSession s;
  // Replay or no link: nothing is ready.
  EXPECT_FALSE(preArmChecklist(s, false).ready);
  EXPECT_EQ(preArmChecklist(s, false).check("link")->value, "no link");

  s.ingest(link(LinkStatus::State::kConnected));
  s.ingest(state(1000, FS::kIdle, false));
  auto c = preArmChecklist(s, true);
  EXPECT_FALSE(c.ready);
  EXPECT_EQ(c.check("pose")->value, "pattern not found");
  EXPECT_EQ(c.check("pose")->level, PanelLevel::kBad);
  EXPECT_EQ(c.check("link")->value, "60 msg/s, loss 0.0 %");
  EXPECT_EQ(c.check("link")->level, PanelLevel::kGood);
  EXPECT_EQ(c.check("autopilot")->level, PanelLevel::kNeutral);  // the simulator: none
  EXPECT_EQ(c.check("state")->value, "idle");
  EXPECT_EQ(c.problems(), "Pose: pattern not found");

  s.ingest(state(2000, FS::kIdle, true));
  c = preArmChecklist(s, true);
  EXPECT_TRUE(c.ready);
  EXPECT_EQ(c.check("pose")->value, "found, confidence 0.93");
  EXPECT_EQ(c.problems(), "");

  // A weak link is a warning, not a refusal; a latched state is.
  s.ingest(link(LinkStatus::State::kConnected, 14, 12.5));
  s.ingest(state(3000, FS::kEmergencyStopped));
  c = preArmChecklist(s, true);
  EXPECT_EQ(c.check("link")->level, PanelLevel::kWarning);
  EXPECT_EQ(c.check("link")->value, "14 msg/s, loss 12.5 % (weak)");
  EXPECT_EQ(c.check("state")->value, "emergency_stopped: send Reset first");
  EXPECT_FALSE(c.ready);
  EXPECT_EQ(c.problems(),
            "Link: 14 msg/s, loss 12.5 % (weak)\nState: emergency_stopped: send Reset first");

  // An autopilot: its headline and level; lost link: bad.
  protocol::AutopilotStatus ap;
  ap.time_us = 3000;
  ap.connected = true;
  ap.autopilot = "PX4";
  ap.mode = "POSCTL";
  ap.system_status = protocol::AutopilotSystemStatus::kStandby;
  s.ingest(ap);
  c = preArmChecklist(s, true);
  EXPECT_NE(c.check("autopilot")->value.find("PX4"), std::string::npos);
  s.ingest(link(LinkStatus::State::kLost));
  c = preArmChecklist(s, true);
  EXPECT_EQ(c.check("link")->value, "LINK LOST");
  EXPECT_EQ(c.check("autopilot")->level, PanelLevel::kBad);
}

TEST(OperatorState, QuitAsksWhileTheVehicleIsActiveAndLostLinkMeansStale) {
  for (FS fs : {FS::kArmed, FS::kTakingOff, FS::kHovering, FS::kLanding, FS::kFailsafe})
    EXPECT_TRUE(vehicleActive(fs)) << protocol::toString(fs);
  for (FS fs : {FS::kIdle, FS::kLanded, FS::kEmergencyStopped, FS::kCrashed})
    EXPECT_FALSE(vehicleActive(fs)) << protocol::toString(fs);
  EXPECT_FALSE(vehicleActive(std::nullopt));
  GroundSession s;
  s.ingest(link(LinkStatus::State::kConnected));
  EXPECT_FALSE(dataStale(s));
  s.ingest(link(LinkStatus::State::kLost));
  EXPECT_TRUE(dataStale(s));
}

}  // namespace
}  // namespace pingpose::gs
