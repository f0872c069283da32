#pragma once
// The four PID loops' gains and limits as the ground station edits them: read from the
// agent's configuration, turned into set_gains commands, scaled by percentage steps, and
// saved to / loaded from preset YAML files.
#include <array>
#include <optional>
#include <string>

#include "pingpose/common/result.hpp"
#include "pingpose/protocol/messages.hpp"

namespace pingpose::gs {

// Units are each loop's (PROTOCOL.md 5.5): kp output per unit error, ki per unit error
// times second, kd per unit measurement rate; limits in output units.
struct AxisGains {
  double kp = 0, ki = 0, kd = 0;
  double output_min = -1, output_max = 1;
  double integral_limit = 0;
  // Empty when usable: finite, gains >= 0, output_min < output_max, integral_limit >= 0.
  std::optional<std::string> validate() const;
  bool operator==(const AxisGains&) const = default;
};

struct GainSet {
  std::array<AxisGains, protocol::kAxisCount> axes{};  // indexed by protocol::Axis
  AxisGains& operator[](protocol::Axis a) { return axes[static_cast<int>(a)]; }
  const AxisGains& operator[](protocol::Axis a) const { return axes[static_cast<int>(a)]; }
  // The message names the axis and key, e.g. "thrust.kp: must be >= 0".
  std::optional<std::string> validate() const;
  bool operator==(const GainSet&) const = default;
};

// From the agent's configuration YAML (get_config): control.{roll,pitch,yaw,thrust}.{kp,
// ki,kd,integral_limit}; output limits from control.max_tilt_rad (roll, pitch, +-),
// control.max_yaw_rate_rad_s (yaw, +-) and thrust_min_n/thrust_max_n minus the hover
// feed-forward mass_kg * gravity_m_s2 (thrust), which is how the controller clips them.
Result<GainSet> gainsFromAgentConfig(const std::string& yaml);

// Preset files, in the layout the agent reads as --config (a partial configuration):
//   control: {roll: {kp, ki, kd, integral_limit}, pitch: ..., yaw: ..., thrust: ...}
// Every axis and key is required and unknown keys are refused. The output limits are not in
// a preset (the agent derives them from control.max_tilt_rad and the like): loading keeps
// base's. The old layout {roll: {kp, ki, kd, output_min, output_max, integrator_limit}, ...}
// (integrator_limit, or integral_limit, with the output limits) is still read.
std::string gainsToPresetYaml(const GainSet& gains);
Result<GainSet> gainsFromPresetYaml(const std::string& yaml, const GainSet& base = {});
// Empty on success, else the error naming the file.
std::optional<std::string> saveGainPreset(const std::string& path, const GainSet& gains);
Result<GainSet> loadGainPreset(const std::string& path, const GainSet& base = {});

// kp, ki and kd multiplied by (1 + percent / 100); limits unchanged; never below 0.
AxisGains scaleGains(const AxisGains& gains, double percent);

// The set_gains command for one axis, limits given.
protocol::SetGainsCmd toCommand(protocol::Axis axis, const AxisGains& gains);

}  // namespace pingpose::gs
