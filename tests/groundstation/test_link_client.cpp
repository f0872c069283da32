// LinkClient against a real AgentLink on loopback (test_agent.hpp): telemetry and commands
// go through real sockets and the link's real retries; waits are bounded by deadlines on
// conditions, never fixed sleeps.
#include <gtest/gtest.h>

#include <unistd.h>
#include <chrono>

#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>

#include "pingpose/gs/link_client.hpp"
#include "pingpose/gs/session.hpp"
#include "test_agent.hpp"

namespace pingpose::gs {
namespace {

class LinkClientTest : public ::testing::Test {
 protected:
  void SetUp() override {
    key_path_ = (std::filesystem::temp_directory_path() /
                 ("pingpose_gs_link_" + std::to_string(::getpid()) + ".key"))
                    .string();
    std::filesystem::remove(key_path_);
    auto key = protocol::loadOrCreateKeyFile(key_path_);
    ASSERT_TRUE(key) << key.error();
    agent_ = std::make_unique<test::TestAgent>(key.value());
    LinkClientConfig c;
    c.agent_port = agent_->port();
    c.key_path = key_path_;
    c.agent_timeout_s = 0.5;
    client_ = std::make_unique<LinkClient>(c);
    ASSERT_FALSE(client_->start());
  }
  void TearDown() override {
    client_.reset();
    agent_.reset();
    std::filesystem::remove(key_path_);
  }
  // Drains into the session until cond() holds; false after 5 s.
  bool waitFor(const std::function<bool()>& cond) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    std::vector<TelemetryItem> items;
    while (std::chrono::steady_clock::now() < deadline) {
      items.clear();
      client_->drain(items);
      session_.ingest(items);
      if (cond()) return true;
      std::this_thread::yield();
    }
    return false;
  }
  void sendStates(int n, protocol::FlightState fs) {
    for (int i = 0; i < n; ++i) {
      protocol::StateMessage s;
      s.time_us = ++agent_time_us_ * 16667;
      s.flight_state = fs;
      s.pose_valid = true;
      s.position_m = {1.6, 0, 0.8};
      agent_->link().sendState(s);
    }
  }

  std::string key_path_;
  std::unique_ptr<test::TestAgent> agent_;
  std::unique_ptr<LinkClient> client_;
  GroundSession session_;
  std::uint64_t agent_time_us_ = 0;
};

TEST_F(LinkClientTest, TelemetryAndCommandsFlowBothWays) {
  // The agent sends telemetry only after it heard from us (the first heartbeat).
  ASSERT_TRUE(waitFor(
      [&] { return agent_->link().groundStationCount(std::chrono::steady_clock::now()) > 0; }));
  sendStates(30, protocol::FlightState::kIdle);
  agent_->link().sendEvent({5, protocol::Severity::kInfo, "hello"});
  ASSERT_TRUE(waitFor([&] { return session_.store().size() >= 25 && !session_.events().empty(); }));
  ASSERT_TRUE(waitFor([&] { return session_.link().state == LinkStatus::State::kConnected; }));

  const std::uint64_t reject = client_->sendCommand(protocol::TakeOffCmd{0.8});
  ASSERT_NE(reject, 0u);
  ASSERT_TRUE(waitFor([&] {
    const auto* r = session_.commands().find(reject);
    return r && r->phase == CommandPhase::kRejected;
  }));
  EXPECT_EQ(session_.commands().find(reject)->reason, "not armed");

  // Out of the agent link's bounds: rejected by the link with the argument named.
  const std::uint64_t bad = client_->sendCommand(protocol::SetSetpointCmd{1.6, 0, 7.5, 0});
  ASSERT_TRUE(waitFor([&] {
    const auto* r = session_.commands().find(bad);
    return r && r->phase == CommandPhase::kRejected;
  }));
  EXPECT_NE(session_.commands().find(bad)->reason.find("z_m"), std::string::npos);

  const std::uint64_t arm = client_->sendCommand(protocol::ArmCmd{});
  ASSERT_TRUE(waitFor([&] {
    const auto* r = session_.commands().find(arm);
    return r && r->phase == CommandPhase::kAccepted;
  }));
  const std::uint64_t take_off = client_->sendCommand(protocol::TakeOffCmd{0.8});
  ASSERT_TRUE(waitFor([&] {
    const auto* r = session_.commands().find(take_off);
    return r && r->phase == CommandPhase::kInProgress;
  }));
  EXPECT_EQ(session_.commands().find(take_off)->reason, "climbing");
  EXPECT_EQ(agent_->handler().state(), protocol::FlightState::kHovering);

  const std::uint64_t gains = client_->sendCommand(
      protocol::SetGainsCmd{protocol::Axis::kThrust, 6.5, 3.0, 3.5, true, -4.0, 5.0, 2.0});
  ASSERT_TRUE(waitFor([&] {
    const auto* r = session_.commands().find(gains);
    return r && r->phase == CommandPhase::kAccepted;
  }));
  EXPECT_EQ(agent_->handler().gainsSet(), 1);
  EXPECT_NEAR(agent_->handler().lastGains().kp, 6.5, 1e-6);

  const std::uint64_t config = client_->sendCommand(protocol::GetConfigCmd{});
  ASSERT_TRUE(waitFor([&] { return session_.config().has_value(); }));
  EXPECT_NE(session_.config()->yaml.find("thrust"), std::string::npos);
  ASSERT_TRUE(waitFor([&] {
    const auto* r = session_.commands().find(config);
    return r && isFinal(r->phase);
  }));
  // The round trip of the answered commands reaches the status items.
  ASSERT_TRUE(waitFor([&] { return session_.link().rtt_ms >= 0.0; }));
  EXPECT_LT(session_.link().rtt_ms, 1000.0);
}

TEST_F(LinkClientTest, LinkLossIsReportedAndStopDisconnects) {
  ASSERT_TRUE(waitFor(
      [&] { return agent_->link().groundStationCount(std::chrono::steady_clock::now()) > 0; }));
  sendStates(5, protocol::FlightState::kIdle);
  ASSERT_TRUE(waitFor([&] { return session_.link().state == LinkStatus::State::kConnected; }));
  agent_.reset();  // the agent goes silent
  ASSERT_TRUE(waitFor([&] { return session_.link().state == LinkStatus::State::kLost; }));
  client_->stop();
  EXPECT_FALSE(client_->running());
  EXPECT_EQ(client_->sendCommand(protocol::LandCmd{}), 0u);
  ASSERT_TRUE(waitFor([&] { return session_.link().state == LinkStatus::State::kDisconnected; }));
}

// start() with this key file fails with a message naming the file.
void expectStartFailsNaming(const std::filesystem::path& path) {
  LinkClientConfig c;
  c.key_path = path.string();
  LinkClient client(c);
  const auto e = client.start();
  ASSERT_TRUE(e);
  EXPECT_NE(e->find(path.string()), std::string::npos) << *e;
}

TEST(LinkClient, RefusesAnUnusableKeyFile) {
  const auto path = std::filesystem::temp_directory_path() / "pingpose_gs_bad.key";
  {
    std::ofstream f(path);
    f << "short";
  }
  std::filesystem::permissions(
      path, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  expectStartFailsNaming(path);
  std::filesystem::remove(path);
}

TEST(LinkClient, NeverCreatesAKeyFile) {
  // Only the agent creates the key; a mistyped path is an error naming it.
  const auto path = std::filesystem::temp_directory_path() /
                    ("pingpose_gs_missing_" + std::to_string(::getpid()) + ".key");
  std::filesystem::remove(path);
  expectStartFailsNaming(path);
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace pingpose::gs
