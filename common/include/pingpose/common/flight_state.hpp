#pragma once
// The flight manager's states, one type for the controller and the link protocol: the
// numeric values are the wire values (protocol/PROTOCOL.md), the lower-case names (toString)
// are used in JSON, logs and the ground station.
#include <cstdint>
#include <optional>
#include <string>

namespace pingpose {

enum class FlightState : std::uint8_t {
  kIdle = 0,
  kArmed = 1,
  kTakingOff = 2,
  kHovering = 3,
  kLanding = 4,
  kLanded = 5,
  kFailsafe = 6,
  // Latched: motors off until a reset command. Arm and take-off are refused meanwhile.
  kEmergencyStopped = 7,
  kCrashed = 8,
};
inline constexpr int kFlightStateCount = 9;
const char* toString(FlightState state);
// emergency_stopped or crashed: motors off until a reset.
constexpr bool isLatched(FlightState s) {
  return s == FlightState::kEmergencyStopped || s == FlightState::kCrashed;
}
// The states a reset is taken in: the motors are off (latched, idle or landed).
constexpr bool acceptsReset(FlightState s) {
  return isLatched(s) || s == FlightState::kIdle || s == FlightState::kLanded;
}
// The state of a toString() name; nullopt for any other text.
std::optional<FlightState> flightStateFromString(const std::string& name);

}  // namespace pingpose
