// The agent flown over the real UDP link on loopback: a GroundLink in the test talks to the
// agent's LinkServer, both with 30 % datagram loss, the agent in lockstep on the simulator.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <filesystem>

#include "link_rig.hpp"

namespace pingpose::agent {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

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

// get_schema page by page over the link, through 30 % loss both ways: a page arrives whole
// with its done ack, the pages are the agent's configSchemaPages(), each fits one fragment,
// and a page past the last is refused naming the range.
TEST(LinkEndToEnd, GetSchemaPagesArriveThroughLoss) {
  Rig rig(/*lossy=*/true);
  for (int i = 0; i < 10; ++i) rig.tick();
  auto schema = loadConfigSchema();
  ASSERT_TRUE(schema.ok()) << schema.error();
  const auto pages = configSchemaPages(schema.value());
  ASSERT_GT(pages.size(), 10u);
  std::string text;
  rig.gs->onSchema([&](const protocol::ConfigText& c) { text = c.yaml; });
  for (const std::string& page : pages)
    EXPECT_LE(page.size() + 4, 1162u);  // one fragment (PROTOCOL.md 5.4)
  // The first pages and the last over the lossy link: all of them would make a slow test.
  for (std::size_t p : {std::size_t{0}, std::size_t{1}, pages.size() - 1}) {
    // The link answers a get_schema once its ack and its text are both here.
    text.clear();
    std::optional<protocol::Ack> ack;
    bool answered = false;
    rig.gs->sendCommand(protocol::GetSchemaCmd{static_cast<std::uint16_t>(p)},
                        [&](const std::optional<protocol::Ack>& a) {
                          ack = a;
                          answered = true;
                        });
    int ticks = 0;
    for (; ticks < 600 && !answered; ++ticks) rig.tick();
    ASSERT_TRUE(ack) << p << " after " << ticks << " ticks, text " << text.size();
    EXPECT_EQ(ack->status, protocol::AckStatus::kDone) << ack->reason;
    EXPECT_EQ(text, pages[p]) << p;
  }
  auto r =
      command(rig, protocol::GetSchemaCmd{static_cast<std::uint16_t>(pages.size())}, 600, false);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, protocol::AckStatus::kRejected);
  EXPECT_EQ(r->reason, "get_schema: page = " + std::to_string(pages.size()) + " outside [0, " +
                           std::to_string(pages.size() - 1) + "]");
}

// Every live key of the schema reads back from get_config after its command: the thumbnail
// settings too (a parameter manager clears its edit when the configuration has it).
TEST(LinkEndToEnd, LiveSettingsReadBackFromGetConfig) {
  Rig rig(/*lossy=*/false);
  for (int i = 0; i < 10; ++i) rig.tick();
  auto r = command(rig, protocol::SetThumbnailsCmd{5, 320, 240}, 300, false);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, protocol::AckStatus::kAccepted) << r->reason;
  std::string yaml;
  rig.gs->onConfig([&](const protocol::ConfigText& c) { yaml = c.yaml; });
  r = command(rig, protocol::GetConfigCmd{}, 300, false);
  ASSERT_TRUE(r);
  const YAML::Node link = YAML::Load(yaml)["link"];
  EXPECT_EQ(link["thumbnail_rate_hz"].as<double>(), 5);
  EXPECT_EQ(link["thumbnail_width_px"].as<int>(), 320);
  EXPECT_EQ(link["thumbnail_height_px"].as<int>(), 240);
}

}  // namespace
}  // namespace pingpose::agent
