#include "pingpose/agent/sim_config.hpp"

namespace pingpose::agent {

std::optional<std::string> SimSection::validate(double camera_rate_hz) const {
  if (auto e = vehicle.validate()) return e;
  if (auto e = wind.validate()) return e;
  if (auto e = render.validate()) return "sim.render: " + *e;
  if (latency_frames < 0 || latency_frames > 10) return "sim.latency_frames: 0..10";
  if (!(exposure_s >= 0 && exposure_s < 1.0 / camera_rate_hz))
    return "sim.exposure_s: must be in [0, frame period)";
  if (!start_position_world_m.allFinite()) return "sim.start_position_world_m: not finite";
  return std::nullopt;
}

}  // namespace pingpose::agent
