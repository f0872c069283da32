#pragma once
// The fields the plot workspace offers (docs/groundstation.md, "Plot workspace"): every
// numeric field of the agent's state message and of the autopilot status, under the names
// of their field lists (protocol/messages.hpp, pingpose-ctl's JSON keys joined with '.'),
// plus fields derived for plotting (yaw unwrapped, yaw error, position error, range). Each
// names the TelemetryStore series that holds it and how it is shown.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pingpose/gs/telemetry_store.hpp"

namespace pingpose::gs {

struct PlotField {
  std::string key;     // e.g. "position.x", "pid.roll.p", "derived.yaw_unwrapped"
  Series series;       // where the store keeps it
  double scale;        // displayed value per stored value (rad -> deg: 180 / pi)
  std::string unit;    // of the displayed value: "m", "deg", "deg/s", "px", "us", "N", ...
  std::string doc;     // one line for the tooltip
  bool angle = false;  // an angle the plot may show unwrapped (yaw)
};

// In tree order: the state message's fields in wire order, then the autopilot's, then the
// derived ones. Keys are unique.
const std::vector<PlotField>& plotFields();
// nullptr for an unknown key.
const PlotField* findPlotField(std::string_view key);
// "position.x [m]" (no brackets without a unit).
std::string plotFieldLabel(const PlotField& field);

}  // namespace pingpose::gs
