#pragma once
// The MAVLink messages a companion computer exchanges with a PX4 / ArduPilot autopilot, one
// struct each, members named and declared in the order of MAVLink's common.xml / minimal.xml
// (so designated initialisers follow the spec's tables), in MAVLink's units (no conversions).
// Each struct's visitFields is its field list in wire order (wire.hpp): it drives the codec,
// and a static_assert checks that it reproduces the spec's CRC_EXTRA and payload lengths,
// which fixes the base fields' names, types and order.
#include <array>
#include <cstdint>
#include <type_traits>

#include "pingpose/mavlink/enums.hpp"
#include "pingpose/mavlink/wire.hpp"

namespace pingpose::mavlink {

// Each field is visited under its member's own name, so the wire name cannot differ from it.
#define PINGPOSE_MAVLINK_BASE(member) v.base(#member, m.member)
#define PINGPOSE_MAVLINK_EXT(member) v.extension(#member, m.member)

struct Heartbeat {
  static constexpr std::uint32_t kId = 0;
  static constexpr std::uint8_t kCrcExtra = 50;
  static constexpr const char* kName = "HEARTBEAT";
  std::uint8_t type = 0;       // MAV_TYPE
  std::uint8_t autopilot = 0;  // MAV_AUTOPILOT
  std::uint8_t base_mode = 0;  // MAV_MODE_FLAG bits
  std::uint32_t custom_mode = 0;
  std::uint8_t system_status = 0;  // MAV_STATE
  std::uint8_t mavlink_version = 3;

  template <class V, class M>
  static constexpr void visitFields(V& v, M& m) {
    PINGPOSE_MAVLINK_BASE(custom_mode);
    PINGPOSE_MAVLINK_BASE(type);
    PINGPOSE_MAVLINK_BASE(autopilot);
    PINGPOSE_MAVLINK_BASE(base_mode);
    PINGPOSE_MAVLINK_BASE(system_status);
    PINGPOSE_MAVLINK_BASE(mavlink_version);
  }
  bool operator==(const Heartbeat&) const = default;
};
static_assert(layoutMatches<Heartbeat>(9, 9));

struct SysStatus {
  static constexpr std::uint32_t kId = 1;
  static constexpr std::uint8_t kCrcExtra = 124;
  static constexpr const char* kName = "SYS_STATUS";
  std::uint32_t onboard_control_sensors_present = 0;
  std::uint32_t onboard_control_sensors_enabled = 0;
  std::uint32_t onboard_control_sensors_health = 0;
  std::uint16_t load = 0;             // d%
  std::uint16_t voltage_battery = 0;  // mV
  std::int16_t current_battery = 0;   // cA
  std::int8_t battery_remaining = 0;  // %
  std::uint16_t drop_rate_comm = 0;   // c%
  std::uint16_t errors_comm = 0;
  std::uint16_t errors_count1 = 0;
  std::uint16_t errors_count2 = 0;
  std::uint16_t errors_count3 = 0;
  std::uint16_t errors_count4 = 0;
  std::uint32_t onboard_control_sensors_present_extended = 0;
  std::uint32_t onboard_control_sensors_enabled_extended = 0;
  std::uint32_t onboard_control_sensors_health_extended = 0;

