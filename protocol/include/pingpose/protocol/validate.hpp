#pragma once
// Range checks on command arguments, so out-of-range values are rejected with a reason in
// the ack instead of reaching the controller.
#include <optional>
#include <string>

#include "pingpose/common/flight_volume.hpp"
#include "pingpose/protocol/messages.hpp"

namespace pingpose::protocol {

using pingpose::FlightVolume;

// The bounds on command arguments other than where set-points may lie.
struct CommandLimits {
  double take_off_min_m = 0.2;    // take_off height range; also capped by volume.z_max_m
  double gain_max = 1000.0;       // kp, ki, kd in [0, gain_max]
  double output_limit_max = 1e6;  // |output_min|, |output_max|, integral_limit <= this
  double thumbnail_rate_max_hz = 30.0;
  int thumbnail_width_max_px = 640, thumbnail_height_max_px = 480;
  std::optional<std::string> validate() const;
};

struct CommandBounds : CommandLimits {
  FlightVolume volume;
  CommandBounds() = default;
  CommandBounds(const CommandLimits& limits, const FlightVolume& v)
      : CommandLimits(limits), volume(v) {}
  std::optional<std::string> validate() const;
};

// Empty if the command's arguments are finite and within bounds, else the reason (naming
// the argument), e.g. "set_setpoint: z_m = 5 outside [0, 3]". emergency_stop always passes.
std::optional<std::string> checkCommand(const Command& command, const CommandBounds& bounds);

}  // namespace pingpose::protocol
