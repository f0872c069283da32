#include <gtest/gtest.h>

#include <boost/asio/ip/udp.hpp>

#include <random>

#include "link_fixture.hpp"
#include "test_helpers.hpp"

namespace pingpose::protocol {
namespace {

using namespace std::chrono_literals;
using test::drain;
using test::pumpUntil;

class LinkTest : public ::testing::Test {
 protected:
  void SetUp() override {
    AgentLinkConfig acfg;
    acfg.listen_host = "127.0.0.1";
    acfg.listen_port = 0;
    agent_ = std::make_unique<AgentLink>(io_, acfg, test::exampleKey(), vehicle_, clock_);
    vehicle_.link = agent_.get();
    ASSERT_FALSE(agent_->open());
    gs_ = makeGround();
  }

  std::unique_ptr<GroundLink> makeGround() {
    GroundLinkConfig g;
    g.agent_port = agent_->localPort();
    auto gs = std::make_unique<GroundLink>(io_, g, test::exampleKey(), clock_);
    EXPECT_FALSE(gs->open());
    return gs;
  }

  // Sends and waits for the first ack; advances the manual clock for retries. Each attempt
  // runs what is ready (loopback delivery is synchronous on send) instead of waiting a wall
  // time, so a slow machine or an emulator does not see a retry that a fast one does not.
  std::optional<Ack> command(GroundLink& gs, const CommandBody& body) {
    std::optional<Ack> ack;
    bool done = false;
    gs.sendCommand(body, [&](const std::optional<Ack>& a) {
      ack = a;
      done = true;
    });
    for (int i = 0; i < 50 && !done; ++i) {
      drain(io_);
      if (!done) {
        clock_.advance(250ms);
        gs.tick();
      }
    }
    return ack;
  }

  void sendRaw(std::span<const std::uint8_t> d) {
    boost::asio::ip::udp::socket s(io_, boost::asio::ip::udp::v4());
    s.send_to(boost::asio::buffer(d.data(), d.size()),
              Endpoint(boost::asio::ip::make_address("127.0.0.1"), agent_->localPort()));
  }

  boost::asio::io_context io_;
  ManualClock clock_;
  test::MiniVehicle vehicle_;
  std::unique_ptr<AgentLink> agent_;
  std::unique_ptr<GroundLink> gs_;
};

TEST_F(LinkTest, CommandIsExecutedAndAcked) {
  const auto ack = command(*gs_, ArmCmd{});
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->status, AckStatus::kAccepted);
  EXPECT_EQ(ack->kind, CommandKind::kArm);
  EXPECT_EQ(vehicle_.executed[CommandKind::kArm], 1);
  EXPECT_EQ(vehicle_.state, FlightState::kArmed);
  EXPECT_EQ(gs_->pendingCount(), 0u);
  EXPECT_GE(gs_->stats().last_rtt_ms, 0.0);
  // The state machine's own refusal travels back with its reason.
  const auto again = command(*gs_, ArmCmd{});
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, AckStatus::kRejected);
  EXPECT_EQ(again->reason, "arm: vehicle is armed");
}

TEST_F(LinkTest, RepeatedIdAfterLostAckIsAnsweredButNotExecutedTwice) {
  test::DropTypeFilter drop_acks(MessageType::kAck, 2);
  agent_->setSendFilter(&drop_acks);
  const auto ack = command(*gs_, ArmCmd{});
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->status, AckStatus::kAccepted);
  EXPECT_EQ(vehicle_.executed[CommandKind::kArm], 1);
  EXPECT_EQ(agent_->counters().duplicate_commands, 2u);
  agent_->setSendFilter(nullptr);
}

// Drops the n-th ack datagram the agent sends (1-based), passes everything else.
class DropNthAck final : public DatagramFilter {
 public:
  explicit DropNthAck(int n) : n_(n) {}
  void send(std::span<const std::uint8_t> d, const Endpoint& to, const EmitFn& emit) override {
    if (d.size() > 2 && d[2] == static_cast<std::uint8_t>(MessageType::kAck) && ++acks_ == n_)
      return;
    emit(d, to);
  }

 private:
  int n_, acks_ = 0;
};

