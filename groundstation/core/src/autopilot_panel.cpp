#include "pingpose/gs/autopilot_panel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pingpose::gs {

const char* toString(PanelLevel level) {
  switch (level) {
    case PanelLevel::kNeutral:
      return "neutral";
    case PanelLevel::kGood:
      return "good";
    case PanelLevel::kWarning:
      return "warning";
    case PanelLevel::kBad:
      return "bad";
  }
  return "?";
}

const PanelRow* AutopilotPanel::row(const std::string& key) const {
  for (const auto& r : rows)
    if (r.key == key) return &r;
  return nullptr;
}

namespace {

using protocol::AutopilotSystemStatus;
using protocol::LandedState;

std::string landedText(LandedState s) {
  switch (s) {
    case LandedState::kUndefined:
      return "undefined";
    case LandedState::kOnGround:
      return "on the ground";
    case LandedState::kInAir:
      return "in the air";
    case LandedState::kTakeoff:
      return "taking off";
    case LandedState::kLanding:
      return "landing";
  }
  return "?";
}

PanelLevel systemLevel(AutopilotSystemStatus s) {
  switch (s) {
    case AutopilotSystemStatus::kStandby:
    case AutopilotSystemStatus::kActive:
      return PanelLevel::kGood;
    case AutopilotSystemStatus::kUninit:
    case AutopilotSystemStatus::kBoot:
    case AutopilotSystemStatus::kCalibrating:
      return PanelLevel::kWarning;
    case AutopilotSystemStatus::kCritical:
    case AutopilotSystemStatus::kEmergency:
    case AutopilotSystemStatus::kPoweroff:
    case AutopilotSystemStatus::kFlightTermination:
      return PanelLevel::kBad;
  }
  return PanelLevel::kWarning;
}

std::string batteryText(const protocol::AutopilotStatus& a) {
  const bool v = std::isfinite(a.battery_voltage_v), p = std::isfinite(a.battery_remaining_pct);
  char buf[64] = "unknown";
  if (v && p)
    std::snprintf(buf, sizeof buf, "%.2f V, %.0f %%", a.battery_voltage_v, a.battery_remaining_pct);
  else if (v)
    std::snprintf(buf, sizeof buf, "%.2f V", a.battery_voltage_v);
  else if (p)
    std::snprintf(buf, sizeof buf, "%.0f %%", a.battery_remaining_pct);
  return buf;
}

}  // namespace

AutopilotPanel autopilotPanel(const std::optional<protocol::AutopilotStatus>& status,
                              std::optional<double> age_s, double stale_after_s,
                              bool agent_link_lost) {
  AutopilotPanel panel;
  if (!status) return panel;
  const protocol::AutopilotStatus& a = *status;
  panel.present = true;
  const bool heard = !a.autopilot.empty();  // a heartbeat has arrived at some time
  const bool old = age_s && *age_s > stale_after_s;
  const bool stale = old || agent_link_lost;
  auto add = [&](const char* key, const char* label, std::string value, PanelLevel level) {
    panel.rows.push_back({key, label, std::move(value), level});
  };

  if (agent_link_lost) {
    add("link", "Link", "unknown: the link to the agent is lost", PanelLevel::kBad);
  } else if (old) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "no status from the agent for %.1f s", *age_s);
    add("link", "Link", buf, PanelLevel::kBad);
  } else if (a.connected) {
    add("link", "Link", "up", PanelLevel::kGood);
  } else if (heard) {
    add("link", "Link", "LOST: the autopilot's heartbeat stopped", PanelLevel::kBad);
  } else {
    add("link", "Link", "waiting for the autopilot's heartbeat", PanelLevel::kWarning);
  }
  add("autopilot", "Autopilot", heard ? a.autopilot : "-", PanelLevel::kNeutral);
  add("mode", "Mode",
      heard ? (a.mode.empty() ? std::string("?") : a.mode) + " (custom_mode " +
                  std::to_string(a.custom_mode) + ")"
            : "-",
      PanelLevel::kNeutral);
  // Armed while the agent has not got the vehicle (the pilot, the autopilot itself): look.
  const bool engaged = a.phase == "engaged";
  add("armed", "Armed", a.armed ? "ARMED" : "disarmed",
      a.armed ? (engaged ? PanelLevel::kGood : PanelLevel::kWarning) : PanelLevel::kNeutral);
  add("system", "System", heard ? protocol::toString(a.system_status) : "-",
      heard ? systemLevel(a.system_status) : PanelLevel::kNeutral);
  add("landed", "Landed state", heard ? landedText(a.landed_state) : "-", PanelLevel::kNeutral);
  PanelLevel battery = PanelLevel::kNeutral;
  if (std::isfinite(a.battery_remaining_pct))
    battery = a.battery_remaining_pct < kBatteryBadPct       ? PanelLevel::kBad
              : a.battery_remaining_pct < kBatteryWarningPct ? PanelLevel::kWarning
                                                             : PanelLevel::kGood;
  add("battery", "Battery", batteryText(a), battery);
  add("phase", "Hand-over", a.phase.empty() ? std::string("-") : a.phase,
      engaged                                ? PanelLevel::kGood
      : a.phase == "idle" || a.phase.empty() ? PanelLevel::kNeutral
                                             : PanelLevel::kWarning);
  add("transport", "Transport", a.link.empty() ? std::string("-") : a.link, PanelLevel::kNeutral);

  // Without a current status the other rows are the last known values: not vouched for.
  if (stale || (heard && !a.connected))
    for (auto& r : panel.rows)
      if (r.key != "link") r.level = PanelLevel::kNeutral;
  for (const auto& r : panel.rows) panel.headline_level = std::max(panel.headline_level, r.level);
  if (stale) {
    panel.headline = "AUTOPILOT STALE";
  } else if (heard && !a.connected) {
    panel.headline = "AUTOPILOT LOST";
  } else if (!heard) {
    panel.headline = "autopilot: no heartbeat";
  } else {
    panel.headline = a.autopilot + " " + (a.mode.empty() ? std::string("?") : a.mode) +
                     (a.armed ? " ARMED" : " disarmed");
    if (std::isfinite(a.battery_remaining_pct)) {
      char buf[32];
      std::snprintf(buf, sizeof buf, " %.0f %%", a.battery_remaining_pct);
      panel.headline += buf;
    }
  }
  return panel;
}

}  // namespace pingpose::gs
