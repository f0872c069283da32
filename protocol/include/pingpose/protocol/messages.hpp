#pragma once
// Messages of the agent <-> ground station link (PROTOCOL.md), in SI units and doubles. The
// codec (codec.hpp) quantises them to the wire format; nothing here depends on Asio or Qt.
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "pingpose/common/axis.hpp"
#include "pingpose/common/flight_state.hpp"

namespace pingpose::protocol {

inline constexpr std::uint8_t kProtocolVersion = 2;
// Version 1 (no session binding, 8-byte heartbeats) is still decoded for old session files;
// live links refuse it.
inline constexpr std::uint8_t kLegacyProtocolVersion = 1;
inline constexpr std::uint16_t kDefaultPort = 14650;
// No datagram of this protocol is larger, so none is fragmented by IP on a 1280-byte MTU.
inline constexpr std::size_t kMaxDatagramBytes = 1200;

enum class MessageType : std::uint8_t {
  kHeartbeat = 0x01,
  kState = 0x02,
  kEvent = 0x03,
  kFragment = 0x04,
  kNotice = 0x05,
  kLinkStats = 0x06,
  kAutopilotStatus = 0x07,
  kCommand = 0x10,
  kAck = 0x11,
};

// The flight manager's states (wire values 0..8), defined once in common.
using pingpose::FlightState;
using pingpose::flightStateFromString;
using pingpose::kFlightStateCount;
using pingpose::toString;

// The paper's four loops (common/axis.hpp); the enum's value is the wire's axis byte.
using pingpose::Axis;
using pingpose::kAxisCount;
const char* toString(Axis axis);
std::optional<Axis> axisFromString(const std::string& name);

enum class Role : std::uint8_t { kAgent = 1, kGroundStation = 2 };
const char* toString(Role role);  // "agent", "ground_station"; "unknown" for other values

struct Heartbeat {
  Role role = Role::kGroundStation;
  FlightState flight_state = FlightState::kIdle;  // the agent's; kIdle from ground stations
  bool simulating = false;                        // agent flies the simulator
  std::uint32_t uptime_ms = 0;                    // sender's time since start, wraps
  // Agent: the random, non-zero id of this run, which ground stations bind their datagrams
  // to (PROTOCOL.md, "Sessions"). Ground stations send 0.
  std::uint64_t session_id = 0;
  // Agent: +1 on every configuration change (gains, colour thresholds, thumbnails), so
  // ground stations know when to fetch the configuration again. Ground stations send 0.
  std::uint32_t config_version = 0;
};

struct PidTerms {
  double p = 0, i = 0, d = 0, output = 0;
};

// The command sent to the vehicle's low-level board (pingpose::VehicleCommand's fields).
struct VehicleCommandTerms {
  double roll_rad = 0, pitch_rad = 0, yaw_rate_rad_s = 0, thrust_n = 0;
  bool motors_on = false;
};

// Per-frame processing time of the agent's stages, microseconds (saturate at 65535).
struct StageTiming {
  double detect_us = 0, pose_us = 0, control_us = 0, total_us = 0;
};

// Agent -> ground stations at the camera rate. Positions in the world frame W (m), angles
// roll/pitch/yaw (rad, ZYX, body FLU), velocity in W (m/s), marker pixels in image (u, v)
// order L, M, R, S. Quantisation on the wire: see PROTOCOL.md ("State").
struct StateMessage {
  std::uint64_t time_us = 0;  // microseconds since the agent's start (48 bits on the wire)
  FlightState flight_state = FlightState::kIdle;
  bool pose_valid = false;
  bool markers_valid = false;
  double confidence = 0;  // [0, 1]
  std::array<double, 3> position_m{0, 0, 0};
  std::array<double, 3> rpy_rad{0, 0, 0};
  std::array<double, 3> velocity_m_s{0, 0, 0};
  std::array<std::array<double, 2>, 4> markers_px{};
  std::array<double, 3> setpoint_position_m{0, 0, 0};
  double setpoint_yaw_rad = 0;
  std::array<PidTerms, kAxisCount> pid{};  // indexed by Axis
  VehicleCommandTerms command;
  StageTiming timing;
  // Present only when simulating: the simulator's true pose.
  struct Truth {
    std::array<double, 3> position_m{0, 0, 0};
    std::array<double, 3> rpy_rad{0, 0, 0};
  };
  std::optional<Truth> truth;
};

enum class Severity : std::uint8_t {
  kDebug = 0,
  kInfo = 1,
  kWarning = 2,
  kError = 3,
  kCritical = 4
};
inline constexpr int kSeverityCount = 5;
const char* toString(Severity severity);

struct Event {
  std::uint64_t time_us = 0;  // agent time, as StateMessage::time_us
  Severity severity = Severity::kInfo;
  std::string text;  // UTF-8; the encoder truncates it to fit one datagram
};

// Agent -> the sender of a datagram it dropped for authentication reasons (bad tag, stale
// or future stamp, not bound to this run's session, wrong version), so that the ground
// station can tell a wrong key or clock from an absent agent. Rate-limited and never larger
// than the datagram it answers (PROTOCOL.md, "Notices").
struct Notice {
  std::uint8_t reason = 0;        // the DropReason code (codec.hpp)
  std::uint8_t dropped_type = 0;  // message type byte of the dropped datagram
  std::uint64_t session_id = 0;   // the agent's current session
};

// Agent -> ground stations at 1 Hz: the link's datagram counters since the agent started.
struct LinkStats {
  std::uint64_t time_us = 0;  // agent time, as StateMessage::time_us
  std::uint8_t ground_stations = 0;
  std::uint32_t received = 0, accepted = 0, duplicate_commands = 0;
  // Dropped datagrams per DropReason code 1..dropped.size() (index 0 is code 1).
  std::vector<std::uint32_t> dropped;
};

// MAVLink's MAV_STATE, the autopilot's system status (wire values 0..8, MAVLink's numbers).
enum class AutopilotSystemStatus : std::uint8_t {
  kUninit = 0,
  kBoot = 1,
  kCalibrating = 2,
  kStandby = 3,
  kActive = 4,
  kCritical = 5,
  kEmergency = 6,
  kPoweroff = 7,
  kFlightTermination = 8,
};
inline constexpr int kAutopilotSystemStatusCount = 9;
const char* toString(AutopilotSystemStatus status);  // "uninit", ..., "flight_termination"

// MAVLink's MAV_LANDED_STATE (wire values 0..4, MAVLink's numbers).
enum class LandedState : std::uint8_t {
  kUndefined = 0,
  kOnGround = 1,
  kInAir = 2,
  kTakeoff = 3,
  kLanding = 4,
};
inline constexpr int kLandedStateCount = 5;
const char* toString(LandedState state);  // "undefined", "on_ground", "in_air", ...

// Agent -> ground stations, only while the vehicle has an autopilot of its own (MAVLink; never
// the simulator): what the autopilot reports, when it changes and at least at 1 Hz.
struct AutopilotStatus {
  std::uint64_t time_us = 0;  // agent time, as StateMessage::time_us
  bool connected = false;     // the autopilot's heartbeat within the vehicle link's timeout
  bool armed = false;
  AutopilotSystemStatus system_status = AutopilotSystemStatus::kUninit;
  LandedState landed_state = LandedState::kUndefined;
  std::uint32_t custom_mode = 0;  // the autopilot's own mode number (HEARTBEAT.custom_mode)
  double battery_voltage_v = std::numeric_limits<double>::quiet_NaN();      // NaN: unknown
  double battery_remaining_pct = std::numeric_limits<double>::quiet_NaN();  // NaN: unknown
  std::string autopilot;  // "PX4", "ArduPilot", "unknown"; empty before its first heartbeat
  std::string mode;       // the mode's name ("OFFBOARD", "GUIDED_NOGPS", ...)
  std::string phase;      // the agent's hand-over ("idle", "arming", "engaged", ...)
  std::string link;       // the transport ("udp-listen:0.0.0.0:14540", "serial:/dev/ttyAMA0")
};

// One line for an operator, e.g. "autopilot PX4 connected, mode OFFBOARD (custom_mode
// 393216), armed, system active, landed state in_air, battery 16.20 V 87 %, hand-over engaged,
// link udp-listen:0.0.0.0:14540"; "LINK LOST" for a silent autopilot.
std::string describe(const AutopilotStatus& status);

// Content carried by fragments (generic fragmentation of payloads larger than a datagram).
enum class ContentType : std::uint8_t { kThumbnail = 1, kConfig = 2, kSchema = 3 };

// One fragment of a blob; see fragment.hpp for splitting and reassembly.
struct Fragment {
  ContentType content = ContentType::kThumbnail;
  std::uint16_t transfer_id = 0;
  std::uint16_t index = 0;
  std::uint16_t count = 1;
  std::uint32_t offset = 0;      // byte offset of data in the blob
  std::uint32_t total_size = 0;  // blob size, bytes
  std::vector<std::uint8_t> data;
};
using ThumbnailFragment = Fragment;  // a Fragment with content == kThumbnail

// A camera thumbnail: JPEG bytes of a downscaled frame (blob layout in PROTOCOL.md).
struct Thumbnail {
  std::uint64_t time_us = 0;
  std::uint16_t width_px = 0, height_px = 0;
  std::vector<std::uint8_t> jpeg;
};

// The agent's configuration, the reply to get_config (YAML text); also the reply to
// get_schema (its configuration schema, YAML text; content kSchema).
struct ConfigText {
  std::uint32_t command_id = 0;  // the get_config or get_schema command it answers
  std::string yaml;
};

// --- Commands (ground station -> agent) ---
enum class CommandKind : std::uint8_t {
  kArm = 1,
  kDisarm = 2,
  kTakeOff = 3,
  kLand = 4,
  kHold = 5,
  kSetSetpoint = 6,
  kSetGains = 7,
  kGetConfig = 8,
  kSetThumbnails = 9,
  kSetColourThresholds = 10,
  kEmergencyStop = 11,
  kReset = 12,
  kSimulator = 13,
  kGetSchema = 14,
};
inline constexpr std::uint8_t kMaxCommandKind = 14;
const char* toString(CommandKind kind);  // e.g. "take_off"; "unknown" for other values

struct ArmCmd {};
struct DisarmCmd {};
struct TakeOffCmd {
  double height_m = 0.8;
};
struct LandCmd {};
struct HoldCmd {};
struct SetSetpointCmd {  // world frame W
  double x_m = 0, y_m = 0, z_m = 0, yaw_rad = 0;
};
struct SetGainsCmd {
  Axis axis = Axis::kRoll;
  double kp = 0, ki = 0, kd = 0;
  // When false the three limits are not sent meaningfully and the agent keeps its own.
  bool limits_given = false;
  double output_min = 0, output_max = 0;  // controller output limits, output units
  double integral_limit = 0;              // |integral term| limit, output units
};
struct GetConfigCmd {};
struct SetThumbnailsCmd {
  double rate_hz = 10;  // 0 turns thumbnails off
  std::uint16_t width_px = 160, height_px = 120;
};
struct SetColourThresholdsCmd {  // the detector's HSV thresholds (detector.colour.*)
  double hue_min_deg = 6, hue_max_deg = 40, min_saturation = 0.6, min_value = 0.18;
};
struct EmergencyStopCmd {};
// Leaves emergency_stopped or crashed (or idle, landed) for idle; the simulator puts the
// vehicle back at its start pose.
struct ResetCmd {};
// The simulator's operator controls (an agent flying the simulator only).
enum class SimAction : std::uint8_t { kPlace = 1, kWindOn = 2, kWindOff = 3, kGust = 4 };
inline constexpr std::uint8_t kMaxSimAction = 4;
const char* toString(SimAction action);  // "place", "wind_on", "wind_off", "gust"
struct SimulatorCmd {
  SimAction action = SimAction::kPlace;
  // kPlace: a reset that puts the vehicle on the floor at (x_m, y_m) in W facing yaw_rad
  // instead of the start pose (also clears a crash).
  double x_m = 0, y_m = 0, yaw_rad = 0;
  // kGust: one gust of peak speed_m_s blowing towards direction_rad (W, from +X towards +Y),
  // a 1 - cos profile over duration_s. kWindOn: the configured sim.wind again; kWindOff:
  // still air (no mean wind, turbulence or gusts).
  double speed_m_s = 0, direction_rad = 0, duration_s = 0;
};

// Asks for one page of the configuration schema: keys with type, unit, range, default,
// whether they are set live and a description (PROTOCOL.md 4.2). Page 0 says how many.
struct GetSchemaCmd {
  std::uint16_t page = 0;
};

// Alternative order matches CommandKind - 1.
using CommandBody =
    std::variant<ArmCmd, DisarmCmd, TakeOffCmd, LandCmd, HoldCmd, SetSetpointCmd, SetGainsCmd,
                 GetConfigCmd, SetThumbnailsCmd, SetColourThresholdsCmd, EmergencyStopCmd, ResetCmd,
                 SimulatorCmd, GetSchemaCmd>;

struct Command {
  std::uint32_t id = 0;  // chosen by the sender; a repeat of (sender, id) is not re-executed
  CommandBody body;
  CommandKind kind() const { return static_cast<CommandKind>(body.index() + 1); }
};

enum class AckStatus : std::uint8_t { kAccepted = 0, kRejected = 1, kInProgress = 2, kDone = 3 };
inline constexpr int kAckStatusCount = 4;
const char* toString(AckStatus status);

struct Ack {
  std::uint32_t command_id = 0;
  // The acknowledged command's kind byte as received (an unknown kind is answered too).
  CommandKind kind = CommandKind::kArm;
  AckStatus status = AckStatus::kAccepted;
  std::string reason;  // why rejected (or progress text); <= 255 bytes on the wire
  static Ack accepted(std::string reason = {}) {
    return {0, CommandKind::kArm, AckStatus::kAccepted, std::move(reason)};
  }
  static Ack rejected(std::string reason) {
    return {0, CommandKind::kArm, AckStatus::kRejected, std::move(reason)};
  }
  static Ack inProgress(std::string reason = {}) {
    return {0, CommandKind::kArm, AckStatus::kInProgress, std::move(reason)};
  }
  static Ack done(std::string reason = {}) {
    return {0, CommandKind::kArm, AckStatus::kDone, std::move(reason)};
  }
};

using Message = std::variant<Heartbeat, StateMessage, Event, Fragment, Command, Ack, Notice,
                             LinkStats, AutopilotStatus>;
MessageType messageType(const Message& message);

// --- Field lists -------------------------------------------------------------------------
// One list per message type names every field once, with its wire encoding, unit and names;
// the codec, the telemetry JSON (pingpose-ctl), the CSV and MCAP exports and their JSON
// schemas all walk it, so a field added here appears in all of them (tests/protocol/
// test_fields.cpp checks that each output enumerates exactly the listed fields).
//
// visitFields(v, msg) calls, in wire order, one of these on v for each member (M is the
// message, const for writers; fn visits the inner fields with the same visitor):
//   v.time(field, std::uint64_t&)                 agent time, microseconds
//   v.enumeration(field, E&, int count)           an enum with toString(E), values 0..count-1
//   v.flag(field, bool&)
//   v.number(field, double&)
//   v.vector(field, std::array<double, N>&, Names<N> components)
//   v.matrix(field, std::array<std::array<double, C>, R>&, Names<R> rows, Names<C> columns)
//   v.group(field, fn(v))                         members shown as one nested object
//   v.object(field, T& member)                    a struct member with its own visitFields
//   v.indexed(field, std::array<T, N>&, Names<N> names, Names<N> units, fn(v, T&))
//   v.optional(field, std::optional<T>&, fn(v, T&))  present when field.wire's flag bit is set
//   v.integer(field, T&)                          an unsigned integer, sizeof(T) bytes on the wire
//   v.text(field, std::string&)                   UTF-8: the rest of the payload (Wire::kText)
//                                                 or a counted string (Wire::kShortText)
//   v.padding(bytes)                              zero bytes on the wire, nothing elsewhere
//   v.count(field, std::vector<T>&)               the u8 element count of a later counters
//                                                 field, at its wire position; nothing elsewhere
//   v.counters(field, std::vector<std::uint32_t>&, std::size_t n, name(i))
//                                                 u32 each on the wire; the other outputs show
//                                                 n counters key_name(i), a missing one as 0

// How a field is carried in a datagram (PROTOCOL.md, "State").
struct Wire {
  enum Kind : std::uint8_t {
    kNone,       // not on the wire by itself (groups, objects)
    kU48,        // unsigned, low 48 bits
    kFlagBits,   // `bits` bits at `bit` of the message's flags byte, which sits where the
                 // first flag field is visited
    kUnitU8,     // [0, 1] as round(v * 255), clamped; non-finite -> 0
    kFixedI16,   // round(v * scale) saturated to +-32767; NaN -> -32768
    kFixedU16,   // round(v * scale) saturated to [0, 65535]; NaN and negatives -> 0
    kHalf,       // IEEE 754 binary16
    kU8,         // an enumeration as one byte, valid values first..count-1
    kText,       // the rest of the payload, at most `limit` bytes (0: up to the datagram's
                 // end); the encoder cuts at a UTF-8 boundary, the decoder refuses longer text
    kShortText,  // a u8 byte count n, then n bytes of UTF-8, n <= `limit` (<= 255): for a
                 // message with several strings; cut and refused as kText
  };
  Kind kind = kNone;
  double scale = 1;
  std::uint8_t bit = 0, bits = 1;
  std::uint8_t first = 0;   // kU8: the lowest valid value
  std::uint16_t limit = 0;  // kText: the longest text, bytes
};
inline constexpr Wire kWireMillimetres{Wire::kFixedI16, 1000.0};  // m (or m/s) -> 1 mm
inline constexpr Wire kWireAngle{Wire::kFixedI16, 10000.0};       // rad -> 1e-4 rad
inline constexpr Wire kWirePixels{Wire::kFixedU16, 16.0};         // px -> 1/16 px
inline constexpr Wire kWireMicroseconds{Wire::kFixedU16, 1.0};    // us, saturating
inline constexpr Wire kWireHalf{Wire::kHalf};
inline constexpr Wire kWireShortText{.kind = Wire::kShortText, .limit = 255};
constexpr Wire wireFlag(std::uint8_t bit, std::uint8_t bits = 1) {
  return {Wire::kFlagBits, 1.0, bit, bits};
}

// A field's names in each output and its unit.
struct Field {
  const char* key;        // pingpose-ctl's JSON key (PROTOCOL.md 8.3)
  const char* unit = "";  // SI unit as written in names: m, rad, m_s, rad_s, n, px, us. Of a
                          // group or indexed field: the unit of its members' CSV columns.
  Wire wire{};
  const char* doc = nullptr;  // description in the MCAP JSON schema (of each element, indexed)
  // The MCAP JSON key. Default: of a time, enumeration, flag, number or vector, key_unit (key
  // if there is no unit); of the others, key (their members carry the units).
  const char* export_key = nullptr;
  // The CSV column after the enclosing groups' prefixes: default key, then _unit if any unit.
  // Of a vector or matrix: the stem before each component; of a group, indexed or optional
  // field: the prefix of its members' columns (default key_).
  const char* csv = nullptr;
  bool csv_root = false;  // the CSV column ignores the enclosing prefixes
  // Of an integer: when non-zero, the exports write value * export_scale as a number (a
  // wire count of milliseconds exported in seconds).
  double export_scale = 0;
};

template <std::size_t N>
using Names = std::array<const char*, N>;
inline constexpr Names<3> kXyzNames{"x", "y", "z"};
inline constexpr Names<3> kRpyNames{"roll", "pitch", "yaw"};
inline constexpr Names<4> kMarkerNames{"L", "M", "R", "S"};  // markers_px rows
inline constexpr Names<2> kPixelNames{"u", "v"};
inline constexpr Names<kAxisCount> kAxisNames{"roll", "pitch", "yaw", "thrust"};  // toString(Axis)
// The output units of the four loops: roll and pitch angles, yaw rate, thrust.
inline constexpr Names<kAxisCount> kAxisOutputUnits{"rad", "rad", "rad_s", "n"};

// The structural kinds for visitors that see a field list as a flat run of leaves (the codec;
// tests): a vector's or matrix's components go to Derived::number in order, a group's and an
// object's members and an indexed field's elements are visited with the same visitor. Derived
// supplies the leaf kinds and optional(). Const and mutable messages alike.
template <class Derived>
struct LeafWalk {
  template <class A, class Components>
  void vector(const Field& f, A& a, const Components&) {
    for (auto& x : a) self().number(f, x);
  }
  template <class M, class Rows, class Columns>
  void matrix(const Field& f, M& m, const Rows&, const Columns&) {
    for (auto& row : m)
      for (auto& x : row) self().number(f, x);
  }
  template <class Fn>
  void group(const Field&, Fn&& fn) {
    fn(self());
  }
  template <class T>
  void object(const Field&, T& member) {
    visitFields(self(), member);
  }
  template <class A, class Indices, class Units, class Fn>
  void indexed(const Field&, A& a, const Indices&, const Units&, Fn&& fn) {
    for (auto& e : a) fn(self(), e);
  }

