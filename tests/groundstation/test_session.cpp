#include <gtest/gtest.h>

#include "pingpose/gs/session.hpp"

namespace pingpose::gs {
namespace {

CommandUpdate sent(std::uint64_t ticket, protocol::CommandKind kind, const std::string& d) {
  CommandUpdate u;
  u.ticket = ticket;
  u.command_id = static_cast<std::uint32_t>(100 + ticket);
  u.kind = kind;
  u.phase = CommandUpdate::Phase::kSent;
  u.description = d;
  return u;
}

CommandUpdate acked(std::uint64_t ticket, protocol::CommandKind kind, protocol::Ack ack) {
  CommandUpdate u;
  u.ticket = ticket;
  u.kind = kind;
  u.phase = CommandUpdate::Phase::kAck;
  ack.kind = kind;
  u.ack = ack;
  return u;
}

TEST(CommandTracker, FollowsProgressAndIgnoresStaleRepeats) {
  CommandTracker t;
  t.apply(sent(1, protocol::CommandKind::kTakeOff, "take_off 0.80 m"));
  EXPECT_EQ(t.find(1)->phase, CommandPhase::kSent);
  t.apply(acked(1, protocol::CommandKind::kTakeOff, protocol::Ack::inProgress("climbing")));
  EXPECT_EQ(t.find(1)->phase, CommandPhase::kInProgress);
  t.apply(acked(1, protocol::CommandKind::kTakeOff, protocol::Ack::accepted()));
  EXPECT_EQ(t.find(1)->phase, CommandPhase::kInProgress);
  t.apply(acked(1, protocol::CommandKind::kTakeOff, protocol::Ack::done()));
  EXPECT_EQ(t.find(1)->phase, CommandPhase::kDone);
  // A repeat answer to a retry cannot move it back.
  t.apply(acked(1, protocol::CommandKind::kTakeOff, protocol::Ack::inProgress("climbing")));
  EXPECT_EQ(t.find(1)->phase, CommandPhase::kDone);
  // A timeout after the answer changes nothing.
  CommandUpdate timeout;
  timeout.ticket = 1;
  timeout.phase = CommandUpdate::Phase::kTimedOut;
  t.apply(timeout);
  EXPECT_EQ(t.find(1)->phase, CommandPhase::kDone);

  t.apply(sent(2, protocol::CommandKind::kArm, "arm"));
  t.apply(acked(2, protocol::CommandKind::kArm, protocol::Ack::rejected("not idle")));
  ASSERT_NE(t.latest(protocol::CommandKind::kArm), nullptr);
  EXPECT_EQ(describe(*t.latest(protocol::CommandKind::kArm)), "arm: rejected (not idle)");
  EXPECT_EQ(t.records().size(), 2u);
}

TEST(CommandTracker, DescribesArguments) {
  EXPECT_EQ(describe(protocol::CommandBody{protocol::TakeOffCmd{0.8}}), "take_off 0.80 m");
  EXPECT_EQ(describe(protocol::CommandBody{protocol::LandCmd{}}), "land");
  EXPECT_EQ(describe(protocol::CommandBody{protocol::EmergencyStopCmd{}}), "emergency_stop");
}

TEST(GroundSession, DispatchesItemsAndLogsLinkChanges) {
  GroundSession session;
  std::vector<TelemetryItem> items;
  LinkStatus up;
  up.state = LinkStatus::State::kConnected;
  items.push_back(up);
  for (int i = 1; i <= 10; ++i) {
    protocol::StateMessage s;
    s.time_us = static_cast<std::uint64_t>(i) * 16667;
    s.flight_state = protocol::FlightState::kArmed;
    items.push_back(s);
  }
  protocol::Thumbnail th;
  th.time_us = 5 * 16667 + 100;
  th.width_px = 160;
  items.push_back(th);
  items.push_back(protocol::Event{1000, protocol::Severity::kWarning, "wind gust"});
  LinkStatus lost;
  lost.state = LinkStatus::State::kLost;
  items.push_back(lost);
  items.push_back(sent(1, protocol::CommandKind::kSetSetpoint, "set_setpoint"));
  items.push_back(acked(1, protocol::CommandKind::kSetSetpoint,
                        protocol::Ack::rejected("set_setpoint: z_m = 5 outside [0, 3]")));
  session.ingest(items);

  EXPECT_EQ(session.store().size(), 10u);
  EXPECT_EQ(session.flightState(), protocol::FlightState::kArmed);
  ASSERT_TRUE(session.thumbnail());
  const auto* near = session.stateNear(session.thumbnail()->time_us);
  ASSERT_NE(near, nullptr);
  EXPECT_EQ(near->time_us, 5u * 16667);
  EXPECT_EQ(session.link().state, LinkStatus::State::kLost);
  // link up, agent event, link lost, rejection.
  ASSERT_EQ(session.events().size(), 4u);
  EXPECT_TRUE(session.events()[0].local);
  EXPECT_EQ(session.events()[1].event.text, "wind gust");
  EXPECT_NE(session.events()[2].event.text.find("link lost"), std::string::npos);
  EXPECT_NE(session.events()[3].event.text.find("outside [0, 3]"), std::string::npos);
}

TEST(ItemQueue, BoundsQueuedStatesButKeepsEverythingElse) {
  ItemQueue q(3);
  for (int i = 0; i < 5; ++i) {
    protocol::StateMessage s;
    s.time_us = static_cast<std::uint64_t>(i);
    q.push(s);
    q.push(protocol::Event{});
  }
  std::vector<TelemetryItem> out;
  q.drainInto(out);
  EXPECT_EQ(q.droppedStates(), 2u);
  int states = 0, events = 0;
  for (const auto& i : out) {
    if (const auto* s = std::get_if<protocol::StateMessage>(&i)) {
      EXPECT_GE(s->time_us, 2u);
      ++states;
    } else {
      ++events;
    }
  }
  EXPECT_EQ(states, 3);
  EXPECT_EQ(events, 5);
  EXPECT_EQ(q.size(), 0u);
}

}  // namespace
}  // namespace pingpose::gs