TEST_F(LinkTest, LostDoneAckIsRecoveredByRepeatingTheInProgressCommand) {
  ASSERT_TRUE(command(*gs_, ArmCmd{}));
  DropNthAck drop_done(2);  // take_off: 1st ack in_progress passes, the done is lost
  agent_->setSendFilter(&drop_done);
  std::vector<AckStatus> seen;
  gs_->onAnyAck([&](const Ack& a) { seen.push_back(a.status); });
  const auto ack = command(*gs_, TakeOffCmd{0.5});
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->status, AckStatus::kInProgress);
  for (int i = 0; i < 120 && vehicle_.state != FlightState::kHovering; ++i) vehicle_.step(0.01);
  ASSERT_EQ(vehicle_.state, FlightState::kHovering);  // done sent, and dropped
  drain(io_);
  ASSERT_EQ(seen, std::vector<AckStatus>{AckStatus::kInProgress});
  // The next poll repeats the id; the agent answers with the stored done, executing nothing.
  clock_.advance(1100ms);
  gs_->tick();
  ASSERT_TRUE(pumpUntil(io_, [&] { return seen.size() == 2; }));
  EXPECT_EQ(seen.back(), AckStatus::kDone);
  EXPECT_EQ(vehicle_.executed[CommandKind::kTakeOff], 1);
  // Polling stops once the final status is in.
  const auto sent = gs_->counters().sent;
  clock_.advance(5s);
  gs_->tick();
  EXPECT_EQ(gs_->counters().sent, sent + 1);  // the heartbeat only
  agent_->setSendFilter(nullptr);
}

TEST_F(LinkTest, GroundStationGivesUpAfterMaxAttempts) {
  test::DropTypeFilter drop_all(MessageType::kCommand, 1000);
  gs_->setSendFilter(&drop_all);
  const auto ack = command(*gs_, ArmCmd{});
  EXPECT_FALSE(ack);
  EXPECT_EQ(vehicle_.executed[CommandKind::kArm], 0);
  EXPECT_EQ(gs_->pendingCount(), 0u);
}

TEST_F(LinkTest, ReplayedDatagramIsRefusedAndNotExecuted) {
  test::CaptureFilter capture;
  gs_->setSendFilter(&capture);
  ASSERT_TRUE(command(*gs_, ArmCmd{}));
  ASSERT_EQ(vehicle_.executed[CommandKind::kArm], 1);
  ASSERT_TRUE(command(*gs_, DisarmCmd{}));
  const auto replayed_before = agent_->counters().droppedBy(DropReason::kReplayed);
  for (const auto& d : capture.sent) sendRaw(d);  // heartbeat, arm, disarm: all stale now
  ASSERT_TRUE(pumpUntil(io_, [&] {
    return agent_->counters().droppedBy(DropReason::kReplayed) ==
           replayed_before + capture.sent.size();
  }));
  EXPECT_EQ(vehicle_.executed[CommandKind::kArm], 1);
  EXPECT_EQ(vehicle_.executed[CommandKind::kDisarm], 1);
  // The genuine sender is unaffected.
  const auto ack = command(*gs_, ArmCmd{});
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->status, AckStatus::kAccepted);
}

TEST_F(LinkTest, GarbageTruncatedOversizedAndForgedDatagramsAreCountedAndDropped) {
  ASSERT_TRUE(pumpUntil(io_, [&] { return agent_->counters().accepted == 1; }));  // heartbeat
  std::mt19937 rng(21);
  std::vector<std::vector<std::uint8_t>> junk;
  junk.push_back({});                                     // too short (empty)
  junk.push_back({kMagic, kProtocolVersion, 0x10});       // too short
  junk.push_back(std::vector<std::uint8_t>(1500, 0xB5));  // too long
  // A genuine command with its tag cut off, and one with a flipped payload bit.
  std::vector<std::uint8_t> buf(kMaxDatagramBytes);
  Signer signer(test::exampleKey(), 4242);
  buf.resize(signer.seal(Command{5, TakeOffCmd{0.8}}, clock_.stamp10us(), buf));
  junk.push_back(std::vector<std::uint8_t>(buf.begin(), buf.end() - kTagBytes));
  auto flipped = buf;
  flipped[kHeaderBytes + 6] ^= 1;
  junk.push_back(flipped);
  // Signed with another key.
  Key other = test::exampleKey();
  other[31] ^= 0x80;
  Signer forger(other, 4343);
  std::vector<std::uint8_t> forged(kMaxDatagramBytes);
  forged.resize(forger.seal(Command{6, ArmCmd{}}, clock_.stamp10us(), forged));
  junk.push_back(forged);
  auto bad_magic = forged;
  bad_magic[0] = 0;
  junk.push_back(bad_magic);
  auto bad_version = forged;
  bad_version[1] = 9;
  junk.push_back(bad_version);
  for (int i = 0; i < 40; ++i) {
    std::vector<std::uint8_t> g(rng() % 1300);
    for (auto& x : g) x = static_cast<std::uint8_t>(rng());
    if (g.size() > 2) g[0] = kMagic, g[1] = kProtocolVersion;
    junk.push_back(g);
  }
  for (const auto& d : junk) sendRaw(d);
  ASSERT_TRUE(pumpUntil(io_, [&] { return agent_->counters().received == 1 + junk.size(); }));
  const auto c = agent_->counters();
  EXPECT_EQ(c.accepted, 1u);
  EXPECT_EQ(c.droppedTotal(), junk.size());
  EXPECT_GE(c.droppedBy(DropReason::kTooShort), 2u);
  EXPECT_GE(c.droppedBy(DropReason::kTooLong), 1u);
  EXPECT_GE(c.droppedBy(DropReason::kBadTag), 3u);
  EXPECT_EQ(c.droppedBy(DropReason::kBadMagic), 1u);
  EXPECT_EQ(c.droppedBy(DropReason::kBadVersion), 1u);
  int executed = 0;
  for (const auto& [k, n] : vehicle_.executed) executed += n;
  EXPECT_EQ(executed, 0);
  ASSERT_TRUE(command(*gs_, ArmCmd{}));  // still serving
  EXPECT_EQ(vehicle_.executed[CommandKind::kArm], 1);
}

