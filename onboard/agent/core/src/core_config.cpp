#include "pingpose/agent/core_config.hpp"

namespace pingpose::agent {

std::optional<std::string> AgentCoreConfig::validate() const {
  if (!(camera.rate_hz > 0 && camera.rate_hz <= 1000))
    return "camera.rate_hz: must be in (0, 1000]";
  if (auto e = estimator.validate()) return "estimator: " + *e;
  if (auto e = filter.validate()) return e;
  if (auto e = control.validate()) return e;
  if (auto e = flight.validate()) return e;
  if (auto e = envelope.validate()) return e;
  if (auto e = setpoint_volume.validate()) return e;
  if (auto e = camera_model.validate()) return "camera: " + *e;
  if (auto e = pattern.validate()) return "pattern: " + *e;
  return std::nullopt;
}

}  // namespace pingpose::agent
