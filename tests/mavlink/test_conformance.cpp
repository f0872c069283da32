// Conformance with an independent MAVLink implementation, node-mavlink (scripts/mavlink-check):
// every message kind, unsigned and signed, encoded here and read there field by field (and
// byte for byte against its own serialisation), and encoded there (MAVLink 1 too) and
// decoded here; the enumeration constants compared with its enums.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include "pingpose/mavlink/codec.hpp"
#include "temp_dir.hpp"
#include "test_helpers.hpp"

namespace pingpose::mavlink {
namespace {

using test::exampleKey;
using test::filled;
using test::kTestNowUs;

using test_support::TempDir;

std::string run(const std::string& command, int* status) {
  return test_support::runCommand(command, status);
}

// A message's fields as a JSON object keyed by the MAVLink field names; 64-bit integers as
// decimal strings (JSON numbers are doubles), char arrays as strings.
struct JsonFields {
  std::string& out;
  bool first = true;

  template <class T>
  void base(const char* name, const T& v) {
    out += first ? "\"" : ",\"";
    first = false;
    out += name;
    out += "\":";
    value(v);
  }
  template <class T>
  void extension(const char* name, const T& v) {
    base(name, v);
  }

 private:
  template <class T>
  void value(const T& v) {
    if constexpr (FieldShape<T>::kCount != 0) {
      if constexpr (std::is_same_v<typename FieldShape<T>::Element, char>) {
        out += '"';
        for (const char c : v) {
          if (c == '\0') break;
          out += c;  // the test's text is letters only
        }
        out += '"';
      } else {
        out += '[';
        for (std::size_t i = 0; i < v.size(); ++i) {
          if (i) out += ',';
          value(v[i]);
        }
        out += ']';
      }
    } else if constexpr (std::is_floating_point_v<T>) {
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.17g", static_cast<double>(v));
      out += buf;
    } else if constexpr (sizeof(T) == 8) {
      out += '"';
      out += std::to_string(v);
      out += '"';
    } else {
      out += std::to_string(static_cast<std::int64_t>(v));
    }
  }
};

struct FrameSpec {
  std::size_t message;  // index into the spec's messages
  int version = 2;
  bool is_signed = false;
  std::uint8_t seq = 0, system_id = 0, component_id = 0, link_id = 0;
  std::uint64_t timestamp = 0;
};

std::string frameJson(const FrameSpec& f) {
  return "{\"message\":" + std::to_string(f.message) + ",\"version\":" + std::to_string(f.version) +
         ",\"signed\":" + (f.is_signed ? "true" : "false") + ",\"seq\":" + std::to_string(f.seq) +
         ",\"system_id\":" + std::to_string(f.system_id) +
         ",\"component_id\":" + std::to_string(f.component_id) +
         ",\"link_id\":" + std::to_string(f.link_id) + ",\"timestamp\":\"" +
         std::to_string(f.timestamp) + "\"}";
}

struct Constant {
  const char* xml_enum;
  const char* entry;
  long value;
};
#define PINGPOSE_C(ENUM, PREFIX, ENTRY) \
  { #ENUM, #ENTRY, PREFIX##_##ENTRY }
const Constant kConstants[] = {
    PINGPOSE_C(MAV_CMD, MAV_CMD, NAV_LAND),
    PINGPOSE_C(MAV_CMD, MAV_CMD, NAV_TAKEOFF),
    PINGPOSE_C(MAV_CMD, MAV_CMD, DO_SET_MODE),
    PINGPOSE_C(MAV_CMD, MAV_CMD, COMPONENT_ARM_DISARM),
    PINGPOSE_C(MAV_CMD, MAV_CMD, SET_MESSAGE_INTERVAL),
    PINGPOSE_C(MAV_CMD, MAV_CMD, REQUEST_MESSAGE),
    PINGPOSE_C(MAV_RESULT, MAV_RESULT, ACCEPTED),
    PINGPOSE_C(MAV_RESULT, MAV_RESULT, TEMPORARILY_REJECTED),
    PINGPOSE_C(MAV_RESULT, MAV_RESULT, DENIED),
    PINGPOSE_C(MAV_RESULT, MAV_RESULT, UNSUPPORTED),
    PINGPOSE_C(MAV_RESULT, MAV_RESULT, FAILED),
    PINGPOSE_C(MAV_RESULT, MAV_RESULT, IN_PROGRESS),
    PINGPOSE_C(MAV_RESULT, MAV_RESULT, CANCELLED),
    PINGPOSE_C(MAV_RESULT, MAV_RESULT, COMMAND_LONG_ONLY),
    PINGPOSE_C(MAV_RESULT, MAV_RESULT, COMMAND_INT_ONLY),
    PINGPOSE_C(MAV_RESULT, MAV_RESULT, COMMAND_UNSUPPORTED_MAV_FRAME),
    PINGPOSE_C(MAV_MODE_FLAG, MAV_MODE_FLAG, CUSTOM_MODE_ENABLED),
    PINGPOSE_C(MAV_MODE_FLAG, MAV_MODE_FLAG, TEST_ENABLED),
    PINGPOSE_C(MAV_MODE_FLAG, MAV_MODE_FLAG, AUTO_ENABLED),
    PINGPOSE_C(MAV_MODE_FLAG, MAV_MODE_FLAG, GUIDED_ENABLED),
    PINGPOSE_C(MAV_MODE_FLAG, MAV_MODE_FLAG, STABILIZE_ENABLED),
    PINGPOSE_C(MAV_MODE_FLAG, MAV_MODE_FLAG, HIL_ENABLED),
    PINGPOSE_C(MAV_MODE_FLAG, MAV_MODE_FLAG, MANUAL_INPUT_ENABLED),
    PINGPOSE_C(MAV_MODE_FLAG, MAV_MODE_FLAG, SAFETY_ARMED),
    PINGPOSE_C(MAV_AUTOPILOT, MAV_AUTOPILOT, GENERIC),
    PINGPOSE_C(MAV_AUTOPILOT, MAV_AUTOPILOT, ARDUPILOTMEGA),
    PINGPOSE_C(MAV_AUTOPILOT, MAV_AUTOPILOT, INVALID),
    PINGPOSE_C(MAV_AUTOPILOT, MAV_AUTOPILOT, PX4),
    PINGPOSE_C(MAV_TYPE, MAV_TYPE, GENERIC),
    PINGPOSE_C(MAV_TYPE, MAV_TYPE, FIXED_WING),
    PINGPOSE_C(MAV_TYPE, MAV_TYPE, QUADROTOR),
    PINGPOSE_C(MAV_TYPE, MAV_TYPE, COAXIAL),
    PINGPOSE_C(MAV_TYPE, MAV_TYPE, HELICOPTER),
    PINGPOSE_C(MAV_TYPE, MAV_TYPE, GCS),
    PINGPOSE_C(MAV_TYPE, MAV_TYPE, HEXAROTOR),
    PINGPOSE_C(MAV_TYPE, MAV_TYPE, OCTOROTOR),
    PINGPOSE_C(MAV_TYPE, MAV_TYPE, TRICOPTER),
    PINGPOSE_C(MAV_TYPE, MAV_TYPE, ONBOARD_CONTROLLER),
    PINGPOSE_C(MAV_TYPE, MAV_TYPE, GIMBAL),
    PINGPOSE_C(MAV_TYPE, MAV_TYPE, DODECAROTOR),
    PINGPOSE_C(MAV_TYPE, MAV_TYPE, CAMERA),
    PINGPOSE_C(MAV_TYPE, MAV_TYPE, DECAROTOR),
    PINGPOSE_C(MAV_STATE, MAV_STATE, UNINIT),
    PINGPOSE_C(MAV_STATE, MAV_STATE, BOOT),
    PINGPOSE_C(MAV_STATE, MAV_STATE, CALIBRATING),
    PINGPOSE_C(MAV_STATE, MAV_STATE, STANDBY),
    PINGPOSE_C(MAV_STATE, MAV_STATE, ACTIVE),
    PINGPOSE_C(MAV_STATE, MAV_STATE, CRITICAL),
    PINGPOSE_C(MAV_STATE, MAV_STATE, EMERGENCY),
    PINGPOSE_C(MAV_STATE, MAV_STATE, POWEROFF),
    PINGPOSE_C(MAV_STATE, MAV_STATE, FLIGHT_TERMINATION),
    PINGPOSE_C(MAV_LANDED_STATE, MAV_LANDED_STATE, UNDEFINED),
    PINGPOSE_C(MAV_LANDED_STATE, MAV_LANDED_STATE, ON_GROUND),
    PINGPOSE_C(MAV_LANDED_STATE, MAV_LANDED_STATE, IN_AIR),
    PINGPOSE_C(MAV_LANDED_STATE, MAV_LANDED_STATE, TAKEOFF),
    PINGPOSE_C(MAV_LANDED_STATE, MAV_LANDED_STATE, LANDING),
    PINGPOSE_C(MAV_VTOL_STATE, MAV_VTOL_STATE, UNDEFINED),
    PINGPOSE_C(MAV_VTOL_STATE, MAV_VTOL_STATE, TRANSITION_TO_FW),
    PINGPOSE_C(MAV_VTOL_STATE, MAV_VTOL_STATE, TRANSITION_TO_MC),
    PINGPOSE_C(MAV_VTOL_STATE, MAV_VTOL_STATE, MC),
    PINGPOSE_C(MAV_VTOL_STATE, MAV_VTOL_STATE, FW),
    PINGPOSE_C(MAV_FRAME, MAV_FRAME, LOCAL_NED),
    PINGPOSE_C(MAV_FRAME, MAV_FRAME, LOCAL_OFFSET_NED),
    PINGPOSE_C(MAV_FRAME, MAV_FRAME, BODY_NED),
    PINGPOSE_C(MAV_FRAME, MAV_FRAME, BODY_OFFSET_NED),
    PINGPOSE_C(MAV_FRAME, MAV_FRAME, BODY_FRD),
    PINGPOSE_C(MAV_FRAME, MAV_FRAME, LOCAL_FRD),
    PINGPOSE_C(MAV_FRAME, MAV_FRAME, LOCAL_FLU),
    PINGPOSE_C(MAV_ESTIMATOR_TYPE, MAV_ESTIMATOR_TYPE, UNKNOWN),
    PINGPOSE_C(MAV_ESTIMATOR_TYPE, MAV_ESTIMATOR_TYPE, NAIVE),
    PINGPOSE_C(MAV_ESTIMATOR_TYPE, MAV_ESTIMATOR_TYPE, VISION),
    PINGPOSE_C(MAV_ESTIMATOR_TYPE, MAV_ESTIMATOR_TYPE, VIO),
    PINGPOSE_C(MAV_ESTIMATOR_TYPE, MAV_ESTIMATOR_TYPE, GPS),
    PINGPOSE_C(MAV_ESTIMATOR_TYPE, MAV_ESTIMATOR_TYPE, GPS_INS),
    PINGPOSE_C(MAV_ESTIMATOR_TYPE, MAV_ESTIMATOR_TYPE, MOCAP),
    PINGPOSE_C(MAV_ESTIMATOR_TYPE, MAV_ESTIMATOR_TYPE, LIDAR),
    PINGPOSE_C(MAV_ESTIMATOR_TYPE, MAV_ESTIMATOR_TYPE, AUTOPILOT),
    PINGPOSE_C(MAV_COMPONENT, MAV_COMP_ID, ALL),
    PINGPOSE_C(MAV_COMPONENT, MAV_COMP_ID, AUTOPILOT1),
    PINGPOSE_C(MAV_COMPONENT, MAV_COMP_ID, MISSIONPLANNER),
    PINGPOSE_C(MAV_COMPONENT, MAV_COMP_ID, ONBOARD_COMPUTER),
    PINGPOSE_C(MAV_COMPONENT, MAV_COMP_ID, PATHPLANNER),
    PINGPOSE_C(MAV_COMPONENT, MAV_COMP_ID, VISUAL_INERTIAL_ODOMETRY),
    PINGPOSE_C(MAV_SEVERITY, MAV_SEVERITY, EMERGENCY),
    PINGPOSE_C(MAV_SEVERITY, MAV_SEVERITY, ALERT),
    PINGPOSE_C(MAV_SEVERITY, MAV_SEVERITY, CRITICAL),
    PINGPOSE_C(MAV_SEVERITY, MAV_SEVERITY, ERROR),
    PINGPOSE_C(MAV_SEVERITY, MAV_SEVERITY, WARNING),
    PINGPOSE_C(MAV_SEVERITY, MAV_SEVERITY, NOTICE),
    PINGPOSE_C(MAV_SEVERITY, MAV_SEVERITY, INFO),
    PINGPOSE_C(MAV_SEVERITY, MAV_SEVERITY, DEBUG),
    PINGPOSE_C(ATTITUDE_TARGET_TYPEMASK, ATTITUDE_TARGET_TYPEMASK, BODY_ROLL_RATE_IGNORE),
    PINGPOSE_C(ATTITUDE_TARGET_TYPEMASK, ATTITUDE_TARGET_TYPEMASK, BODY_PITCH_RATE_IGNORE),
    PINGPOSE_C(ATTITUDE_TARGET_TYPEMASK, ATTITUDE_TARGET_TYPEMASK, BODY_YAW_RATE_IGNORE),
    PINGPOSE_C(ATTITUDE_TARGET_TYPEMASK, ATTITUDE_TARGET_TYPEMASK, THRUST_BODY_SET),
    PINGPOSE_C(ATTITUDE_TARGET_TYPEMASK, ATTITUDE_TARGET_TYPEMASK, THROTTLE_IGNORE),
    PINGPOSE_C(ATTITUDE_TARGET_TYPEMASK, ATTITUDE_TARGET_TYPEMASK, ATTITUDE_IGNORE),
    PINGPOSE_C(POSITION_TARGET_TYPEMASK, POSITION_TARGET_TYPEMASK, X_IGNORE),
    PINGPOSE_C(POSITION_TARGET_TYPEMASK, POSITION_TARGET_TYPEMASK, Y_IGNORE),
    PINGPOSE_C(POSITION_TARGET_TYPEMASK, POSITION_TARGET_TYPEMASK, Z_IGNORE),
    PINGPOSE_C(POSITION_TARGET_TYPEMASK, POSITION_TARGET_TYPEMASK, VX_IGNORE),
    PINGPOSE_C(POSITION_TARGET_TYPEMASK, POSITION_TARGET_TYPEMASK, VY_IGNORE),
    PINGPOSE_C(POSITION_TARGET_TYPEMASK, POSITION_TARGET_TYPEMASK, VZ_IGNORE),
    PINGPOSE_C(POSITION_TARGET_TYPEMASK, POSITION_TARGET_TYPEMASK, AX_IGNORE),
    PINGPOSE_C(POSITION_TARGET_TYPEMASK, POSITION_TARGET_TYPEMASK, AY_IGNORE),
    PINGPOSE_C(POSITION_TARGET_TYPEMASK, POSITION_TARGET_TYPEMASK, AZ_IGNORE),
    PINGPOSE_C(POSITION_TARGET_TYPEMASK, POSITION_TARGET_TYPEMASK, FORCE_SET),
    PINGPOSE_C(POSITION_TARGET_TYPEMASK, POSITION_TARGET_TYPEMASK, YAW_IGNORE),
    PINGPOSE_C(POSITION_TARGET_TYPEMASK, POSITION_TARGET_TYPEMASK, YAW_RATE_IGNORE),
};
#undef PINGPOSE_C

constexpr std::uint64_t kOurSeed = 100;   // the messages pingpose encodes
constexpr std::uint64_t kNodeSeed = 200;  // the messages node-mavlink encodes

TEST(MavlinkConformance, NodeMavlinkReadsOurFramesAndWeReadItsFrames) {
  TempDir dir;
  std::string messages;
  std::vector<FrameSpec> ours, theirs;
  std::vector<std::uint8_t> our_bytes;
  Encoder plain(1, MAV_COMP_ID_ONBOARD_COMPUTER);
  Encoder signer(1, MAV_COMP_ID_ONBOARD_COMPUTER);
  signer.setSigning(exampleKey(), 7);
  std::size_t index = 0;
  std::size_t heartbeat = 0, attitude = 0;  // node's messages sent as MAVLink 1 too
  const std::uint64_t node_t0 = signingTimestamp(kTestNowUs);
  auto addMessage = [&](const char* name, std::uint32_t id, const std::string& fields) {
    if (!messages.empty()) messages += ',';
    messages += "{\"name\":\"" + std::string(name) + "\",\"id\":" + std::to_string(id) +
                ",\"fields\":{" + fields + "}}";
    return index++;
  };
  forEachMessageType([&]<class Msg>(std::type_identity<Msg>) {
    const Msg m = filled<Msg>(kOurSeed + Msg::kId);
    std::string fields;
    JsonFields j{fields};
    Msg::visitFields(j, m);
    const std::size_t i = addMessage(Msg::kName, Msg::kId, fields);
    ours.push_back({i, 2, false, plain.nextSeq(), 1, MAV_COMP_ID_ONBOARD_COMPUTER});
    plain.encode(m, kTestNowUs, &our_bytes);
    const std::uint8_t seq = signer.nextSeq();
    signer.encode(m, kTestNowUs + 1000 * i, &our_bytes);
    ours.push_back(
        {i, 2, true, seq, 1, MAV_COMP_ID_ONBOARD_COMPUTER, 7, signer.lastSignatureTimestamp()});
  });
  forEachMessageType([&]<class Msg>(std::type_identity<Msg>) {
    std::string fields;
    JsonFields j{fields};
    const Msg m = filled<Msg>(kNodeSeed + Msg::kId);
    Msg::visitFields(j, m);
    const std::size_t i = addMessage(Msg::kName, Msg::kId, fields);
    if constexpr (std::is_same_v<Msg, Heartbeat>) heartbeat = i;
    if constexpr (std::is_same_v<Msg, Attitude>) attitude = i;
    const auto n = static_cast<std::uint8_t>(theirs.size());
    theirs.push_back({i, 2, false, n, 1, MAV_COMP_ID_AUTOPILOT1});
    theirs.push_back({i, 2, true, static_cast<std::uint8_t>(n + 1), 1, MAV_COMP_ID_AUTOPILOT1, 3,
                      node_t0 + 7 * i});
  });
  theirs.push_back({heartbeat, 1, false, 250, 1, MAV_COMP_ID_AUTOPILOT1});
  theirs.push_back({attitude, 1, false, 251, 1, MAV_COMP_ID_AUTOPILOT1});

  std::string spec = "{\"key\":\"";
  for (const std::uint8_t b : exampleKey().secret) {
    char h[3];
    std::snprintf(h, sizeof h, "%02x", b);
    spec += h;
  }
  spec += "\",\"messages\":[" + messages + "],\"cpp_frames\":[";
  for (std::size_t i = 0; i < ours.size(); ++i) {
    if (i) spec += ',';
    spec += frameJson(ours[i]);
  }
  spec += "],\"node_frames\":[";
  for (std::size_t i = 0; i < theirs.size(); ++i) {
    if (i) spec += ',';
    spec += frameJson(theirs[i]);
  }
  spec += "],\"constants\":[";
  for (std::size_t i = 0; i < std::size(kConstants); ++i) {
    const Constant& c = kConstants[i];
    spec += std::string(i ? "," : "") + "{\"enum\":\"" + c.xml_enum + "\",\"entry\":\"" + c.entry +
            "\",\"value\":" + std::to_string(c.value) + "}";
  }
  spec += "]}";
  std::ofstream(dir.file("spec.json")) << spec;
  std::ofstream(dir.file("ours.bin"), std::ios::binary)
      .write(reinterpret_cast<const char*>(our_bytes.data()),
             static_cast<std::streamsize>(our_bytes.size()));

  const std::string check = PINGPOSE_MAVLINK_CHECK_DIR;
  int status = 0;
  const std::string install = run("bash '" + check + "/install.sh' 2>&1", &status);
  if (status != 0) {
    // No node/npm or no registry: a missing dependency, not a pass.
    FAIL() << "scripts/mavlink-check/install.sh failed (needs nodejs and npm): " << install;
  }
  const std::string out =
      run("node '" + check + "/conformance.mjs' '" + dir.file("spec.json") + "' '" +
              dir.file("ours.bin") + "' '" + dir.file("theirs.bin") + "' 2>&1",
          &status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_NE(out.find("\"errors\":[]"), std::string::npos) << out;
  EXPECT_NE(out.find("\"cpp_frames_checked\":" + std::to_string(ours.size()) + ","),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("\"constants_checked\":" + std::to_string(std::size(kConstants)) + ","),
            std::string::npos)
      << out;

  // (b) node-mavlink's frames, decoded here.
  std::ifstream in(dir.file("theirs.bin"), std::ios::binary);
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), {}};
  ASSERT_FALSE(bytes.empty()) << out;
  Parser parser;
  parser.setSigning(exampleKey(), false);
  std::size_t n = 0;
  parser.feed(bytes, kTestNowUs, [&](const Packet& p) {
    ASSERT_LT(n, theirs.size());
    const FrameSpec& want = theirs[n++];
    SCOPED_TRACE("node-mavlink frame " + std::to_string(n - 1));
    EXPECT_EQ(p.version, want.version);
    EXPECT_EQ(p.is_signed, want.is_signed);
    EXPECT_EQ(p.seq, want.seq);
    EXPECT_EQ(p.system_id, want.system_id);
    EXPECT_EQ(p.component_id, want.component_id);
    if (want.is_signed) {
      EXPECT_EQ(p.link_id, want.link_id);
      EXPECT_EQ(p.signature_timestamp, want.timestamp);
    }
    bool matched = false;
    std::size_t kind = 0;
    forEachMessageType([&]<class Msg>(std::type_identity<Msg>) {
      if (kind++ != want.message - kMessageCount) return;
      const auto m = decode<Msg>(p);
      ASSERT_TRUE(m.has_value()) << Msg::kName << " expected, got id " << p.msg_id;
      Msg expected = filled<Msg>(kNodeSeed + Msg::kId);
      if (want.version == 1) {
        // MAVLink 1 carries the base fields only.
        std::array<std::uint8_t, kMaxPayloadBytes> payload{};
        encodePayload(expected, payload);
        expected = decodePayload<Msg>(std::span(payload).first(kLayout<Msg>.min_length));
      }
      EXPECT_TRUE(*m == expected) << Msg::kName;
      matched = true;
    });
    EXPECT_TRUE(matched);
  });
  EXPECT_EQ(n, theirs.size());
  const ParserStats& s = parser.stats();
  EXPECT_EQ(s.frames_ok, theirs.size());
  EXPECT_EQ(s.crc_errors + s.unknown_ids + s.bad_signatures + s.replayed + s.bytes_dropped, 0u);
}

}  // namespace
}  // namespace pingpose::mavlink
