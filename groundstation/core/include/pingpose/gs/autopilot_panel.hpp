#pragma once
// What the window's autopilot panel shows about the vehicle's autopilot (a MAVLink vehicle:
// PX4, ArduPilot), as rows of text with a level each, kept Qt-free so the core tests check
// the texts and levels the operator sees; the GUI only lays them out and colours them.
#include <optional>
#include <string>
#include <vector>

#include "pingpose/protocol/messages.hpp"

namespace pingpose::gs {

// How a row is coloured: nothing to note, as it should be, look at it, act on it.
enum class PanelLevel { kNeutral, kGood, kWarning, kBad };
const char* toString(PanelLevel level);

struct PanelRow {
  std::string key;    // stable name (tests, object names): "link", "autopilot", "mode", ...
  std::string label;  // "Link", "Autopilot", "Mode", ...
  std::string value;  // "up", "PX4", "OFFBOARD (custom_mode 393216)", ...
  PanelLevel level = PanelLevel::kNeutral;
};

struct AutopilotPanel {
  bool present = false;  // a status has arrived (the vehicle has an autopilot)
  // One line for the status bar, e.g. "PX4 OFFBOARD ARMED 87 %", "AUTOPILOT LOST".
  std::string headline;
  PanelLevel headline_level = PanelLevel::kNeutral;  // the worst of the rows
  // Link, Autopilot, Mode, Armed, System, Landed, Battery, Hand-over, Transport.
  std::vector<PanelRow> rows;
  const PanelRow* row(const std::string& key) const;
};

// Below these the battery row is a warning, below the second one bad (percent remaining).
inline constexpr double kBatteryWarningPct = 30;
inline constexpr double kBatteryBadPct = 15;

// The panel for the latest status, age_s agent seconds old (GroundSession::autopilotAgeS());
// older than stale_after_s it is reported stale, and the link row says since when. With the
// link to the agent lost (agent_link_lost) nothing new can arrive: stale as well. A stale or
// lost autopilot's other rows keep their last values, uncoloured (kNeutral).
AutopilotPanel autopilotPanel(const std::optional<protocol::AutopilotStatus>& status,
                              std::optional<double> age_s, double stale_after_s,
                              bool agent_link_lost = false);

}  // namespace pingpose::gs
