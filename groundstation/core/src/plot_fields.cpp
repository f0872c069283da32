#include "pingpose/gs/plot_fields.hpp"

#include <array>

#include "pingpose/common/transforms.hpp"

namespace pingpose::gs {

namespace {

constexpr double kDeg = 180.0 / kPi;

std::vector<PlotField> buildFields() {
  std::vector<PlotField> f;
  auto add = [&f](std::string key, Series s, double scale, std::string unit, std::string doc,
                  bool angle = false) {
    f.push_back({std::move(key), s, scale, std::move(unit), std::move(doc), angle});
  };
  using S = Series;
  const std::array<const char*, 3> xyz{"x", "y", "z"};
  const std::array<const char*, 3> rpy{"roll", "pitch", "yaw"};
  add("state", S::kFlightState, 1, "", "flight state (0 idle ... 8 crashed)");
  add("pose_valid", S::kPoseValid, 1, "", "the estimator found the pose (0 / 1)");
  add("markers_valid", S::kMarkersValid, 1, "", "all four markers detected (0 / 1)");
  add("confidence", S::kConfidence, 1, "", "the paper's pose confidence [0, 1]");
  const S pos[] = {S::kX, S::kY, S::kZ};
  for (int i = 0; i < 3; ++i)
    add(std::string("position.") + xyz[i], pos[i], 1, "m", "estimated position in W");
  const S att[] = {S::kRoll, S::kPitch, S::kYaw};
  for (int i = 0; i < 3; ++i)
    add(std::string("rpy.") + rpy[i], att[i], kDeg, "deg", "estimated attitude (ZYX, body FLU)",
        i == 2);
  const S vel[] = {S::kVx, S::kVy, S::kVz};
  for (int i = 0; i < 3; ++i)
    add(std::string("velocity.") + xyz[i], vel[i], 1, "m/s", "velocity in W");
  const char* markers[] = {"L", "M", "R", "S"};
  for (int m = 0; m < 4; ++m)
    for (int c = 0; c < 2; ++c)
      add(std::string("markers_px.") + markers[m] + (c == 0 ? ".u" : ".v"), markerSeries(m, c), 1,
          "px", "detected marker centre in the image (u right, v down)");
  const S sp[] = {S::kSetpointX, S::kSetpointY, S::kSetpointZ};
  for (int i = 0; i < 3; ++i)
    add(std::string("setpoint.position.") + xyz[i], sp[i], 1, "m", "set-point in W");
  add("setpoint.yaw", S::kSetpointYaw, kDeg, "deg", "set-point heading", true);
  const char* axes[] = {"roll", "pitch", "yaw", "thrust"};
  const char* units[] = {"deg", "deg", "deg/s", "N"};
  const char* terms[] = {"p", "i", "d", "output"};
  for (int a = 0; a < protocol::kAxisCount; ++a)
    for (int t = 0; t < 4; ++t)
      add(std::string("pid.") + axes[a] + "." + terms[t],
          pidSeries(static_cast<protocol::Axis>(a), t), a < 3 ? kDeg : 1.0, units[a],
          std::string("the ") + axes[a] + " loop's " + terms[t] + " term, in its output unit");
  add("command.roll", S::kCommandRoll, kDeg, "deg", "commanded roll");
  add("command.pitch", S::kCommandPitch, kDeg, "deg", "commanded pitch");
  add("command.yaw_rate", S::kCommandYawRate, kDeg, "deg/s", "commanded yaw rate");
  add("command.thrust", S::kCommandThrust, 1, "N", "commanded thrust");
  add("command.motors_on", S::kMotorsOn, 1, "", "motors on (0 / 1)");
  add("timing_us.detect", S::kDetectUs, 1, "us", "detection time per frame");
  add("timing_us.pose", S::kPoseUs, 1, "us", "pose time per frame");
  add("timing_us.control", S::kControlUs, 1, "us", "control time per frame");
  add("timing_us.total", S::kTotalTimeUs, 1, "us", "processing time per frame");
  const S tp[] = {S::kTruthX, S::kTruthY, S::kTruthZ};
  for (int i = 0; i < 3; ++i)
    add(std::string("truth.position.") + xyz[i], tp[i], 1, "m", "simulator truth in W");
  const S ta[] = {S::kTruthRoll, S::kTruthPitch, S::kTruthYaw};
  for (int i = 0; i < 3; ++i)
    add(std::string("truth.rpy.") + rpy[i], ta[i], kDeg, "deg", "simulator truth attitude", i == 2);
  add("autopilot.connected", S::kApConnected, 1, "", "the autopilot's heartbeat is there");
  add("autopilot.armed", S::kApArmed, 1, "", "the autopilot is armed");
  add("autopilot.system_status", S::kApSystemStatus, 1, "", "MAV_STATE (3 standby, 4 active)");
  add("autopilot.landed_state", S::kApLandedState, 1, "", "MAV_LANDED_STATE (1 ground, 2 air)");
  add("autopilot.custom_mode", S::kApCustomMode, 1, "", "the autopilot's mode number");
  add("autopilot.battery_voltage", S::kApBatteryV, 1, "V", "battery voltage");
  add("autopilot.battery_remaining_pct", S::kApBatteryPct, 1, "%", "battery remaining");
  add("derived.yaw_unwrapped", S::kYawUnwrapped, kDeg, "deg",
      "estimated yaw, continuous across +-180 deg");
  add("derived.setpoint_yaw_unwrapped", S::kSetpointYawUnwrapped, kDeg, "deg",
      "set-point yaw on the branch of the unwrapped estimate");
  add("derived.truth_yaw_unwrapped", S::kTruthYawUnwrapped, kDeg, "deg",
      "truth yaw on the branch of the unwrapped estimate");
  add("derived.yaw_error", S::kYawError, kDeg, "deg", "set-point yaw - yaw, wrapped to +-180");
  add("derived.error.x", S::kErrorX, 1, "m", "set-point x - x");
  add("derived.error.y", S::kErrorY, 1, "m", "set-point y - y");
  add("derived.error.z", S::kErrorZ, 1, "m", "set-point z - z");
  add("derived.error_norm", S::kErrorNorm, 1, "m", "distance from the set-point");
  add("derived.range_xy", S::kRangeXy, 1, "m",
      "horizontal distance from W's origin (below the pattern)");
  return f;
}

}  // namespace

const std::vector<PlotField>& plotFields() {
  static const std::vector<PlotField> fields = buildFields();
  return fields;
}

const PlotField* findPlotField(std::string_view key) {
  for (const PlotField& f : plotFields())
    if (f.key == key) return &f;
  return nullptr;
}

std::string plotFieldLabel(const PlotField& field) {
  return field.unit.empty() ? field.key : field.key + " [" + field.unit + "]";
}

}  // namespace pingpose::gs
