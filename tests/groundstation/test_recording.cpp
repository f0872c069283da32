// Recording from a real AgentLink on loopback (test_agent.hpp): what the link delivered to
// the ground station and what the session file holds must agree, item for item.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>

#include "pingpose/gs/link_client.hpp"
#include "pingpose/gs/recording.hpp"
#include "pingpose/gs/session.hpp"
#include "pingpose/protocol/auth.hpp"
#include "pingpose/session/reader.hpp"
#include "test_agent.hpp"

namespace pingpose::gs {
namespace {

namespace fs = std::filesystem;
using session::ItemKind;

TEST(Recording, FileNameAndSourceAddress) {
  const auto t = std::chrono::system_clock::time_point(std::chrono::seconds(1700000000));
  EXPECT_EQ(defaultSessionFileName(t), "gs-20231114T221320Z.ppsession");
  const auto m = groundStationMetadata("127.0.0.1:14650", t);
  EXPECT_EQ(m.at("role"), "ground_station");
  EXPECT_EQ(m.at("started_utc"), "2023-11-14T22:13:20Z");
  EXPECT_EQ(m.at("agent_address"), "127.0.0.1:14650");
  const protocol::Endpoint e(boost::asio::ip::make_address("10.1.2.3"), 4711);
  EXPECT_EQ(toSourceAddress(e).toString(), "10.1.2.3:4711");
  const protocol::Endpoint e6(boost::asio::ip::make_address("::1"), 5);
  const auto a6 = toSourceAddress(e6);
  EXPECT_EQ(a6.family, 6);
  EXPECT_EQ(a6.ip[15], 1);
  EXPECT_EQ(a6.port, 5);
}

TEST(Recording, RefusesToReplaceAFile) {
  const fs::path path =
      fs::temp_directory_path() / ("pingpose_gs_rec_exists_" + std::to_string(::getpid()));
  { std::ofstream(path) << "x"; }
  const auto w = startRecording(path.string(), {});
  EXPECT_FALSE(w);
  fs::remove(path);
}

TEST(Recording, FileHoldsWhatTheLinkDelivered) {
  const std::string tag = std::to_string(::getpid());
  const fs::path key_path = fs::temp_directory_path() / ("pingpose_gs_rec_" + tag + ".key");
  const fs::path file = fs::temp_directory_path() / ("pingpose_gs_rec_" + tag + ".ppsession");
  fs::remove(key_path);
  fs::remove(file);
  auto key = protocol::loadOrCreateKeyFile(key_path.string());
  ASSERT_TRUE(key) << key.error();
  test::TestAgent agent(key.value());
  LinkClientConfig c;
  c.agent_port = agent.port();
  c.key_path = key_path.string();
  LinkClient client(c);
  auto writer = startRecording(file.string(), groundStationMetadata("127.0.0.1", {}));
  ASSERT_TRUE(writer) << writer.error();
  client.setRecorder(writer.value());
  ASSERT_FALSE(client.start());

  GroundSession gs;
  std::vector<TelemetryItem> items;
  auto waitFor = [&](const std::function<bool()>& cond) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (std::chrono::steady_clock::now() < deadline) {
      items.clear();
      client.drain(items);
      gs.ingest(items);
      if (cond()) return true;
      std::this_thread::yield();
    }
    return false;
  };
  ASSERT_TRUE(waitFor(
      [&] { return agent.link().groundStationCount(std::chrono::steady_clock::now()) > 0; }));
  constexpr int kStates = 40;
  for (int i = 1; i <= kStates; ++i) {
    protocol::StateMessage s;
    s.time_us = static_cast<std::uint64_t>(i) * 16667;
    s.pose_valid = true;
    s.position_m = {1.6, 0, 0.01 * i};
    agent.link().sendState(s);
  }
  agent.link().sendEvent({5, protocol::Severity::kWarning, "recorded event"});
  const std::uint64_t arm = client.sendCommand(protocol::ArmCmd{});
  const std::uint64_t gains = client.sendCommand(
      protocol::SetGainsCmd{protocol::Axis::kRoll, 0.8, 0.2, 0.5, true, -0.3, 0.3, 0.1});
  const std::uint64_t config = client.sendCommand(protocol::GetConfigCmd{});
  ASSERT_TRUE(waitFor([&] {
    auto final_phase = [&](std::uint64_t t) {
      const auto* r = gs.commands().find(t);
      return r && isFinal(r->phase);
    };
    bool has_event = false;
    for (const auto& e : gs.events()) has_event |= !e.local;
    return gs.store().size() == kStates && has_event && gs.config() && final_phase(arm) &&
           final_phase(gains) && final_phase(config);
  }));
  client.stop();  // every datagram the link saw went through the recorder by now
  client.setRecorder(nullptr);
  writer.value()->writeNote(writer.value()->nowUs(), "operator note");
  writer.value()->close();
  EXPECT_EQ(writer.value()->stats().failed_records, 0u);

  auto reader = session::SessionReader::open(file.string());
  ASSERT_TRUE(reader) << reader.error();
  const session::SessionReader& r = *reader.value();
  EXPECT_TRUE(r.clean());
  EXPECT_EQ(r.countOf(ItemKind::kState), gs.store().size());
  std::size_t agent_events = 0;
  for (const auto& e : gs.events()) agent_events += e.local ? 0 : 1;
  EXPECT_EQ(r.countOf(ItemKind::kEvent), agent_events);
  EXPECT_EQ(r.countOf(ItemKind::kCommand), 3u);
  EXPECT_EQ(r.countOf(ItemKind::kGainChange), 1u);
  EXPECT_EQ(r.countOf(ItemKind::kNote), 1u);
  EXPECT_EQ(r.countOf(ItemKind::kConfig), 1u);
  EXPECT_GE(r.countOf(ItemKind::kAck), 3u);  // a retried command may be acked twice
  EXPECT_EQ(r.metadata().at("role"), "ground_station");

  // The recorded commands carry the ids the link gave them and match the acks.
  const auto gain_item = r.item(r.itemsOf(ItemKind::kGainChange).front());
  ASSERT_TRUE(gain_item);
  const auto& change = std::get<session::GainChange>(gain_item->value);
  EXPECT_EQ(change.command_id, gs.commands().find(gains)->command_id);
  EXPECT_NEAR(change.gains.kp, 0.8, 1e-6);
  const auto last_state = r.item(r.itemsOf(ItemKind::kState).back());
  ASSERT_TRUE(last_state);
  EXPECT_NEAR(std::get<protocol::StateMessage>(last_state->value).position_m[2], 0.01 * kStates,
              1e-5);
  EXPECT_EQ(last_state->source->toString(), "127.0.0.1:" + std::to_string(agent.port()));
  fs::remove(file);
  fs::remove(key_path);
}

}  // namespace
}  // namespace pingpose::gs
