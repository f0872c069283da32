#pragma once
// vehicle.mavlink.*: the MAVLink 2 link to a PX4 or ArduPilot flight controller
// (docs/mavlink.md, docs/hardware.md).
#include <optional>
#include <string>

#include "pingpose/common/config_range.hpp"
#include "pingpose/common/host_port.hpp"

namespace pingpose::agent {

enum class AutopilotKind { kAuto, kPx4, kArduPilot };
enum class MavlinkControl {
  kAttitude,  // the agent's four PIDs; SET_ATTITUDE_TARGET (PX4 OFFBOARD, ArduPilot GUIDED_NOGPS)
  kPosition,  // pose into the autopilot's EKF, SET_POSITION_TARGET_LOCAL_NED
};
const char* toString(AutopilotKind kind);
const char* toString(MavlinkControl control);

// Where the flight controller is: a serial device, or UDP.
struct MavlinkUrl {
  enum class Kind { kSerial, kUdpListen, kUdp };
  Kind kind = Kind::kUdpListen;
  std::string device;  // serial
  int baud = 921600;   // serial
  HostPort address;    // udp-listen: where to listen; udp: the autopilot's address
};
// "serial:/dev/ttyACM0:921600", "udp-listen:0.0.0.0:14540", "udp:HOST:PORT"; an error text
// naming what is wrong otherwise.
std::optional<MavlinkUrl> parseMavlinkUrl(const std::string& url, std::string* error);

struct MavlinkOptions {
  std::string url = "udp-listen:0.0.0.0:14540";
  int system_id = 1;       // the companion computer shares the autopilot's system id
  int component_id = 191;  // MAV_COMP_ID_ONBOARD_COMPUTER
  int target_system = 0;   // 0: the system of the first autopilot heartbeat
  int target_component = 1;
  AutopilotKind autopilot = AutopilotKind::kAuto;  // must match the heartbeat's when set
  MavlinkControl control = MavlinkControl::kAttitude;
  std::string signing_key;  // 64 hex characters (MAVLink 2 signing); empty: unsigned
  int signing_link_id = 0;
  // Normalised thrust (0..1) that holds the vehicle's weight (PX4 MPC_THR_HOVER); commanded
  // newtons are sent as hover_thrust * thrust_n / (control.mass_kg * g), clamped to [0, 1].
  double hover_thrust = 0.5;
  double heartbeat_timeout_s = 1.5;  // autopilot silent this long: link lost
  // Set-points streamed this long before the control mode is requested (PX4: more than 1 s).
  double stream_before_mode_s = 1.2;
  double command_timeout_s = 0.5;  // COMMAND_LONG unanswered this long: sent again
  int command_retries = 3;
  // Vision pose stamps: the exposure time in the autopilot's clock (TIMESYNC) plus this.
  double vision_delay_s = 0.0;

  std::optional<std::string> validate() const;  // keys relative to vehicle.mavlink
};

template <class V>
void visitFields(V& v, MavlinkOptions& m) {
  v.text("url", m.url);
  v.integer("system_id", m.system_id, IntRange{1, 255});
  v.integer("component_id", m.component_id, IntRange{1, 255});
  v.integer("target_system", m.target_system, IntRange{0, 255});
  v.integer("target_component", m.target_component, IntRange{0, 255});
  v.enumeration("autopilot", m.autopilot,
                {{"auto", AutopilotKind::kAuto},
                 {"px4", AutopilotKind::kPx4},
                 {"ardupilot", AutopilotKind::kArduPilot}});
  v.enumeration("control", m.control,
                {{"attitude", MavlinkControl::kAttitude}, {"position", MavlinkControl::kPosition}});
  v.text("signing_key", m.signing_key);
  v.integer("signing_link_id", m.signing_link_id, IntRange{0, 255});
  v.number("hover_thrust", m.hover_thrust, Range::open(0.0, 1.0));
  v.number("heartbeat_timeout_s", m.heartbeat_timeout_s, Range::above(0.0));
  v.number("stream_before_mode_s", m.stream_before_mode_s, Range::atLeast(0.0));
  v.number("command_timeout_s", m.command_timeout_s, Range::above(0.0));
  v.integer("command_retries", m.command_retries, IntRange{0, 20});
  v.number("vision_delay_s", m.vision_delay_s, Range::closed(-1.0, 1.0));
}

}  // namespace pingpose::agent