TEST_F(LinkTest, OutOfRangeArgumentsAreRejectedWithAReasonAndNeverReachTheHandler) {
  ASSERT_TRUE(command(*gs_, ArmCmd{}));
  auto ack = command(*gs_, TakeOffCmd{std::nan("")});
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->status, AckStatus::kRejected);
  EXPECT_NE(ack->reason.find("NaN"), std::string::npos) << ack->reason;
  ack = command(*gs_, SetSetpointCmd{1.6, 0.0, 7.5, 0.0});
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->status, AckStatus::kRejected);
  EXPECT_NE(ack->reason.find("z_m"), std::string::npos) << ack->reason;
  ack = command(*gs_, SetGainsCmd{Axis::kPitch, 1e6, 0, 0});
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->status, AckStatus::kRejected);
  EXPECT_EQ(vehicle_.executed.count(CommandKind::kTakeOff), 0u);
  EXPECT_EQ(vehicle_.executed.count(CommandKind::kSetSetpoint), 0u);
  EXPECT_EQ(vehicle_.executed.count(CommandKind::kSetGains), 0u);
}

TEST_F(LinkTest, EmergencyStopIsAlwaysAccepted) {
  vehicle_.reject_estop = true;
  const auto ack = command(*gs_, EmergencyStopCmd{});
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->status, AckStatus::kAccepted);
  EXPECT_EQ(vehicle_.state, FlightState::kFailsafe);
}

TEST_F(LinkTest, GetConfigDeliversTheYamlText) {
  vehicle_.config_yaml.clear();
  for (int i = 0; i < 300; ++i) vehicle_.config_yaml += "key_" + std::to_string(i) + ": 1.0\n";
  std::optional<ConfigText> config;
  gs_->onConfig([&](const ConfigText& c) { config = c; });
  const auto ack = command(*gs_, GetConfigCmd{});
  ASSERT_TRUE(ack);
  EXPECT_EQ(ack->status, AckStatus::kDone);
  ASSERT_TRUE(config);
  EXPECT_EQ(config->yaml, vehicle_.config_yaml);
  EXPECT_GT(vehicle_.config_yaml.size(), kMaxFragmentData);  // needed several fragments
}

TEST_F(LinkTest, TelemetryReachesEveryLiveGroundStationUntilItFallsSilent) {
  auto gs2 = makeGround();
  ASSERT_TRUE(pumpUntil(io_, [&] { return agent_->groundStationCount(clock_.steadyNow()) == 2; }));
  EXPECT_TRUE(agent_->linkAlive());
  int got1 = 0, got2 = 0;
  gs_->onState([&](const StateMessage&) { ++got1; });
  gs2->onState([&](const StateMessage&) { ++got2; });
  agent_->sendState(vehicle_.telemetry(1000));
  agent_->sendHeartbeat(Heartbeat{Role::kAgent, FlightState::kIdle, true, 5});
  ASSERT_TRUE(pumpUntil(io_, [&] { return got1 == 1 && got2 == 1; }));
  ASSERT_TRUE(pumpUntil(io_, [&] {
    const auto hb = gs2->stats().agent_heartbeat;
    return hb && hb->simulating;  // the hello's answer came first
  }));
  EXPECT_TRUE(gs2->stats().agent_heartbeat->simulating);
  EXPECT_EQ(gs_->latestState()->time_us, 1000u);

  clock_.advance(4s);  // nobody ticked: no heartbeats
  EXPECT_FALSE(agent_->linkAlive());
  const auto sent = agent_->counters().sent;
  agent_->sendState(vehicle_.telemetry(2000));
  EXPECT_EQ(agent_->counters().sent, sent);

  gs_->tick();  // heartbeat due
  ASSERT_TRUE(pumpUntil(io_, [&] { return agent_->linkAlive(); }));
  EXPECT_EQ(agent_->groundStationCount(clock_.steadyNow()), 1u);
}

