// PROTOCOL.md's hex examples are checked byte for byte against the encoder, and decoded
// from the document's own text.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "pingpose/protocol/auth.hpp"
#include "pingpose/protocol/codec.hpp"
#include "test_helpers.hpp"

namespace pingpose::protocol {
namespace {

// 2024-01-01T00:00:00Z in 10 us units since 2015-01-01T00:00:00Z.
constexpr std::uint64_t kExampleStamp = 28399680000000ull;
constexpr std::uint16_t kGroundId = 0x2A01;
constexpr std::uint16_t kAgentId = 0x0A0A;
constexpr std::uint64_t kSession = 0x0123456789ABCDEFull;

struct Example {
  const char* name;
  std::uint16_t sender;
  std::uint16_t sequence;
  std::uint64_t stamp;
  Message message;
  std::optional<std::uint64_t> bound_to;
};

std::vector<Example> examples() {
  return {
      {"hello", kGroundId, 0, kExampleStamp,
       Heartbeat{Role::kGroundStation, FlightState::kIdle, false, 1500, 0, 0}, std::nullopt},
      {"agent-heartbeat", kAgentId, 0, kExampleStamp + 20,
       Heartbeat{Role::kAgent, FlightState::kArmed, true, 61000, kSession, 3}, std::nullopt},
      {"command", kGroundId, 1, kExampleStamp + 100, Command{7, TakeOffCmd{0.8}}, kSession},
      {"ack", kAgentId, 1, kExampleStamp + 135,
       Ack{7, CommandKind::kTakeOff, AckStatus::kInProgress, "climbing"}, std::nullopt},
      {"state", kAgentId, 2, kExampleStamp + 1667, test::sampleState(true), std::nullopt},
      {"notice", kAgentId, 3, kExampleStamp + 1700,
       Notice{static_cast<std::uint8_t>(DropReason::kBadTag),
              static_cast<std::uint8_t>(MessageType::kCommand), kSession},
       std::nullopt},
      {"autopilot-status", kAgentId, 4, kExampleStamp + 1800, test::sampleAutopilot(),
       std::nullopt},
  };
}

std::vector<std::uint8_t> encodeExample(const Example& e) {
  Signer signer(test::exampleKey(), e.sender);
  std::vector<std::uint8_t> buf(kMaxDatagramBytes);
  buf.resize(signer.sealNumbered(e.message, e.stamp, buf, e.sequence, e.bound_to));
  return buf;
}

// The hex in the fenced block after "<!-- example: NAME -->".
std::optional<std::vector<std::uint8_t>> docExample(const std::string& doc,
                                                    const std::string& name) {
  const std::string marker = "<!-- example: " + name + " -->";
  auto at = doc.find(marker);
  if (at == std::string::npos) return std::nullopt;
  auto open = doc.find("```", at);
  auto body = doc.find('\n', open);
  auto close = doc.find("```", body);
  if (open == std::string::npos || close == std::string::npos) return std::nullopt;
  return fromHex(doc.substr(body + 1, close - body - 1));
}

std::string readDoc() {
  std::ifstream in(PINGPOSE_PROTOCOL_DOC);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// 16 bytes per line, as in the document.
std::string hexBlock(const std::vector<std::uint8_t>& d) {
  std::string out;
  for (std::size_t i = 0; i < d.size(); i += 16)
    out += toHex(std::span(d).subspan(i, std::min<std::size_t>(16, d.size() - i))) + "\n";
  return out;
}

TEST(ProtocolDoc, HexExamplesMatchTheEncoderByteForByte) {
  const std::string doc = readDoc();
  ASSERT_FALSE(doc.empty()) << PINGPOSE_PROTOCOL_DOC;
  for (const auto& e : examples()) {
    const auto expected = encodeExample(e);
    const auto in_doc = docExample(doc, e.name);
    if (!in_doc) {
      ADD_FAILURE() << "no example '" << e.name << "'; it should read:\n" << hexBlock(expected);
      continue;
    }
    EXPECT_EQ(*in_doc, expected) << e.name << " should read:\n" << hexBlock(expected);
  }
}

TEST(ProtocolDoc, ExamplesDecodeFromTheDocumentWithTheExampleKey) {
  const std::string doc = readDoc();
  Verifier verifier(test::exampleKey());
  auto open = [&](const char* name, std::uint64_t now,
                  std::optional<std::uint64_t> session = std::nullopt) {
    auto bytes = docExample(doc, name);
    EXPECT_TRUE(bytes) << name;
    Verified v = verifier.open(bytes.value_or(std::vector<std::uint8_t>{}), now, session);
    EXPECT_EQ(v.reason, DropReason::kNone) << name << ": " << toString(v.reason);
    return v;
  };
  auto hb = open("hello", kExampleStamp);
  ASSERT_TRUE(hb.datagram);
  EXPECT_EQ(hb.datagram->header.sender_id, kGroundId);
  EXPECT_FALSE(hb.bound);
  EXPECT_EQ(std::get<Heartbeat>(hb.datagram->message).uptime_ms, 1500u);

  auto ahb = open("agent-heartbeat", kExampleStamp);
  ASSERT_TRUE(ahb.datagram);
  EXPECT_EQ(std::get<Heartbeat>(ahb.datagram->message).session_id, kSession);
  EXPECT_EQ(std::get<Heartbeat>(ahb.datagram->message).config_version, 3u);

  // The command is bound to the session of the heartbeat: void in any other run.
  auto cmd_bytes = *docExample(doc, "command");
  {
    Verifier other_run(test::exampleKey());
    EXPECT_EQ(other_run.open(cmd_bytes, kExampleStamp, kSession + 1).reason, DropReason::kBadTag);
  }
  auto cmd = open("command", kExampleStamp, kSession);
  ASSERT_TRUE(cmd.datagram);
  EXPECT_TRUE(cmd.bound);
  const auto& c = std::get<Command>(cmd.datagram->message);
  EXPECT_EQ(c.id, 7u);
  EXPECT_NEAR(std::get<TakeOffCmd>(c.body).height_m, 0.8, 1e-7);

  auto ack = open("ack", kExampleStamp);
  ASSERT_TRUE(ack.datagram);
  const auto& a = std::get<Ack>(ack.datagram->message);
  EXPECT_EQ(a.command_id, 7u);
  EXPECT_EQ(a.status, AckStatus::kInProgress);
  EXPECT_EQ(a.reason, "climbing");

  auto st = open("state", kExampleStamp);
  ASSERT_TRUE(st.datagram);
  const auto& s = std::get<StateMessage>(st.datagram->message);
  EXPECT_EQ(s.flight_state, FlightState::kHovering);
  EXPECT_NEAR(s.position_m[0], 1.601, 1e-9);  // 1601 mm, as the document's table says
  EXPECT_NEAR(s.setpoint_yaw_rad, 3.1416, 1e-9);
  EXPECT_EQ(st.datagram->header.stamp_10us, kExampleStamp + 1667);
  auto notice = open("notice", kExampleStamp);
  ASSERT_TRUE(notice.datagram);
  EXPECT_EQ(std::get<Notice>(notice.datagram->message).session_id, kSession);
  auto ap = open("autopilot-status", kExampleStamp);
  ASSERT_TRUE(ap.datagram);
  const auto& ap_status = std::get<AutopilotStatus>(ap.datagram->message);
  EXPECT_TRUE(ap_status.connected);
  EXPECT_TRUE(ap_status.armed);
  EXPECT_EQ(ap_status.landed_state, LandedState::kInAir);
  EXPECT_EQ(ap_status.custom_mode, 393216u);
  EXPECT_NEAR(ap_status.battery_voltage_v, 16.2, 1e-9);  // 1620 x 10 mV, as the document says
  EXPECT_EQ(ap_status.mode, "OFFBOARD");
  EXPECT_EQ(ap_status.link, "udp-listen:0.0.0.0:14540");
  // The document's replay example: the same state datagram again is refused.
  EXPECT_EQ(verifier.open(*docExample(doc, "state"), kExampleStamp).reason, DropReason::kReplayed);
}

}  // namespace
}  // namespace pingpose::protocol