  template <class V, class M>
  static constexpr void visitFields(V& v, M& m) {
    PINGPOSE_MAVLINK_BASE(onboard_control_sensors_present);
    PINGPOSE_MAVLINK_BASE(onboard_control_sensors_enabled);
    PINGPOSE_MAVLINK_BASE(onboard_control_sensors_health);
    PINGPOSE_MAVLINK_BASE(load);
    PINGPOSE_MAVLINK_BASE(voltage_battery);
    PINGPOSE_MAVLINK_BASE(current_battery);
    PINGPOSE_MAVLINK_BASE(drop_rate_comm);
    PINGPOSE_MAVLINK_BASE(errors_comm);
    PINGPOSE_MAVLINK_BASE(errors_count1);
    PINGPOSE_MAVLINK_BASE(errors_count2);
    PINGPOSE_MAVLINK_BASE(errors_count3);
    PINGPOSE_MAVLINK_BASE(errors_count4);
    PINGPOSE_MAVLINK_BASE(battery_remaining);
    PINGPOSE_MAVLINK_EXT(onboard_control_sensors_present_extended);
    PINGPOSE_MAVLINK_EXT(onboard_control_sensors_enabled_extended);
    PINGPOSE_MAVLINK_EXT(onboard_control_sensors_health_extended);
  }
  bool operator==(const SysStatus&) const = default;
};
static_assert(layoutMatches<SysStatus>(31, 43));

struct SystemTime {
  static constexpr std::uint32_t kId = 2;
  static constexpr std::uint8_t kCrcExtra = 137;
  static constexpr const char* kName = "SYSTEM_TIME";
  std::uint64_t time_unix_usec = 0;  // us
  std::uint32_t time_boot_ms = 0;    // ms

  template <class V, class M>
  static constexpr void visitFields(V& v, M& m) {
    PINGPOSE_MAVLINK_BASE(time_unix_usec);
    PINGPOSE_MAVLINK_BASE(time_boot_ms);
  }
  bool operator==(const SystemTime&) const = default;
};
static_assert(layoutMatches<SystemTime>(12, 12));

struct ScaledImu {
  static constexpr std::uint32_t kId = 26;
  static constexpr std::uint8_t kCrcExtra = 170;
  static constexpr const char* kName = "SCALED_IMU";
  std::uint32_t time_boot_ms = 0;  // ms
  std::int16_t xacc = 0;           // mG
  std::int16_t yacc = 0;
  std::int16_t zacc = 0;
  std::int16_t xgyro = 0;  // mrad/s
  std::int16_t ygyro = 0;
  std::int16_t zgyro = 0;
  std::int16_t xmag = 0;  // mgauss
  std::int16_t ymag = 0;
  std::int16_t zmag = 0;
  std::int16_t temperature = 0;  // cdegC

  template <class V, class M>
  static constexpr void visitFields(V& v, M& m) {
    PINGPOSE_MAVLINK_BASE(time_boot_ms);
    PINGPOSE_MAVLINK_BASE(xacc);
    PINGPOSE_MAVLINK_BASE(yacc);
    PINGPOSE_MAVLINK_BASE(zacc);
    PINGPOSE_MAVLINK_BASE(xgyro);
    PINGPOSE_MAVLINK_BASE(ygyro);
    PINGPOSE_MAVLINK_BASE(zgyro);
    PINGPOSE_MAVLINK_BASE(xmag);
    PINGPOSE_MAVLINK_BASE(ymag);
    PINGPOSE_MAVLINK_BASE(zmag);
    PINGPOSE_MAVLINK_EXT(temperature);
  }
  bool operator==(const ScaledImu&) const = default;
};
static_assert(layoutMatches<ScaledImu>(22, 24));

struct Attitude {
  static constexpr std::uint32_t kId = 30;
  static constexpr std::uint8_t kCrcExtra = 39;
  static constexpr const char* kName = "ATTITUDE";
  std::uint32_t time_boot_ms = 0;  // ms
  float roll = 0;                  // rad
  float pitch = 0;
  float yaw = 0;
  float rollspeed = 0;  // rad/s
  float pitchspeed = 0;
  float yawspeed = 0;

