// The agent flown over the real UDP link on loopback: a GroundLink in the test talks to the
// agent's LinkServer, both with 30 % datagram loss, the agent in lockstep on the simulator.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <filesystem>

#include "pingpose/agent/link_server.hpp"
#include "pingpose/agent/runtime.hpp"
#include "pingpose/protocol/auth.hpp"

namespace pingpose::agent {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

struct Rig {
  // Declared first, destroyed last: the links send through them until they are closed.
  protocol::LossyFilter agent_loss{{0.3, 0.0, 0.0, 11}};
  protocol::LossyFilter gs_loss{{0.3, 0.0, 0.0, 12}};
  std::unique_ptr<AgentRuntime> rt;
  std::unique_ptr<TelemetryBuilder> telemetry;
  std::unique_ptr<LinkServer> server;
  boost::asio::io_context io;
  protocol::ManualClock gs_clock;
  std::unique_ptr<protocol::GroundLink> gs;
  bool gs_alive = true;
  int ticks = 0;

  explicit Rig(bool lossy) {
    auto c = loadAgentConfig(defaultConfigPath());
    EXPECT_TRUE(c.ok()) << c.error();
    AgentConfig cfg = c.value();
    // Per process: ctest runs the tests of this file in parallel.
    const fs::path key =
        fs::temp_directory_path() / ("pingpose_e2e_" + std::to_string(getpid()) + ".key");
    fs::remove(key);
    cfg.link.listen = "127.0.0.1:0";
    cfg.link.key_file = key.string();
    auto made = AgentRuntime::create(cfg);
    EXPECT_TRUE(made.ok());
    rt = std::move(made.value());
    telemetry = std::make_unique<TelemetryBuilder>(&rt->agent(), rt->sim(), 10.0, 160, 120, 70);
    auto started = LinkServer::start(cfg.link, &rt->agent(), &rt->clock(), telemetry.get());
    EXPECT_TRUE(started.ok()) << started.error();
    server = std::move(started.value());
    auto k = protocol::loadKeyFile(key.string());
    EXPECT_TRUE(k.ok()) << k.error();
    protocol::GroundLinkConfig gc;
    gc.agent_port = server->port();
    gs = std::make_unique<protocol::GroundLink>(io, gc, k.value(), gs_clock);
    EXPECT_FALSE(gs->open().has_value());
    if (lossy) {
      server->link().setSendFilter(&agent_loss);
      gs->setSendFilter(&gs_loss);
    }
    fs::remove(key);  // both ends hold it now
  }

  // One agent tick, then the ground station catches up with what arrived (waiting at most
  // a few milliseconds of wall time for datagrams in flight on loopback).
  void tick() {
    ++ticks;
    rt->step(server->linkAlive());
    server->afterTick(rt->agent().last(), telemetry->build(rt->agent().last()));
    gs_clock.advance(std::chrono::microseconds(16667));
    if (gs_alive) {
      io.run_for(2ms);
      io.restart();
      gs->tick();
    }
  }
  FlightState state() const { return rt->agent().flight().state(); }
  ~Rig() {
    gs.reset();
    server.reset();  // stops the network thread before the agent goes
  }
};

// Sends a command and ticks until its final ack (done, rejected, or given up).
std::optional<protocol::Ack> command(Rig& rig, const protocol::CommandBody& body, int max_ticks,
                                     bool wait_done) {
  std::optional<protocol::Ack> first, last;
  bool gave_up = false;
  std::uint32_t id = rig.gs->sendCommand(body, [&](const std::optional<protocol::Ack>& a) {
    if (a)
      first = a;
    else
      gave_up = true;
  });
  rig.gs->onAnyAck([&](const protocol::Ack& a) {
    if (a.command_id == id) last = a;
  });
  for (int i = 0; i < max_ticks && !gave_up; ++i) {
    rig.tick();
    if (first && (!wait_done || first->status != protocol::AckStatus::kInProgress)) return first;
    if (last && last->status != protocol::AckStatus::kInProgress) return last;
  }
  return last ? last : first;
}

TEST(LinkEndToEnd, TakeOffHoverAndLandThroughThirtyPercentLoss) {
  Rig rig(/*lossy=*/true);
  for (int i = 0; i < 30; ++i) rig.tick();
  auto arm = command(rig, protocol::ArmCmd{}, 300, false);
  ASSERT_TRUE(arm);
  EXPECT_EQ(arm->status, protocol::AckStatus::kAccepted) << arm->reason;
  auto take_off = command(rig, protocol::TakeOffCmd{0.8}, 60 * 20, true);
  ASSERT_TRUE(take_off);
  EXPECT_EQ(take_off->status, protocol::AckStatus::kDone) << take_off->reason;
  EXPECT_EQ(rig.state(), FlightState::kHovering)
      << "failsafe reason " << static_cast<int>(rig.rt->agent().flight().failsafeReason()) << " "
      << rig.rt->agent().flight().lastTransitionReason();
  for (int i = 0; i < 60 * 5; ++i) rig.tick();
  EXPECT_EQ(rig.state(), FlightState::kHovering);  // the lossy link did not trip the failsafe
  auto land = command(rig, protocol::LandCmd{}, 60 * 20, true);
  ASSERT_TRUE(land);
  EXPECT_EQ(land->status, protocol::AckStatus::kDone) << land->reason;
  EXPECT_TRUE(rig.state() == FlightState::kLanded || rig.state() == FlightState::kIdle);
  EXPECT_FALSE(rig.rt->sim()->vehicle().state().crashed);
  EXPECT_GT(rig.agent_loss.dropped(), 0u);
  // One state per tick, 30 % of them dropped on the way.
  EXPECT_GT(rig.gs->stats().states_received, static_cast<std::uint64_t>(0.5 * rig.ticks));
}

TEST(LinkEndToEnd, SilentGroundStationTriggersTheLinkLossFailsafe) {
  Rig rig(/*lossy=*/false);
  for (int i = 0; i < 30; ++i) rig.tick();
  ASSERT_EQ(command(rig, protocol::ArmCmd{}, 300, false)->status, protocol::AckStatus::kAccepted);
  ASSERT_EQ(command(rig, protocol::TakeOffCmd{0.8}, 60 * 20, true)->status,
            protocol::AckStatus::kDone);
  rig.gs_alive = false;  // the ground station goes quiet (no heartbeats)
  bool failsafe = false;
  int ticks = 0;
  for (; ticks < 60 * 30 && !(failsafe && rig.state() == FlightState::kLanded); ++ticks) {
    rig.tick();
    if (rig.state() == FlightState::kFailsafe) {
      failsafe = true;
      EXPECT_EQ(rig.rt->agent().flight().failsafeReason(), FailsafeReason::kLinkLoss);
    }
  }
  EXPECT_TRUE(failsafe);
  EXPECT_EQ(rig.state(), FlightState::kLanded);
  EXPECT_FALSE(rig.rt->sim()->vehicle().state().crashed);
}

TEST(LinkEndToEnd, BadSetpointIsRejectedWithAReason) {
  Rig rig(/*lossy=*/false);
  for (int i = 0; i < 10; ++i) rig.tick();
  auto r = command(rig, protocol::SetSetpointCmd{9.0, 0.0, 1.0, 3.1}, 300, false);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, protocol::AckStatus::kRejected);
  EXPECT_NE(r->reason.find("x_m"), std::string::npos) << r->reason;
}

}  // namespace
}  // namespace pingpose::agent
