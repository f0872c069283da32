#include "pingpose/agent/autopilot_modes.hpp"

#include <cstdio>

namespace pingpose::agent {

std::string modeName(AutopilotKind kind, std::uint32_t custom_mode) {
  if (kind == AutopilotKind::kPx4) {
    switch (px4::mainMode(custom_mode)) {
      case px4::kMainManual:
        return "MANUAL";
      case px4::kMainAltctl:
        return "ALTCTL";
      case px4::kMainPosctl:
        return "POSCTL";
      case px4::kMainAuto:
        switch (px4::subMode(custom_mode)) {
          case 1:
            return "AUTO.READY";
          case 2:
            return "AUTO.TAKEOFF";
          case px4::kSubAutoLoiter:
            return "AUTO.LOITER";
          case 4:
            return "AUTO.MISSION";
          case 5:
            return "AUTO.RTL";
          case px4::kSubAutoLand:
            return "AUTO.LAND";
          default:
            return "AUTO";
        }
      case px4::kMainAcro:
        return "ACRO";
      case px4::kMainOffboard:
        return "OFFBOARD";
      case px4::kMainStabilized:
        return "STABILIZED";
      default:
        break;
    }
  } else if (kind == AutopilotKind::kArduPilot) {
    switch (custom_mode) {
      case copter::kStabilize:
        return "STABILIZE";
      case 1:
        return "ACRO";
      case copter::kAltHold:
        return "ALT_HOLD";
      case copter::kAuto:
        return "AUTO";
      case copter::kGuided:
        return "GUIDED";
      case copter::kLoiter:
        return "LOITER";
      case copter::kRtl:
        return "RTL";
      case copter::kLand:
        return "LAND";
      case copter::kPosHold:
        return "POSHOLD";
      case 17:
        return "BRAKE";
      case copter::kGuidedNoGps:
        return "GUIDED_NOGPS";
      default:
        break;
    }
  }
  char text[24];
  std::snprintf(text, sizeof text, "mode 0x%08x", static_cast<unsigned>(custom_mode));
  return text;
}

std::uint32_t controlMode(AutopilotKind kind, MavlinkControl control) {
  if (kind == AutopilotKind::kArduPilot)
    return control == MavlinkControl::kAttitude ? copter::kGuidedNoGps : copter::kGuided;
  return px4::customMode(px4::kMainOffboard);
}

bool inControlMode(AutopilotKind kind, MavlinkControl control, std::uint32_t custom_mode) {
  if (kind == AutopilotKind::kArduPilot) return custom_mode == controlMode(kind, control);
  return px4::mainMode(custom_mode) == px4::kMainOffboard;
}

SetModeParams setModeParams(AutopilotKind kind, std::uint32_t custom_mode) {
  if (kind == AutopilotKind::kArduPilot) return {static_cast<float>(custom_mode), 0.0f};
  return {static_cast<float>(px4::mainMode(custom_mode)),
          static_cast<float>(px4::subMode(custom_mode))};
}

std::uint32_t customModeFromParams(AutopilotKind kind, float main, float sub) {
  if (kind == AutopilotKind::kArduPilot) return static_cast<std::uint32_t>(main);
  return px4::customMode(static_cast<std::uint8_t>(main), static_cast<std::uint8_t>(sub));
}

}  // namespace pingpose::agent