  template <class V, class M>
  static constexpr void visitFields(V& v, M& m) {
    PINGPOSE_MAVLINK_BASE(time_boot_ms);
    PINGPOSE_MAVLINK_BASE(roll);
    PINGPOSE_MAVLINK_BASE(pitch);
    PINGPOSE_MAVLINK_BASE(yaw);
    PINGPOSE_MAVLINK_BASE(rollspeed);
    PINGPOSE_MAVLINK_BASE(pitchspeed);
    PINGPOSE_MAVLINK_BASE(yawspeed);
  }
  bool operator==(const Attitude&) const = default;
};
static_assert(layoutMatches<Attitude>(28, 28));

struct AttitudeQuaternion {
  static constexpr std::uint32_t kId = 31;
  static constexpr std::uint8_t kCrcExtra = 246;
  static constexpr const char* kName = "ATTITUDE_QUATERNION";
  std::uint32_t time_boot_ms = 0;  // ms
  float q1 = 0;                    // w
  float q2 = 0;                    // x
  float q3 = 0;                    // y
  float q4 = 0;                    // z
  float rollspeed = 0;             // rad/s
  float pitchspeed = 0;
  float yawspeed = 0;
  std::array<float, 4> repr_offset_q{};

  template <class V, class M>
  static constexpr void visitFields(V& v, M& m) {
    PINGPOSE_MAVLINK_BASE(time_boot_ms);
    PINGPOSE_MAVLINK_BASE(q1);
    PINGPOSE_MAVLINK_BASE(q2);
    PINGPOSE_MAVLINK_BASE(q3);
    PINGPOSE_MAVLINK_BASE(q4);
    PINGPOSE_MAVLINK_BASE(rollspeed);
    PINGPOSE_MAVLINK_BASE(pitchspeed);
    PINGPOSE_MAVLINK_BASE(yawspeed);
    PINGPOSE_MAVLINK_EXT(repr_offset_q);
  }
  bool operator==(const AttitudeQuaternion&) const = default;
};
static_assert(layoutMatches<AttitudeQuaternion>(32, 48));

struct LocalPositionNed {
  static constexpr std::uint32_t kId = 32;
  static constexpr std::uint8_t kCrcExtra = 185;
  static constexpr const char* kName = "LOCAL_POSITION_NED";
  std::uint32_t time_boot_ms = 0;  // ms
  float x = 0;                     // m
  float y = 0;
  float z = 0;
  float vx = 0;  // m/s
  float vy = 0;
  float vz = 0;

  template <class V, class M>
  static constexpr void visitFields(V& v, M& m) {
    PINGPOSE_MAVLINK_BASE(time_boot_ms);
    PINGPOSE_MAVLINK_BASE(x);
    PINGPOSE_MAVLINK_BASE(y);
    PINGPOSE_MAVLINK_BASE(z);
    PINGPOSE_MAVLINK_BASE(vx);
    PINGPOSE_MAVLINK_BASE(vy);
    PINGPOSE_MAVLINK_BASE(vz);
  }
  bool operator==(const LocalPositionNed&) const = default;
};
static_assert(layoutMatches<LocalPositionNed>(28, 28));

struct CommandLong {
  static constexpr std::uint32_t kId = 76;
  static constexpr std::uint8_t kCrcExtra = 152;
  static constexpr const char* kName = "COMMAND_LONG";
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint16_t command = 0;  // MAV_CMD
  std::uint8_t confirmation = 0;
  float param1 = 0;
  float param2 = 0;
  float param3 = 0;
  float param4 = 0;
  float param5 = 0;
  float param6 = 0;
  float param7 = 0;

  template <class V, class M>
  static constexpr void visitFields(V& v, M& m) {
    PINGPOSE_MAVLINK_BASE(param1);
    PINGPOSE_MAVLINK_BASE(param2);
    PINGPOSE_MAVLINK_BASE(param3);
    PINGPOSE_MAVLINK_BASE(param4);
    PINGPOSE_MAVLINK_BASE(param5);
    PINGPOSE_MAVLINK_BASE(param6);
    PINGPOSE_MAVLINK_BASE(param7);
    PINGPOSE_MAVLINK_BASE(command);
    PINGPOSE_MAVLINK_BASE(target_system);
    PINGPOSE_MAVLINK_BASE(target_component);
    PINGPOSE_MAVLINK_BASE(confirmation);
  }
  bool operator==(const CommandLong&) const = default;
};
static_assert(layoutMatches<CommandLong>(33, 33));

struct CommandAck {
  static constexpr std::uint32_t kId = 77;
  static constexpr std::uint8_t kCrcExtra = 143;
  static constexpr const char* kName = "COMMAND_ACK";
  std::uint16_t command = 0;  // MAV_CMD
  std::uint8_t result = 0;    // MAV_RESULT
  std::uint8_t progress = 0;  // %, 255 unknown
  std::int32_t result_param2 = 0;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;