 private:
  Derived& self() { return static_cast<Derived&>(*this); }
};

template <class V, class M>
void visitFields(V& v, M& t) requires std::is_same_v<std::remove_const_t<M>, PidTerms> {
  v.number({.key = "p", .wire = kWireHalf}, t.p);
  v.number({.key = "i", .wire = kWireHalf}, t.i);
  v.number({.key = "d", .wire = kWireHalf}, t.d);
  v.number({.key = "output", .wire = kWireHalf, .csv = "out"}, t.output);
}

template <class V, class M>
void visitFields(V& v, M& c) requires std::is_same_v<std::remove_const_t<M>, VehicleCommandTerms> {
  v.number({.key = "roll", .unit = "rad", .wire = kWireHalf}, c.roll_rad);
  v.number({.key = "pitch", .unit = "rad", .wire = kWireHalf}, c.pitch_rad);
  v.number({.key = "yaw_rate", .unit = "rad_s", .wire = kWireHalf}, c.yaw_rate_rad_s);
  v.number({.key = "thrust", .unit = "n", .wire = kWireHalf}, c.thrust_n);
  v.flag({.key = "motors_on", .wire = wireFlag(7), .csv_root = true}, c.motors_on);
}

template <class V, class M>
void visitFields(V& v, M& t) requires std::is_same_v<std::remove_const_t<M>, StageTiming> {
  v.number({.key = "detect", .wire = kWireMicroseconds}, t.detect_us);
  v.number({.key = "pose", .wire = kWireMicroseconds}, t.pose_us);
  v.number({.key = "control", .wire = kWireMicroseconds}, t.control_us);
  v.number({.key = "total", .wire = kWireMicroseconds}, t.total_us);
}

inline constexpr Field kPositionField{
    .key = "position", .unit = "m", .wire = kWireMillimetres, .doc = "world frame W, m", .csv = ""};
inline constexpr Field kRpyField{
    .key = "rpy", .unit = "rad", .wire = kWireAngle, .doc = "ZYX, body FLU, rad", .csv = ""};

template <class V, class M>
void visitFields(V& v, M& t) requires std::is_same_v<std::remove_const_t<M>, StateMessage::Truth> {
  v.vector(kPositionField, t.position_m, kXyzNames);
  v.vector(kRpyField, t.rpy_rad, kRpyNames);
}

// The flags byte (PROTOCOL.md, "State"): bits 0-3 flight state, 4 pose valid, 5 markers
// valid, 6 truth present, 7 motors on.
template <class V, class M>
void visitFields(V& v, M& s) requires std::is_same_v<std::remove_const_t<M>, StateMessage> {
  v.time({.key = "time_us", .wire = {Wire::kU48}, .export_key = "agent_time_s", .csv = "agent_t_s"},
         s.time_us);
  v.enumeration(
      {.key = "state", .wire = wireFlag(0, 4), .export_key = "flight_state", .csv = "flight_state"},
      s.flight_state, kFlightStateCount);
  v.flag({.key = "pose_valid", .wire = wireFlag(4)}, s.pose_valid);
  v.flag({.key = "markers_valid", .wire = wireFlag(5)}, s.markers_valid);
  v.number({.key = "confidence", .wire = {Wire::kUnitU8}}, s.confidence);
  v.vector(kPositionField, s.position_m, kXyzNames);
  v.vector(kRpyField, s.rpy_rad, kRpyNames);
  v.vector({.key = "velocity",
            .unit = "m_s",
            .wire = kWireMillimetres,
            .doc = "world frame W, m/s",
            .csv = "v"},
           s.velocity_m_s, kXyzNames);
  v.matrix({.key = "markers_px",
            .unit = "px",
            .wire = kWirePixels,
            .doc = "image pixels, u right and v down",
            .csv = "marker_"},
           s.markers_px, kMarkerNames, kPixelNames);
  v.group({.key = "setpoint"}, [&](auto& g) {
    g.vector(kPositionField, s.setpoint_position_m, kXyzNames);
    g.number({.key = "yaw", .unit = "rad", .wire = kWireAngle}, s.setpoint_yaw_rad);
  });
  v.indexed({.key = "pid", .doc = "output units of the loop"}, s.pid, kAxisNames, kAxisOutputUnits,
            [](auto& g, auto& terms) { visitFields(g, terms); });
  v.object({.key = "command", .csv = "cmd_"}, s.command);
  v.object({.key = "timing_us", .unit = "us", .csv = ""}, s.timing);
  v.optional({.key = "truth", .wire = wireFlag(6)}, s.truth,
             [](auto& g, auto& truth) { visitFields(g, truth); });
}

inline constexpr Field kAgentTimeField{
    .key = "time_us", .wire = {.kind = Wire::kU48}, .export_key = "agent_t_s", .csv = "agent_t_s"};

// PROTOCOL.md, "Heartbeat": role, flight state, flags (bit 0 simulating), a reserved byte,
// uptime, session, configuration version. Version 1 stops after uptime_ms.
template <class V, class M>
void visitFields(V& v, M& h) requires std::is_same_v<std::remove_const_t<M>, Heartbeat> {
  v.enumeration({.key = "role", .wire = {.kind = Wire::kU8, .first = 1}}, h.role, 3);
  v.enumeration({.key = "flight_state", .wire = {.kind = Wire::kU8}}, h.flight_state,
                kFlightStateCount);
  v.flag({.key = "simulating", .wire = wireFlag(0)}, h.simulating);
  v.padding(1);
  v.integer({.key = "uptime_ms",
             .unit = "s",
             .export_key = "uptime_s",
             .csv = "uptime",
             .export_scale = 1e-3},
            h.uptime_ms);
  v.integer({.key = "session_id"}, h.session_id);
  v.integer({.key = "config_version"}, h.config_version);
}

template <class V, class M>
void visitFields(V& v, M& e) requires std::is_same_v<std::remove_const_t<M>, Event> {
  v.time(kAgentTimeField, e.time_us);
  v.enumeration({.key = "severity", .wire = {.kind = Wire::kU8}}, e.severity, kSeverityCount);
  v.text({.key = "text", .wire = {.kind = Wire::kText}}, e.text);
}

template <class V, class M>
void visitFields(V& v, M& a) requires std::is_same_v<std::remove_const_t<M>, Ack> {
  v.integer({.key = "command_id"}, a.command_id);
  // Any kind byte: a command of an unknown kind is answered too. pingpose-ctl calls it
  // "command", the exports "kind".
  v.enumeration(
      {.key = "command", .wire = {.kind = Wire::kU8}, .export_key = "kind", .csv = "kind"}, a.kind,
      256);
  v.enumeration({.key = "status", .wire = {.kind = Wire::kU8}}, a.status, kAckStatusCount);
  v.text({.key = "reason", .wire = {.kind = Wire::kText, .limit = 255}}, a.reason);
}

// PROTOCOL.md, "Autopilot status": the flags byte (bit 0 connected, bit 1 armed) after the
// time, the MAVLink enumerations, the mode number, the battery, then four counted strings.
template <class V, class M>
void visitFields(V& v, M& a) requires std::is_same_v<std::remove_const_t<M>, AutopilotStatus> {
  v.time(kAgentTimeField, a.time_us);
  v.flag({.key = "connected", .wire = wireFlag(0)}, a.connected);
  v.flag({.key = "armed", .wire = wireFlag(1)}, a.armed);
  v.enumeration({.key = "system_status", .wire = {.kind = Wire::kU8}}, a.system_status,
                kAutopilotSystemStatusCount);
  v.enumeration({.key = "landed_state", .wire = {.kind = Wire::kU8}}, a.landed_state,
                kLandedStateCount);
  v.integer({.key = "custom_mode"}, a.custom_mode);
  v.number({.key = "battery_voltage", .unit = "v", .wire = {Wire::kFixedI16, 100.0}},
           a.battery_voltage_v);
  v.number({.key = "battery_remaining_pct", .wire = {Wire::kFixedI16, 1.0}},
           a.battery_remaining_pct);
  v.text({.key = "autopilot", .wire = kWireShortText}, a.autopilot);
  v.text({.key = "mode", .wire = kWireShortText}, a.mode);
  v.text({.key = "phase", .wire = kWireShortText}, a.phase);
  v.text({.key = "link", .wire = kWireShortText}, a.link);
}

// LinkStats' list is in codec.hpp, beside the DropReason names of its counters.

}  // namespace pingpose::protocol