TEST_F(LinkTest, AutopilotStatusReachesGroundStationsAndIsUnexpectedAtTheAgent) {
  ASSERT_TRUE(pumpUntil(io_, [&] { return agent_->groundStationCount(clock_.steadyNow()) == 1; }));
  std::vector<AutopilotStatus> got;
  gs_->onAutopilotStatus([&](const AutopilotStatus& a) { got.push_back(a); });
  EXPECT_FALSE(gs_->latestAutopilot());
  agent_->sendAutopilotStatus(test::sampleAutopilot());
  ASSERT_TRUE(pumpUntil(io_, [&] { return got.size() == 1; }));
  EXPECT_EQ(got[0].mode, "OFFBOARD");
  EXPECT_EQ(got[0].landed_state, LandedState::kInAir);
  ASSERT_TRUE(gs_->latestAutopilot());
  EXPECT_EQ(gs_->latestAutopilot()->link, "udp-listen:0.0.0.0:14540");

  // The other way it is a well-formed message in the wrong direction: counted, not taken.
  Signer signer(test::exampleKey(), 0x7777);
  std::array<std::uint8_t, kMaxDatagramBytes> buf{};
  const std::size_t n = signer.seal(test::sampleAutopilot(), clock_.stamp10us(), buf);
  ASSERT_GT(n, 0u);
  const auto before = agent_->counters().droppedBy(DropReason::kUnexpected);
  sendRaw(std::span(buf.data(), n));
  EXPECT_TRUE(pumpUntil(
      io_, [&] { return agent_->counters().droppedBy(DropReason::kUnexpected) == before + 1; }));
}

TEST_F(LinkTest, ThumbnailsAreReassembledAndIncompleteOnesDropped) {
  ASSERT_TRUE(pumpUntil(io_, [&] { return agent_->linkAlive(); }));
  std::vector<Thumbnail> received;
  gs_->onThumbnail([&](const Thumbnail& t) { received.push_back(t); });
  auto make = [](int i) {
    Thumbnail t{static_cast<std::uint64_t>(i) * 100000, 160, 120, {}};
    std::mt19937 rng(static_cast<unsigned>(i));
    t.jpeg.resize(5000 + static_cast<std::size_t>(i) * 37);
    for (auto& b : t.jpeg) b = static_cast<std::uint8_t>(rng());
    return t;
  };
  agent_->sendThumbnail(make(0));
  ASSERT_TRUE(pumpUntil(io_, [&] { return received.size() == 1; }));
  EXPECT_EQ(received[0].jpeg, make(0).jpeg);

  LossyFilter lossy({0.3, 0.0, 0.0, 99});
  agent_->setSendFilter(&lossy);
  for (int i = 1; i <= 20; ++i) {
    agent_->sendThumbnail(make(i));
    drain(io_);
  }
  agent_->setSendFilter(nullptr);
  agent_->sendThumbnail(make(21));
  ASSERT_TRUE(
      pumpUntil(io_, [&] { return !received.empty() && received.back().time_us == 2100000; }));
  EXPECT_LT(received.size(), 22u);
  for (const auto& t : received) {
    EXPECT_EQ(t.jpeg, make(static_cast<int>(t.time_us / 100000)).jpeg);
    EXPECT_EQ(t.width_px, 160);
  }
  EXPECT_GT(gs_->reassemblyStats().dropped_incomplete, 0u);
}