  template <class V, class M>
  static constexpr void visitFields(V& v, M& m) {
    PINGPOSE_MAVLINK_BASE(command);
    PINGPOSE_MAVLINK_BASE(result);
    PINGPOSE_MAVLINK_EXT(progress);
    PINGPOSE_MAVLINK_EXT(result_param2);
    PINGPOSE_MAVLINK_EXT(target_system);
    PINGPOSE_MAVLINK_EXT(target_component);
  }
  bool operator==(const CommandAck&) const = default;
};
static_assert(layoutMatches<CommandAck>(3, 10));

struct SetAttitudeTarget {
  static constexpr std::uint32_t kId = 82;
  static constexpr std::uint8_t kCrcExtra = 49;
  static constexpr const char* kName = "SET_ATTITUDE_TARGET";
  std::uint32_t time_boot_ms = 0;  // ms
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint8_t type_mask = 0;  // ATTITUDE_TARGET_TYPEMASK bits
  std::array<float, 4> q{};    // w, x, y, z; FRD body to NED
  float body_roll_rate = 0;    // rad/s
  float body_pitch_rate = 0;
  float body_yaw_rate = 0;
  float thrust = 0;  // normalised, 0..1 (-1..1 for vehicles that reverse)
  std::array<float, 3> thrust_body{};

  template <class V, class M>
  static constexpr void visitFields(V& v, M& m) {
    PINGPOSE_MAVLINK_BASE(time_boot_ms);
    PINGPOSE_MAVLINK_BASE(q);
    PINGPOSE_MAVLINK_BASE(body_roll_rate);
    PINGPOSE_MAVLINK_BASE(body_pitch_rate);
    PINGPOSE_MAVLINK_BASE(body_yaw_rate);
    PINGPOSE_MAVLINK_BASE(thrust);
    PINGPOSE_MAVLINK_BASE(target_system);
    PINGPOSE_MAVLINK_BASE(target_component);
    PINGPOSE_MAVLINK_BASE(type_mask);
    PINGPOSE_MAVLINK_EXT(thrust_body);
  }
  bool operator==(const SetAttitudeTarget&) const = default;
};
static_assert(layoutMatches<SetAttitudeTarget>(39, 51));

struct AttitudeTarget {
  static constexpr std::uint32_t kId = 83;
  static constexpr std::uint8_t kCrcExtra = 22;
  static constexpr const char* kName = "ATTITUDE_TARGET";
  std::uint32_t time_boot_ms = 0;  // ms
  std::uint8_t type_mask = 0;      // ATTITUDE_TARGET_TYPEMASK bits
  std::array<float, 4> q{};        // w, x, y, z
  float body_roll_rate = 0;        // rad/s
  float body_pitch_rate = 0;
  float body_yaw_rate = 0;
  float thrust = 0;

