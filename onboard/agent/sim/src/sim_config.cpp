#include "pingpose/agent/sim_config.hpp"

#include "pingpose/sim/dynamics_fields.hpp"
#include "pingpose/sim/render_fields.hpp"

namespace pingpose::agent {

std::optional<std::string> SimSection::validate(double camera_rate_hz) const {
  if (auto e = checkRanges(*this)) return "sim." + *e;
  if (auto e = vehicle.validate()) return "sim.vehicle." + *e;
  if (auto e = wind.validate()) return "sim.wind." + *e;
  if (auto e = render.validate()) return "sim.render." + *e;
  if (autopilot.type != "none" && autopilot.type != "px4" && autopilot.type != "ardupilot")
    return "sim.autopilot.type: expected none, px4 or ardupilot, not '" + autopilot.type + "'";
  if (!(exposure_s < 1.0 / camera_rate_hz))
    return "sim.exposure_s: must be shorter than the frame period 1 / camera.rate_hz";
  return std::nullopt;
}

}  // namespace pingpose::agent
