#include "pingpose/gs/operator_state.hpp"

#include <cstdio>

#include "pingpose/gs/link_health.hpp"

namespace pingpose::gs {

namespace {
using FS = protocol::FlightState;
constexpr const char* kTransitionPrefix = "flight state ";  // the agent's transition events
}  // namespace

std::optional<std::string> stateReason(const GroundSession& session) {
  const auto state = session.flightState();
  if (!state || (*state != FS::kFailsafe && *state != FS::kCrashed && !isLatched(*state)))
    return std::nullopt;
  const std::string arrow = std::string("-> ") + protocol::toString(*state) + " (";
  const auto& events = session.events();
  for (auto it = events.rbegin(); it != events.rend(); ++it) {
    if (it->local || it->vehicle) continue;
    const std::string& t = it->event.text;
    if (t.rfind(kTransitionPrefix, 0) != 0) continue;
    const auto at = t.find(arrow);
    // The newest transition decides: one into another state means the reason is not known.
    if (at == std::string::npos || t.empty() || t.back() != ')') return std::nullopt;
    return t.substr(at + arrow.size(), t.size() - at - arrow.size() - 1);
  }
  return std::nullopt;
}

std::string PreArmChecklist::problems() const {
  std::string out;
  for (const auto& c : checks) {
    if (c.level == PanelLevel::kGood || c.level == PanelLevel::kNeutral) continue;
    if (!out.empty()) out += '\n';
    out += c.label + ": " + c.value;
  }
  return out;
}

const PreArmCheck* PreArmChecklist::check(const std::string& key) const {
  for (const auto& c : checks)
    if (c.key == key) return &c;
  return nullptr;
}

PreArmChecklist preArmChecklist(const GroundSession& session, bool live) {
  PreArmChecklist list;
  const LinkStatus& l = session.link();
  const bool up = live && l.state == LinkStatus::State::kConnected;
  const auto& latest = session.store().latest();
  char buf[96];

  PreArmCheck pose{"pose", "Pose", "", PanelLevel::kBad};
  if (!up) {
    pose.value = "no link";
  } else if (!latest) {
    pose.value = "no state from the agent yet";
  } else if (!latest->pose_valid) {
    pose.value = "pattern not found";
  } else {
    std::snprintf(buf, sizeof buf, "found, confidence %.2f", latest->confidence);
    pose.value = buf;
    pose.level = PanelLevel::kGood;
  }
  list.checks.push_back(pose);

  PreArmCheck link{"link", "Link", "", PanelLevel::kBad};
  if (!live) {
    link.value = "no link";
  } else if (l.state != LinkStatus::State::kConnected) {
    link.value = l.state == LinkStatus::State::kLost ? "LINK LOST" : "not connected";
  } else {
    std::snprintf(buf, sizeof buf, "%.0f msg/s, loss %.1f %%", l.state_rate_hz, l.loss_percent);
    link.value = buf;
    const bool weak =
        l.state_rate_hz < kPreArmMinStateRateHz || l.loss_percent > kPreArmMaxLossPercent;
    link.level = weak ? PanelLevel::kWarning : PanelLevel::kGood;
    if (weak) link.value += " (weak)";
  }
  list.checks.push_back(link);

  PreArmCheck ap{"autopilot", "Autopilot", "", PanelLevel::kNeutral};
  if (!session.autopilot()) {
    ap.value = "none";  // the simulator, or a vehicle the agent drives itself
  } else {
    const AutopilotPanel p =
        autopilotPanel(session.autopilot(), session.autopilotAgeS(), kAutopilotStaleS, !up);
    ap.value = p.headline;
    ap.level = p.headline_level == PanelLevel::kNeutral ? PanelLevel::kWarning : p.headline_level;
    if (!up) ap.level = PanelLevel::kBad;
  }
  list.checks.push_back(ap);

  PreArmCheck st{"state", "State", "", PanelLevel::kBad};
  const auto fs = session.flightState();
  if (!up || !fs) {
    st.value = up ? "unknown" : "no link";
  } else if (*fs == FS::kIdle || *fs == FS::kLanded) {
    st.value = protocol::toString(*fs);
    st.level = PanelLevel::kGood;
  } else if (isLatched(*fs)) {
    st.value = std::string(protocol::toString(*fs)) + ": send Reset first";
  } else {
    st.value = std::string("already ") + protocol::toString(*fs);
    st.level = PanelLevel::kNeutral;
  }
  list.checks.push_back(st);

  list.ready = true;
  for (const auto& c : list.checks) list.ready = list.ready && c.level != PanelLevel::kBad;
  return list;
}

bool vehicleActive(std::optional<protocol::FlightState> state) {
  if (!state) return false;
  switch (*state) {
    case FS::kArmed:
    case FS::kTakingOff:
    case FS::kHovering:
    case FS::kLanding:
    case FS::kFailsafe:
      return true;
    default:
      return false;
  }
}

bool dataStale(const GroundSession& session) {
  return session.link().state == LinkStatus::State::kLost;
}

}  // namespace pingpose::gs