  template <class V, class M>
  static constexpr void visitFields(V& v, M& m) {
    PINGPOSE_MAVLINK_BASE(time_boot_ms);
    PINGPOSE_MAVLINK_BASE(q);
    PINGPOSE_MAVLINK_BASE(body_roll_rate);
    PINGPOSE_MAVLINK_BASE(body_pitch_rate);
    PINGPOSE_MAVLINK_BASE(body_yaw_rate);
    PINGPOSE_MAVLINK_BASE(thrust);
    PINGPOSE_MAVLINK_BASE(type_mask);
  }
  bool operator==(const AttitudeTarget&) const = default;
};
static_assert(layoutMatches<AttitudeTarget>(37, 37));

struct SetPositionTargetLocalNed {
  static constexpr std::uint32_t kId = 84;
  static constexpr std::uint8_t kCrcExtra = 143;
  static constexpr const char* kName = "SET_POSITION_TARGET_LOCAL_NED";
  std::uint32_t time_boot_ms = 0;  // ms
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint8_t coordinate_frame = 0;  // MAV_FRAME
  std::uint16_t type_mask = 0;        // POSITION_TARGET_TYPEMASK bits
  float x = 0;                        // m
  float y = 0;
  float z = 0;
  float vx = 0;  // m/s
  float vy = 0;
  float vz = 0;
  float afx = 0;  // m/s/s (N when POSITION_TARGET_TYPEMASK_FORCE_SET)
  float afy = 0;
  float afz = 0;
  float yaw = 0;       // rad
  float yaw_rate = 0;  // rad/s

  template <class V, class M>
  static constexpr void visitFields(V& v, M& m) {
    PINGPOSE_MAVLINK_BASE(time_boot_ms);
    PINGPOSE_MAVLINK_BASE(x);
    PINGPOSE_MAVLINK_BASE(y);
    PINGPOSE_MAVLINK_BASE(z);
    PINGPOSE_MAVLINK_BASE(vx);
    PINGPOSE_MAVLINK_BASE(vy);
    PINGPOSE_MAVLINK_BASE(vz);
    PINGPOSE_MAVLINK_BASE(afx);
    PINGPOSE_MAVLINK_BASE(afy);
    PINGPOSE_MAVLINK_BASE(afz);
    PINGPOSE_MAVLINK_BASE(yaw);
    PINGPOSE_MAVLINK_BASE(yaw_rate);
    PINGPOSE_MAVLINK_BASE(type_mask);
    PINGPOSE_MAVLINK_BASE(target_system);
    PINGPOSE_MAVLINK_BASE(target_component);
    PINGPOSE_MAVLINK_BASE(coordinate_frame);
  }
  bool operator==(const SetPositionTargetLocalNed&) const = default;
};
static_assert(layoutMatches<SetPositionTargetLocalNed>(53, 53));

struct PositionTargetLocalNed {
  static constexpr std::uint32_t kId = 85;
  static constexpr std::uint8_t kCrcExtra = 140;
  static constexpr const char* kName = "POSITION_TARGET_LOCAL_NED";
  std::uint32_t time_boot_ms = 0;     // ms
  std::uint8_t coordinate_frame = 0;  // MAV_FRAME
  std::uint16_t type_mask = 0;        // POSITION_TARGET_TYPEMASK bits
  float x = 0;                        // m
  float y = 0;
  float z = 0;
  float vx = 0;  // m/s
  float vy = 0;
  float vz = 0;
  float afx = 0;  // m/s/s
  float afy = 0;
  float afz = 0;
  float yaw = 0;       // rad
  float yaw_rate = 0;  // rad/s

