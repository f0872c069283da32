#pragma once
// The agent flown over the real UDP link on loopback in lockstep: the agent's runtime and
// LinkServer in this process, a GroundLink on a manual clock, optionally 30 % datagram loss
// both ways. Shared by the link end-to-end and link safety tests.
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
  protocol::Key key{};
  int ticks = 0;

  explicit Rig(bool lossy, const std::vector<std::string>& overrides = {}) {
    auto c = loadAgentConfig(defaultConfigPath(), overrides);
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
    auto started = LinkServer::start(cfg, &rt->agent(), &rt->clock(), telemetry.get());
    EXPECT_TRUE(started.ok()) << started.error();
    server = std::move(started.value());
    auto k = protocol::loadKeyFile(key.string());
    EXPECT_TRUE(k.ok()) << k.error();
    this->key = k.value();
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
inline std::optional<protocol::Ack> command(Rig& rig, const protocol::CommandBody& body,
                                            int max_ticks, bool wait_done) {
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

}  // namespace pingpose::agent
