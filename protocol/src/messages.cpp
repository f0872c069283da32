#include "pingpose/protocol/messages.hpp"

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
    default:
      return MessageType::kLinkStats;
  }
}

}  // namespace pingpose::protocol