  template <class V, class M>
  static constexpr void visitFields(V& v, M& m) {
    PINGPOSE_MAVLINK_BASE(time_boot_ms);
    PINGPOSE_MAVLINK_BASE(x);
    PINGPOSE_MAVLINK_BASE(y);
    PINGPOSE_MAVLINK_BASE(z);
    PINGPOSE_MAVLINK_BASE(vx);
    PINGPOSE_MAVLINK_BASE(vy);
    PINGPOSE_MAVLINK_BASE(vz);
    PINGPOSE_MAVLINK_BASE(afx);
    PINGPOSE_MAVLINK_BASE(afy);
    PINGPOSE_MAVLINK_BASE(afz);
    PINGPOSE_MAVLINK_BASE(yaw);
    PINGPOSE_MAVLINK_BASE(yaw_rate);
    PINGPOSE_MAVLINK_BASE(type_mask);
    PINGPOSE_MAVLINK_BASE(coordinate_frame);
  }
  bool operator==(const PositionTargetLocalNed&) const = default;
};
static_assert(layoutMatches<PositionTargetLocalNed>(51, 51));

struct VisionPositionEstimate {
  static constexpr std::uint32_t kId = 102;
  static constexpr std::uint8_t kCrcExtra = 158;
  static constexpr const char* kName = "VISION_POSITION_ESTIMATE";
  std::uint64_t usec = 0;  // us, UNIX or since boot
  float x = 0;             // m, local frame
  float y = 0;
  float z = 0;
  float roll = 0;  // rad
  float pitch = 0;
  float yaw = 0;
  // Row-major upper-right triangle of the 6x6 (x, y, z, roll, pitch, yaw) covariance; NaN
  // in the first element: unknown.
  std::array<float, 21> covariance{};
  std::uint8_t reset_counter = 0;

  template <class V, class M>
  static constexpr void visitFields(V& v, M& m) {
    PINGPOSE_MAVLINK_BASE(usec);
    PINGPOSE_MAVLINK_BASE(x);
    PINGPOSE_MAVLINK_BASE(y);
    PINGPOSE_MAVLINK_BASE(z);
    PINGPOSE_MAVLINK_BASE(roll);
    PINGPOSE_MAVLINK_BASE(pitch);
    PINGPOSE_MAVLINK_BASE(yaw);
    PINGPOSE_MAVLINK_EXT(covariance);
    PINGPOSE_MAVLINK_EXT(reset_counter);
  }
  bool operator==(const VisionPositionEstimate&) const = default;
};
static_assert(layoutMatches<VisionPositionEstimate>(32, 117));

struct HighresImu {
  static constexpr std::uint32_t kId = 105;
  static constexpr std::uint8_t kCrcExtra = 93;
  static constexpr const char* kName = "HIGHRES_IMU";
  std::uint64_t time_usec = 0;  // us
  float xacc = 0;               // m/s/s
  float yacc = 0;
  float zacc = 0;
  float xgyro = 0;  // rad/s
  float ygyro = 0;
  float zgyro = 0;
  float xmag = 0;  // gauss
  float ymag = 0;
  float zmag = 0;
  float abs_pressure = 0;   // hPa
  float diff_pressure = 0;  // hPa
  float pressure_alt = 0;
  float temperature = 0;             // degC
  std::uint16_t fields_updated = 0;  // HIGHRES_IMU_UPDATED_FLAGS bits
  std::uint8_t id = 0;

  template <class V, class M>
  static constexpr void visitFields(V& v, M& m) {
    PINGPOSE_MAVLINK_BASE(time_usec);
    PINGPOSE_MAVLINK_BASE(xacc);
    PINGPOSE_MAVLINK_BASE(yacc);
    PINGPOSE_MAVLINK_BASE(zacc);
    PINGPOSE_MAVLINK_BASE(xgyro);
    PINGPOSE_MAVLINK_BASE(ygyro);
    PINGPOSE_MAVLINK_BASE(zgyro);
    PINGPOSE_MAVLINK_BASE(xmag);
    PINGPOSE_MAVLINK_BASE(ymag);
    PINGPOSE_MAVLINK_BASE(zmag);
    PINGPOSE_MAVLINK_BASE(abs_pressure);
    PINGPOSE_MAVLINK_BASE(diff_pressure);
    PINGPOSE_MAVLINK_BASE(pressure_alt);
    PINGPOSE_MAVLINK_BASE(temperature);
    PINGPOSE_MAVLINK_BASE(fields_updated);
    PINGPOSE_MAVLINK_EXT(id);
  }
  bool operator==(const HighresImu&) const = default;
};
static_assert(layoutMatches<HighresImu>(62, 63));

struct Timesync {
  static constexpr std::uint32_t kId = 111;
  static constexpr std::uint8_t kCrcExtra = 34;
  static constexpr const char* kName = "TIMESYNC";
  std::int64_t tc1 = 0;  // ns; 0 in a request
  std::int64_t ts1 = 0;  // ns
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;

