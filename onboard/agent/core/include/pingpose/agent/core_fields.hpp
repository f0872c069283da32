#pragma once
// The camera section's fields with their allowed values: the one list the agent's config
// reader and AgentCoreConfig::validate() use.
#include "pingpose/agent/core_config.hpp"
#include "pingpose/common/config_range.hpp"
#include "pingpose/common/image_fields.hpp"

namespace pingpose::agent {

template <class V>
void visitFields(V& v, CameraSection& c) {
  v.text("calibration_file", c.calibration_file);
  v.text("source", c.source);
  visitPixelFormat(v, "format", c.format);
  v.number("rate_hz", c.rate_hz, Range::openClosed(0.0, 1000.0));
  v.number("spin_wait_us", c.spin_wait_us, Range::closed(0.0, 10000.0));
  v.number("exposure_us", c.exposure_us, Range::closed(0.0, 1e6));
  v.number("gain", c.gain, Range::closed(0.0, 1e4));
  v.number("white_balance_k", c.white_balance_k, Range::closed(0.0, 15000.0));
}

}  // namespace pingpose::agent
