#include "pingpose/agent/core_config.hpp"

#include "pingpose/agent/core_fields.hpp"
#include "pingpose/common/transforms_fields.hpp"

namespace pingpose::agent {

// Each module's validate() names keys relative to its own struct; the prefixes here are the
// struct's place in the agent's YAML (docs/config.md).
std::optional<std::string> AgentCoreConfig::validate() const {
  if (auto e = checkRanges(camera)) return "camera." + *e;
  // Before the estimator: its mount and placement are read from their own sections.
  if (auto e = checkRanges(estimator.mount)) return "mount." + *e;
  if (auto e = checkRanges(estimator.placement)) return "pattern." + *e;
  if (auto e = estimator.validate()) return "estimator." + *e;
  if (auto e = filter.validate()) return "filter." + *e;
  if (auto e = control.validate()) return "control." + *e;
  if (auto e = flight.validate()) return "flight." + *e;
  if (auto e = envelope.validate()) return "flight.envelope." + *e;
  if (auto e = setpoint_volume.validate()) return "link." + *e;
  if (auto e = camera_model.validate()) return "camera: " + *e;
  if (auto e = pattern.validate()) return "pattern: " + *e;
  return std::nullopt;
}

}  // namespace pingpose::agent