  template <class V, class M>
  static constexpr void visitFields(V& v, M& m) {
    PINGPOSE_MAVLINK_BASE(tc1);
    PINGPOSE_MAVLINK_BASE(ts1);
    PINGPOSE_MAVLINK_EXT(target_system);
    PINGPOSE_MAVLINK_EXT(target_component);
  }
  bool operator==(const Timesync&) const = default;
};
static_assert(layoutMatches<Timesync>(16, 18));

struct ExtendedSysState {
  static constexpr std::uint32_t kId = 245;
  static constexpr std::uint8_t kCrcExtra = 130;
  static constexpr const char* kName = "EXTENDED_SYS_STATE";
  std::uint8_t vtol_state = 0;    // MAV_VTOL_STATE
  std::uint8_t landed_state = 0;  // MAV_LANDED_STATE

  template <class V, class M>
  static constexpr void visitFields(V& v, M& m) {
    PINGPOSE_MAVLINK_BASE(vtol_state);
    PINGPOSE_MAVLINK_BASE(landed_state);
  }
  bool operator==(const ExtendedSysState&) const = default;
};
static_assert(layoutMatches<ExtendedSysState>(2, 2));

struct Statustext {
  static constexpr std::uint32_t kId = 253;
  static constexpr std::uint8_t kCrcExtra = 83;
  static constexpr const char* kName = "STATUSTEXT";
  std::uint8_t severity = 0;  // MAV_SEVERITY
  // Not NUL-terminated when all 50 characters are used.
  std::array<char, 50> text{};
  std::uint16_t id = 0;  // non-zero: the chunks of one long message share it
  std::uint8_t chunk_seq = 0;

  template <class V, class M>
  static constexpr void visitFields(V& v, M& m) {
    PINGPOSE_MAVLINK_BASE(severity);
    PINGPOSE_MAVLINK_BASE(text);
    PINGPOSE_MAVLINK_EXT(id);
    PINGPOSE_MAVLINK_EXT(chunk_seq);
  }
  bool operator==(const Statustext&) const = default;
};
static_assert(layoutMatches<Statustext>(51, 54));

struct Odometry {
  static constexpr std::uint32_t kId = 331;
  static constexpr std::uint8_t kCrcExtra = 91;
  static constexpr const char* kName = "ODOMETRY";
  std::uint64_t time_usec = 0;      // us
  std::uint8_t frame_id = 0;        // MAV_FRAME
  std::uint8_t child_frame_id = 0;  // MAV_FRAME
  float x = 0;                      // m, in frame_id
  float y = 0;
  float z = 0;
  std::array<float, 4> q{};  // w, x, y, z
  float vx = 0;              // m/s, in child_frame_id
  float vy = 0;
  float vz = 0;
  float rollspeed = 0;  // rad/s
  float pitchspeed = 0;
  float yawspeed = 0;
  // Row-major upper-right triangles of the 6x6 covariances; NaN in the first element: unknown.
  std::array<float, 21> pose_covariance{};
  std::array<float, 21> velocity_covariance{};
  std::uint8_t reset_counter = 0;
  std::uint8_t estimator_type = 0;  // MAV_ESTIMATOR_TYPE
  std::int8_t quality = 0;          // %, -1 failed, 0 unknown

