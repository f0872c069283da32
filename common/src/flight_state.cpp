#include "pingpose/common/flight_state.hpp"

namespace pingpose {

const char* toString(FlightState state) {
  switch (state) {
    case FlightState::kIdle:
      return "idle";
    case FlightState::kArmed:
      return "armed";
    case FlightState::kTakingOff:
      return "taking_off";
    case FlightState::kHovering:
      return "hovering";
    case FlightState::kLanding:
      return "landing";
    case FlightState::kLanded:
      return "landed";
    case FlightState::kFailsafe:
      return "failsafe";
    case FlightState::kEmergencyStopped:
      return "emergency_stopped";
    case FlightState::kCrashed:
      return "crashed";
  }
  return "unknown";
}

std::optional<FlightState> flightStateFromString(const std::string& name) {
  for (int i = 0; i < kFlightStateCount; ++i) {
    const auto s = static_cast<FlightState>(i);
    if (name == toString(s)) return s;
  }
  return std::nullopt;
}

}  // namespace pingpose