TEST_F(LinkTest, LossIsEstimatedFromSequenceGaps) {
  ASSERT_TRUE(pumpUntil(io_, [&] { return agent_->linkAlive(); }));
  LossyFilter lossy({0.3, 0.0, 0.0, 5});
  agent_->setSendFilter(&lossy);
  for (int i = 0; i < 600; ++i) {
    agent_->sendState(vehicle_.telemetry(static_cast<std::uint64_t>(i)));
    drain(io_);
  }
  agent_->sendState(vehicle_.telemetry(9999));  // may itself be lost; pump what arrived
  drain(io_);
  const auto s = gs_->stats();
  EXPECT_NEAR(s.loss_percent, 100.0 * static_cast<double>(lossy.dropped()) / 601.0, 1.0);
  EXPECT_NEAR(s.loss_percent, 30.0, 5.0);
  EXPECT_DOUBLE_EQ(s.total_loss_percent, s.loss_percent);  // all within the window

  // The loss stops: the status shows the last 5 s, the whole connection keeps its history.
  agent_->setSendFilter(nullptr);
  for (int i = 0; i < 400; ++i) {
    clock_.advance(16667us);
    gs_->tick();  // heartbeats, so the agent keeps this ground station
    drain(io_);
    agent_->sendState(vehicle_.telemetry(10000 + static_cast<std::uint64_t>(i)));
    drain(io_);
  }
  const auto later = gs_->stats();
  EXPECT_LT(later.loss_percent, 0.5);
  EXPECT_NEAR(later.total_loss_percent,
              100.0 * static_cast<double>(lossy.dropped()) / (601.0 + 400.0), 1.0);
}

// The scenario: 30 % loss both ways (plus duplicates and reordering); take-off, hover
// and landing still complete through the ground station's retries, and nothing runs twice.
TEST_F(LinkTest, ScriptedFlightCompletesWithThirtyPercentLossBothWays) {
  LossyFilter to_gs({0.3, 0.05, 0.05, 7});
  LossyFilter to_agent({0.3, 0.05, 0.05, 8});
  agent_->setSendFilter(&to_gs);
  gs_->setSendFilter(&to_agent);

  std::uint64_t t_us = 0;
  double since_frame = 0, since_hb = 0;
  auto step = [&] {  // 5 ms of simulated time
    clock_.advance(5ms);
    t_us += 5000;
    since_frame += 0.005;
    since_hb += 0.005;
    if (since_frame >= 1.0 / 60) {
      since_frame -= 1.0 / 60;
      vehicle_.step(1.0 / 60);
      agent_->sendState(vehicle_.telemetry(t_us));
    }
    if (since_hb >= 1.0) {
      since_hb -= 1.0;
      agent_->sendHeartbeat(Heartbeat{Role::kAgent, vehicle_.state, true, 0});
    }
    drain(io_);
    gs_->tick();
    drain(io_);
  };
  auto run = [&](const CommandBody& body) {
    std::optional<Ack> ack;
    bool done = false;
    gs_->sendCommand(body, [&](const std::optional<Ack>& a) {
      ack = a;
      done = true;
    });
    for (int i = 0; i < 2000 && !done; ++i) step();
    return ack;
  };
  auto waitState = [&](FlightState s) {
    for (int i = 0; i < 20000; ++i) {
      if (gs_->latestState() && gs_->latestState()->flight_state == s) return true;
      step();
    }
    return false;
  };
  auto expectTaken = [](const std::optional<Ack>& a, const char* what) {
    ASSERT_TRUE(a) << what << ": no ack";
    EXPECT_NE(a->status, AckStatus::kRejected) << what << ": " << a->reason;
  };

  expectTaken(run(ArmCmd{}), "arm");
  expectTaken(run(TakeOffCmd{0.8}), "take_off");
  ASSERT_TRUE(waitState(FlightState::kHovering));
  expectTaken(run(HoldCmd{}), "hold");
  expectTaken(run(SetSetpointCmd{1.6, 0.0, 1.0, M_PI}), "set_setpoint");
  for (int i = 0; i < 400; ++i) step();  // two seconds of hover
  EXPECT_EQ(vehicle_.state, FlightState::kHovering);
  EXPECT_NEAR(vehicle_.z_m, 1.0, 1e-6);
  expectTaken(run(LandCmd{}), "land");
  ASSERT_TRUE(waitState(FlightState::kLanded));
  expectTaken(run(DisarmCmd{}), "disarm");
  EXPECT_EQ(vehicle_.state, FlightState::kIdle);

  for (auto kind : {CommandKind::kArm, CommandKind::kTakeOff, CommandKind::kHold,
                    CommandKind::kSetSetpoint, CommandKind::kLand, CommandKind::kDisarm})
    EXPECT_EQ(vehicle_.executed[kind], 1) << toString(kind);
  // The channel really was hostile, and retries really happened.
  EXPECT_GT(to_gs.dropped(), 0u);
  EXPECT_GT(to_agent.dropped(), 0u);
  EXPECT_GT(to_gs.duplicated() + to_agent.duplicated(), 0u);
  EXPECT_GT(
      agent_->counters().duplicate_commands + agent_->counters().droppedBy(DropReason::kReplayed),
      0u);
  EXPECT_NEAR(gs_->stats().loss_percent, 30.0, 8.0);
}

}  // namespace
}  // namespace pingpose::protocol
