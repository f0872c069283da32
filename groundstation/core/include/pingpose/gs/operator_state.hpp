#pragma once
// What the operator must not miss, Qt-free so the core tests check the texts the window shows:
// why the vehicle is in a failsafe, crashed or emergency-stopped state (the agent's transition
// event), the pre-arm checklist, whether quitting leaves a vehicle in the air, and whether the
// shown data is stale (the link is lost).
#include <optional>
#include <string>
#include <vector>

#include "pingpose/gs/autopilot_panel.hpp"
#include "pingpose/gs/session.hpp"

namespace pingpose::gs {

// The reason the agent gave for entering the current flight state, from its latest
// "flight state A -> B (reason)" event with B the current state; only for the states an
// operator must act on (failsafe, crashed, emergency_stopped); nullopt otherwise or when the
// event has not arrived (e.g. it was before this station connected).
std::optional<std::string> stateReason(const GroundSession& session);

// One line of the pre-arm checklist: "pose", "link", "autopilot", "state".
struct PreArmCheck {
  std::string key;                          // stable name (tests, object names)
  std::string label;                        // "Pose", "Link", "Autopilot", "State"
  std::string value;                        // "found, confidence 0.93", "pattern not found", ...
  PanelLevel level = PanelLevel::kNeutral;  // kGood: ready; kWarning: look; kBad: do not arm
};
struct PreArmChecklist {
  std::vector<PreArmCheck> checks;
  bool ready = false;  // no check is kBad
  // The checks that are not kGood, one per line ("Pose: pattern not found"), for the arm
  // confirmation; empty when all are good.
  std::string problems() const;
  const PreArmCheck* check(const std::string& key) const;
};

// Link quality below these is a warning (a flight on it may trip the link failsafe).
inline constexpr double kPreArmMinStateRateHz = 20;
inline constexpr double kPreArmMaxLossPercent = 5;

// The checklist for the session's latest state. live: a link to an agent (not a replay);
// without one every check is kBad "no link".
PreArmChecklist preArmChecklist(const GroundSession& session, bool live);

// True in the states where the motors run or may start (armed and in the air): closing the
// ground station then leaves the vehicle to the agent's link-loss failsafe.
bool vehicleActive(std::optional<protocol::FlightState> state);

// The session's data no longer follows the vehicle: the link is lost.
bool dataStale(const GroundSession& session);

}  // namespace pingpose::gs
