// Link diagnostics and configuration sync of the ground-station core: what an operator is told
// when the link does not come up (a closed port, another key), the agent's drop counters, the
// latched flight states, and get_config again on reconnection, agent restart and
// configuration change. Real AgentLinks on loopback (test_agent.hpp); waits are bounded by
// deadlines on conditions, never fixed sleeps.
#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>

#include <chrono>
#include <filesystem>
#include <functional>
#include <thread>

#include "pingpose/gs/config_sync.hpp"
#include "pingpose/gs/gains.hpp"
#include "pingpose/gs/link_client.hpp"
#include "pingpose/gs/link_health.hpp"
#include "pingpose/gs/session.hpp"
#include "pingpose/protocol/auth.hpp"
#include "test_agent.hpp"

namespace pingpose::gs {
namespace {

using protocol::AgentLinkStatus;
using protocol::FlightState;

std::string tempKeyPath(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() /
                 ("pingpose_gs_sync_" + name + "_" + std::to_string(::getpid()) + ".key");
  std::filesystem::remove(p);
  return p.string();
}

// A UDP port nothing listens on: bound, read, released.
std::uint16_t closedPort() {
  boost::asio::io_context io;
  boost::asio::ip::udp::socket s(
      io, boost::asio::ip::udp::endpoint(boost::asio::ip::make_address("127.0.0.1"), 0));
  return s.local_endpoint().port();
}

// A ground station: a LinkClient and the GroundSession it feeds.
struct Station {
  explicit Station(LinkClientConfig c) : client(std::move(c)) {}
  void pump() {
    items.clear();
    client.drain(items);
    session.ingest(items);
  }
  LinkClient client;
  GroundSession session;
  ConfigSync sync;
  std::vector<TelemetryItem> items;
};

LinkClientConfig clientConfig(std::uint16_t port, const std::string& key_path) {
  LinkClientConfig c;
  c.agent_port = port;
  c.key_path = key_path;
  c.agent_timeout_s = 0.5;
  c.status_period_s = 0.05;
  return c;
}

// Pumps the stations until cond() holds; false after 5 s.
bool waitFor(std::initializer_list<Station*> stations, const std::function<bool()>& cond) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (std::chrono::steady_clock::now() < deadline) {
    for (Station* s : stations) s->pump();
    if (cond()) return true;
    std::this_thread::yield();
  }
  return false;
}

TEST(LinkHealth, DropsNameOnlyTheNonZeroReasons) {
  protocol::LinkStats s;
  s.dropped.assign(protocol::kDropReasonCount - 1, 0);
  EXPECT_EQ(describeDrops(s), "dropped: none");
  s.dropped[static_cast<int>(protocol::DropReason::kBadTag) - 1] = 12;
  s.dropped[static_cast<int>(protocol::DropReason::kReplayed) - 1] = 1;
  EXPECT_EQ(describeDrops(s), "dropped: bad_tag 12, replayed 1");
  s.dropped.push_back(3);  // a reason this build does not know yet
  EXPECT_EQ(describeDrops(s), "dropped: bad_tag 12, replayed 1, reason 12 3");
  s.received = 20;
  s.accepted = 7;
  s.ground_stations = 1;
  EXPECT_EQ(describeAgentCounters(s),
            "agent link: received 20, accepted 7, duplicate commands 0, 1 ground station");
}

TEST(LinkHealth, ResetIsAllowedWhenLatchedIdleOrLanded) {
  EXPECT_TRUE(isLatched(FlightState::kEmergencyStopped));
  EXPECT_TRUE(isLatched(FlightState::kCrashed));
  EXPECT_FALSE(isLatched(FlightState::kFailsafe));
  for (auto s : {FlightState::kEmergencyStopped, FlightState::kCrashed, FlightState::kIdle,
                 FlightState::kLanded})
    EXPECT_TRUE(resetAllowed(s)) << toString(s);
  for (auto s : {FlightState::kArmed, FlightState::kTakingOff, FlightState::kHovering,
                 FlightState::kLanding, FlightState::kFailsafe})
    EXPECT_FALSE(resetAllowed(s)) << toString(s);
  EXPECT_FALSE(resetAllowed(std::nullopt));
}

TEST(GroundSessionState, FallsBackToTheHeartbeatsFlightState) {
  GroundSession session;
  LinkStatus l;
  l.state = LinkStatus::State::kConnected;
  l.agent_flight_state = FlightState::kCrashed;
  session.ingest(l);
  EXPECT_EQ(session.flightState(), FlightState::kCrashed);
  protocol::StateMessage s;
  s.flight_state = FlightState::kEmergencyStopped;
  session.ingest(s);
  EXPECT_EQ(session.flightState(), FlightState::kEmergencyStopped);
}

// The rules alone, on constructed link states and command answers.
TEST(ConfigSyncRules, FetchesOnConnectRestartVersionChangeAndNoAnswer) {
  ConfigSync sync;
  CommandTracker commands;
  LinkStatus l;
  l.state = LinkStatus::State::kConnecting;
  EXPECT_FALSE(sync.due(l, commands));
  l.state = LinkStatus::State::kConnected;
  l.session_id = 0x1234;
  l.config_version = 3;
  auto reason = sync.due(l, commands);
  ASSERT_TRUE(reason);
  EXPECT_EQ(*reason, "connected");
  auto update = [](std::uint64_t ticket, CommandUpdate::Phase phase) {
    CommandUpdate u;
    u.ticket = ticket;
    u.command_id = 10 + static_cast<std::uint32_t>(ticket);
    u.kind = protocol::CommandKind::kGetConfig;
    u.phase = phase;
    u.ack.kind = u.kind;
    u.description = "get_config";
    return u;
  };
  auto send = [&](std::uint64_t ticket) {
    sync.sent(ticket);
    commands.apply(update(ticket, CommandUpdate::Phase::kSent));
  };
  auto answer = [&](std::uint64_t ticket) {
    commands.apply(update(ticket, CommandUpdate::Phase::kAck));
  };
  send(1);
  EXPECT_FALSE(sync.due(l, commands));
  // A change while the fetch is unanswered waits for its answer, then fetches again.
  l.config_version = 4;
  EXPECT_FALSE(sync.due(l, commands));
  answer(1);
  reason = sync.due(l, commands);
  ASSERT_TRUE(reason);
  EXPECT_EQ(*reason, "configuration version 3 -> 4");
  send(2);
  answer(2);
  EXPECT_FALSE(sync.due(l, commands));
  EXPECT_FALSE(sync.due(l, commands));
  // The agent restarted: a new session.
  l.session_id = 0x5678;
  l.config_version = 0;
  reason = sync.due(l, commands);
  ASSERT_TRUE(reason);
  EXPECT_EQ(*reason, "the agent restarted");
  send(3);
  // No answer after all retries: asked again.
  commands.apply(update(3, CommandUpdate::Phase::kTimedOut));
  reason = sync.due(l, commands);
  ASSERT_TRUE(reason);
  EXPECT_EQ(*reason, "no answer to get_config");
  send(4);
  answer(4);
  EXPECT_FALSE(sync.due(l, commands));
  // Lost and back: fetched again although nothing changed.
  l.state = LinkStatus::State::kLost;
  EXPECT_FALSE(sync.due(l, commands));
  l.state = LinkStatus::State::kConnected;
  reason = sync.due(l, commands);
  ASSERT_TRUE(reason);
  EXPECT_EQ(*reason, "connected");
}

TEST(LinkDiagnosis, AClosedPortSaysNoAgentThere) {
  const std::string key = tempKeyPath("closed");
  ASSERT_TRUE(protocol::loadOrCreateKeyFile(key));  // ground stations never create one
  const std::uint16_t port = closedPort();
  Station gs(clientConfig(port, key));
  ASSERT_FALSE(gs.client.start());
  ASSERT_TRUE(waitFor({&gs}, [&] {
    return gs.session.link().diagnosis == AgentLinkStatus::kNoAgent;
  })) << gs.session.link().diagnosis_text;
  const std::string& text = gs.session.link().diagnosis_text;
  EXPECT_NE(text.find("no agent at 127.0.0.1:" + std::to_string(port)), std::string::npos) << text;
  EXPECT_NE(gs.session.link().state, LinkStatus::State::kConnected);
  // The event log says it once.
  int said = 0;
  for (const auto& e : gs.session.events()) said += e.event.text == text;
  EXPECT_EQ(said, 1);
  gs.client.stop();
  std::filesystem::remove(key);
}

TEST(LinkDiagnosis, AnAgentWithAnotherKeySaysSo) {
  const std::string agent_key_path = tempKeyPath("agent");
  const std::string gs_key_path = tempKeyPath("other");
  auto agent_key = protocol::loadOrCreateKeyFile(agent_key_path);
  ASSERT_TRUE(agent_key) << agent_key.error();
  test::TestAgent agent(agent_key.value());
  ASSERT_TRUE(protocol::loadOrCreateKeyFile(gs_key_path));  // a fresh, different key
  Station gs(clientConfig(agent.port(), gs_key_path));
  ASSERT_FALSE(gs.client.start());
  ASSERT_TRUE(waitFor({&gs}, [&] {
    return gs.session.link().diagnosis == AgentLinkStatus::kKeyRejected;
  })) << gs.session.link().diagnosis_text;
  const std::string& text = gs.session.link().diagnosis_text;
  EXPECT_NE(text.find("the agent at 127.0.0.1:" + std::to_string(agent.port())), std::string::npos)
      << text;
  EXPECT_NE(text.find("does not accept this key"), std::string::npos) << text;
  EXPECT_NE(gs.session.link().state, LinkStatus::State::kConnected);

  // A station with the right key sees the agent's counters of those refused datagrams.
  Station good(clientConfig(agent.port(), agent_key_path));
  ASSERT_FALSE(good.client.start());
  ASSERT_TRUE(waitFor({&gs, &good}, [&] {
    return good.session.link().diagnosis == AgentLinkStatus::kConnected;
  })) << good.session.link().diagnosis_text;
  EXPECT_NE(good.session.link().diagnosis_text.find("connected to the agent at"),
            std::string::npos);
  agent.link().sendLinkStats(1000);
  ASSERT_TRUE(waitFor({&gs, &good}, [&] {
    const auto& s = good.session.link().agent_link_stats;
    return s && describeDrops(*s).find("bad_tag") != std::string::npos;
  }));
  EXPECT_EQ(good.session.link().session_id, agent.link().sessionId());
  gs.client.stop();
  good.client.stop();
  std::filesystem::remove(agent_key_path);
  std::filesystem::remove(gs_key_path);
}

// Two ground stations on one agent: what one applies, the other shows after the agent's next
// heartbeat (its configuration version moved), by fetching get_config again.
TEST(ConfigSyncLive, AGainChangeByOneStationReachesTheOther) {
  const std::string key_path = tempKeyPath("two");
  auto key = protocol::loadOrCreateKeyFile(key_path);
  ASSERT_TRUE(key) << key.error();
  test::TestAgent agent(key.value());
  Station a(clientConfig(agent.port(), key_path)), b(clientConfig(agent.port(), key_path));
  ASSERT_FALSE(a.client.start());
  ASSERT_FALSE(b.client.start());
  // The window's loop: fetch when ConfigSync says so.
  auto step = [&](Station& s) {
    if (s.sync.due(s.session.link(), s.session.commands()))
      s.sync.sent(s.client.sendCommand(protocol::GetConfigCmd{}));
  };
  auto gainsOf = [](Station& s) -> std::optional<GainSet> {
    if (!s.session.config()) return std::nullopt;
    auto g = gainsFromAgentConfig(s.session.config()->yaml);
    return g ? std::optional<GainSet>(g.value()) : std::nullopt;
  };
  ASSERT_TRUE(waitFor({&a, &b}, [&] {
    step(a);
    step(b);
    return gainsOf(a) && gainsOf(b);
  }));
  EXPECT_DOUBLE_EQ((*gainsOf(b))[protocol::Axis::kThrust].kp, 6.0);
  const std::uint64_t configs_b = b.session.configVersion();

  GainSet changed = *gainsOf(a);
  changed[protocol::Axis::kThrust].kp = 6.5;
  const std::uint64_t ticket =
      a.client.sendCommand(toCommand(protocol::Axis::kThrust, changed[protocol::Axis::kThrust]));
  ASSERT_TRUE(waitFor({&a, &b}, [&] {
    const auto* r = a.session.commands().find(ticket);
    return r && r->phase == CommandPhase::kAccepted;
  }));
  EXPECT_EQ(agent.handler().configVersion(), 1u);
  // Nothing tells b before the agent's next heartbeat.
  for (int i = 0; i < 20; ++i) {
    b.pump();
    step(b);
  }
  EXPECT_EQ(b.session.configVersion(), configs_b);
  agent.heartbeat();
  ASSERT_TRUE(waitFor({&a, &b}, [&] {
    step(a);
    step(b);
    auto g = gainsOf(b);
    return g && (*g)[protocol::Axis::kThrust].kp == 6.5;
  }));
  EXPECT_EQ(b.session.link().config_version, 1u);
  a.client.stop();
  b.client.stop();
  std::filesystem::remove(key_path);
}

// The agent restarts on the same port: a new session id, so the station fetches again.
TEST(ConfigSyncLive, AnAgentRestartFetchesTheConfigurationAgain) {
  const std::string key_path = tempKeyPath("restart");
  auto key = protocol::loadOrCreateKeyFile(key_path);
  ASSERT_TRUE(key) << key.error();
  auto agent = std::make_unique<test::TestAgent>(key.value());
  const std::uint16_t port = agent->port();
  Station gs(clientConfig(port, key_path));
  ASSERT_FALSE(gs.client.start());
  int fetches = 0;
  std::string last_reason;
  auto step = [&] {
    if (auto reason = gs.sync.due(gs.session.link(), gs.session.commands())) {
      last_reason = *reason;
      ++fetches;
      gs.sync.sent(gs.client.sendCommand(protocol::GetConfigCmd{}));
    }
  };
  ASSERT_TRUE(waitFor({&gs}, [&] {
    step();
    return gs.session.config().has_value();
  }));
  EXPECT_EQ(fetches, 1);
  const std::uint64_t first_session = agent->link().sessionId();
  const std::uint64_t configs = gs.session.configVersion();
  agent.reset();
  agent = std::make_unique<test::TestAgent>(key.value(), port);
  ASSERT_NE(agent->link().sessionId(), first_session);
  ASSERT_TRUE(waitFor({&gs}, [&] {
    step();
    return gs.session.configVersion() > configs;
  }));
  EXPECT_EQ(gs.session.link().session_id, agent->link().sessionId());
  EXPECT_GE(fetches, 2);
  EXPECT_TRUE(last_reason == "the agent restarted" || last_reason == "connected") << last_reason;
  gs.client.stop();
  std::filesystem::remove(key_path);
}

}  // namespace
}  // namespace pingpose::gs