  template <class V, class M>
  static constexpr void visitFields(V& v, M& m) {
    PINGPOSE_MAVLINK_BASE(time_usec);
    PINGPOSE_MAVLINK_BASE(x);
    PINGPOSE_MAVLINK_BASE(y);
    PINGPOSE_MAVLINK_BASE(z);
    PINGPOSE_MAVLINK_BASE(q);
    PINGPOSE_MAVLINK_BASE(vx);
    PINGPOSE_MAVLINK_BASE(vy);
    PINGPOSE_MAVLINK_BASE(vz);
    PINGPOSE_MAVLINK_BASE(rollspeed);
    PINGPOSE_MAVLINK_BASE(pitchspeed);
    PINGPOSE_MAVLINK_BASE(yawspeed);
    PINGPOSE_MAVLINK_BASE(pose_covariance);
    PINGPOSE_MAVLINK_BASE(velocity_covariance);
    PINGPOSE_MAVLINK_BASE(frame_id);
    PINGPOSE_MAVLINK_BASE(child_frame_id);
    PINGPOSE_MAVLINK_EXT(reset_counter);
    PINGPOSE_MAVLINK_EXT(estimator_type);
    PINGPOSE_MAVLINK_EXT(quality);
  }
  bool operator==(const Odometry&) const = default;
};
static_assert(layoutMatches<Odometry>(230, 233));

#undef PINGPOSE_MAVLINK_BASE
#undef PINGPOSE_MAVLINK_EXT

// Every message above, in id order: fn(std::type_identity<Msg>{}) for each.
template <class Fn>
constexpr void forEachMessageType(Fn&& fn) {
  fn(std::type_identity<Heartbeat>{});
  fn(std::type_identity<SysStatus>{});
  fn(std::type_identity<SystemTime>{});
  fn(std::type_identity<ScaledImu>{});
  fn(std::type_identity<Attitude>{});
  fn(std::type_identity<AttitudeQuaternion>{});
  fn(std::type_identity<LocalPositionNed>{});
  fn(std::type_identity<CommandLong>{});
  fn(std::type_identity<CommandAck>{});
  fn(std::type_identity<SetAttitudeTarget>{});
  fn(std::type_identity<AttitudeTarget>{});
  fn(std::type_identity<SetPositionTargetLocalNed>{});
  fn(std::type_identity<PositionTargetLocalNed>{});
  fn(std::type_identity<VisionPositionEstimate>{});
  fn(std::type_identity<HighresImu>{});
  fn(std::type_identity<Timesync>{});
  fn(std::type_identity<ExtendedSysState>{});
  fn(std::type_identity<Statustext>{});
  fn(std::type_identity<Odometry>{});
}
inline constexpr std::size_t kMessageCount = [] {
  std::size_t n = 0;
  forEachMessageType([&](auto) { ++n; });
  return n;
}();

// What the parser needs to check a frame of a known message.
struct MessageInfo {
  std::uint32_t id = 0;
  std::uint8_t crc_extra = 0;
  std::uint8_t min_length = 0;  // base fields
  std::uint8_t length = 0;      // with extensions
  const char* name = "";
};

namespace detail {
consteval std::array<MessageInfo, kMessageCount> messageTable() {
  std::array<MessageInfo, kMessageCount> t{};
  std::size_t i = 0;
  forEachMessageType([&]<class Msg>(std::type_identity<Msg>) {
    constexpr MessageLayout l = kLayout<Msg>;
    t[i++] = {Msg::kId, Msg::kCrcExtra, static_cast<std::uint8_t>(l.min_length),
              static_cast<std::uint8_t>(l.length), Msg::kName};
  });
  return t;
}
}  // namespace detail

// Sorted by id (checked below), for a binary search.
inline constexpr std::array<MessageInfo, kMessageCount> kMessages = detail::messageTable();
static_assert([] {
  for (std::size_t i = 1; i < kMessages.size(); ++i)
    if (kMessages[i - 1].id >= kMessages[i].id) return false;
  return true;
}());

// The known message with this id, or nullptr.
constexpr const MessageInfo* findMessage(std::uint32_t id) {
  std::size_t lo = 0, hi = kMessages.size();
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (kMessages[mid].id < id) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  return lo < kMessages.size() && kMessages[lo].id == id ? &kMessages[lo] : nullptr;
}

}  // namespace pingpose::mavlink
