#pragma once
// Flight modes of PX4 and ArduCopter as their HEARTBEAT custom_mode carries them, and the
// DO_SET_MODE arguments that request them. Shared by the vehicle link and the simulated
// autopilot (sim/), which must agree with the autopilots, not with each other: the
// independent emulator (scripts/mavlink-check/emulator.mjs) checks both against the docs.
#include <cstdint>
#include <string>

#include "pingpose/agent/mavlink_options.hpp"

namespace pingpose::agent {

// PX4: custom_mode = main_mode << 16 | sub_mode << 24 (px4_custom_mode.h).
namespace px4 {
inline constexpr std::uint8_t kMainManual = 1, kMainAltctl = 2, kMainPosctl = 3, kMainAuto = 4,
                              kMainAcro = 5, kMainOffboard = 6, kMainStabilized = 7;
inline constexpr std::uint8_t kSubAutoLoiter = 3, kSubAutoLand = 6;
constexpr std::uint32_t customMode(std::uint8_t main, std::uint8_t sub = 0) {
  return static_cast<std::uint32_t>(main) << 16 | static_cast<std::uint32_t>(sub) << 24;
}
constexpr std::uint8_t mainMode(std::uint32_t custom_mode) {
  return (custom_mode >> 16) & 0xFF;
}
constexpr std::uint8_t subMode(std::uint32_t custom_mode) {
  return (custom_mode >> 24) & 0xFF;
}
}  // namespace px4

// ArduCopter: custom_mode is the mode number (mode.h).
namespace copter {
inline constexpr std::uint32_t kStabilize = 0, kAltHold = 2, kAuto = 3, kGuided = 4, kLoiter = 5,
                               kRtl = 6, kLand = 9, kPosHold = 16, kGuidedNoGps = 20;
}  // namespace copter

// "OFFBOARD", "AUTO.LAND", "GUIDED_NOGPS", or "mode 0x...".
std::string modeName(AutopilotKind kind, std::uint32_t custom_mode);

// The custom_mode the agent's control needs: PX4 OFFBOARD for both; ArduCopter GUIDED_NOGPS
// for attitude, GUIDED for position.
std::uint32_t controlMode(AutopilotKind kind, MavlinkControl control);
// Whether custom_mode is that mode (PX4 compares the main mode only).
bool inControlMode(AutopilotKind kind, MavlinkControl control, std::uint32_t custom_mode);

// MAV_CMD_DO_SET_MODE's param2 and param3 for custom_mode (param1 is
// MAV_MODE_FLAG_CUSTOM_MODE_ENABLED).
struct SetModeParams {
  float main = 0, sub = 0;
};
SetModeParams setModeParams(AutopilotKind kind, std::uint32_t custom_mode);
// The custom_mode a DO_SET_MODE with these parameters asks for.
std::uint32_t customModeFromParams(AutopilotKind kind, float main, float sub);

}  // namespace pingpose::agent
