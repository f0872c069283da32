#include "pingpose/protocol/messages.hpp"

#include <cmath>
#include <cstdio>

namespace pingpose::protocol {

const char* toString(Axis axis) {
  const auto i = static_cast<std::size_t>(axis);
  return i < kAxisNames.size() ? kAxisNames[i] : "unknown";
}

std::optional<Axis> axisFromString(const std::string& name) {
  for (int i = 0; i < kAxisCount; ++i) {
    const auto a = static_cast<Axis>(i);
    if (name == toString(a)) return a;
  }
  return std::nullopt;
}

const char* toString(Role role) {
  switch (role) {
    case Role::kAgent:
      return "agent";
    case Role::kGroundStation:
      return "ground_station";
  }
  return "unknown";
}

const char* toString(Severity severity) {
  switch (severity) {
    case Severity::kDebug:
      return "debug";
    case Severity::kInfo:
      return "info";
    case Severity::kWarning:
      return "warning";
    case Severity::kError:
      return "error";
    case Severity::kCritical:
      return "critical";
  }
  return "unknown";
}

const char* toString(AutopilotSystemStatus status) {
  switch (status) {
    case AutopilotSystemStatus::kUninit:
      return "uninit";
    case AutopilotSystemStatus::kBoot:
      return "boot";
    case AutopilotSystemStatus::kCalibrating:
      return "calibrating";
    case AutopilotSystemStatus::kStandby:
      return "standby";
    case AutopilotSystemStatus::kActive:
      return "active";
    case AutopilotSystemStatus::kCritical:
      return "critical";
    case AutopilotSystemStatus::kEmergency:
      return "emergency";
    case AutopilotSystemStatus::kPoweroff:
      return "poweroff";
    case AutopilotSystemStatus::kFlightTermination:
      return "flight_termination";
  }
  return "unknown";
}

const char* toString(LandedState state) {
  switch (state) {
    case LandedState::kUndefined:
      return "undefined";
    case LandedState::kOnGround:
      return "on_ground";
    case LandedState::kInAir:
      return "in_air";
    case LandedState::kTakeoff:
      return "takeoff";
    case LandedState::kLanding:
      return "landing";
  }
  return "unknown";
}

std::string describe(const AutopilotStatus& a) {
  std::string s = "autopilot ";
  if (a.autopilot.empty()) {
    s += a.connected ? "connected" : "no heartbeat yet";
  } else {
    s += a.autopilot + (a.connected ? " connected" : " LINK LOST");
    s += ", mode " + (a.mode.empty() ? std::string("?") : a.mode) + " (custom_mode " +
         std::to_string(a.custom_mode) + ")";
    s += a.armed ? ", armed" : ", disarmed";
    s += std::string(", system ") + toString(a.system_status);
    s += std::string(", landed state ") + toString(a.landed_state);
  }
  char battery[64] = "unknown";
  if (std::isfinite(a.battery_voltage_v) && std::isfinite(a.battery_remaining_pct))
    std::snprintf(battery, sizeof battery, "%.2f V %.0f %%", a.battery_voltage_v,
                  a.battery_remaining_pct);
  else if (std::isfinite(a.battery_voltage_v))
    std::snprintf(battery, sizeof battery, "%.2f V", a.battery_voltage_v);
  else if (std::isfinite(a.battery_remaining_pct))
    std::snprintf(battery, sizeof battery, "%.0f %%", a.battery_remaining_pct);
  s += std::string(", battery ") + battery;
  if (!a.phase.empty()) s += ", hand-over " + a.phase;
  if (!a.link.empty()) s += ", link " + a.link;
  return s;
}

const char* toString(CommandKind kind) {
  switch (kind) {
    case CommandKind::kArm:
      return "arm";
    case CommandKind::kDisarm:
      return "disarm";
    case CommandKind::kTakeOff:
      return "take_off";
    case CommandKind::kLand:
      return "land";
    case CommandKind::kHold:
      return "hold";
    case CommandKind::kSetSetpoint:
      return "set_setpoint";
    case CommandKind::kSetGains:
      return "set_gains";
    case CommandKind::kGetConfig:
      return "get_config";
    case CommandKind::kSetThumbnails:
      return "set_thumbnails";
    case CommandKind::kSetColourThresholds:
      return "set_colour_thresholds";
    case CommandKind::kEmergencyStop:
      return "emergency_stop";
    case CommandKind::kReset:
      return "reset";
    case CommandKind::kGetSchema:
      return "get_schema";
    case CommandKind::kSimulator:
      return "simulator";
  }
  return "unknown";
}

const char* toString(SimAction action) {
  switch (action) {
    case SimAction::kPlace:
      return "place";
    case SimAction::kWindOn:
      return "wind_on";
    case SimAction::kWindOff:
      return "wind_off";
    case SimAction::kGust:
      return "gust";
  }
  return "unknown";
}

const char* toString(AckStatus status) {
  switch (status) {
    case AckStatus::kAccepted:
      return "accepted";
    case AckStatus::kRejected:
      return "rejected";
    case AckStatus::kInProgress:
      return "in_progress";
    case AckStatus::kDone:
      return "done";
  }
  return "unknown";
}

MessageType messageType(const Message& message) {
  switch (message.index()) {
    case 0:
      return MessageType::kHeartbeat;
    case 1:
      return MessageType::kState;
    case 2:
      return MessageType::kEvent;
    case 3:
      return MessageType::kFragment;
    case 4:
      return MessageType::kCommand;
    case 5:
      return MessageType::kAck;
    case 6:
      return MessageType::kNotice;
    case 7:
      return MessageType::kLinkStats;
    default:
      return MessageType::kAutopilotStatus;
  }
}

}  // namespace pingpose::protocol
