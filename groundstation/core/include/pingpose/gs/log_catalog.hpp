#pragma once
// The log browser's data (docs/groundstation.md, "Logs"): the session files of the ground
// station and the agent's onboard logs with their date, duration, flights and notes; a
// second run loaded for an overlay; and the mapping between a recording's session time and
// its agent time, so that the replay timeline and the plots share one time axis.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pingpose/common/result.hpp"
#include "pingpose/gs/telemetry_store.hpp"
#include "pingpose/session/reader.hpp"

namespace pingpose::gs {

struct LogEntry {
  std::string path;
  std::string role;  // metadata "role": "ground_station", "onboard"; else the writer's name
  std::int64_t started_unix_us = 0;  // the header's wall clock at session time 0
  double duration_s = 0;             // session time from the first to the last record
  int flights = 0;                   // take-offs: entries into taking_off
  std::vector<std::string> notes;    // the operator's notes, in time order
  std::uint64_t states = 0, events = 0, bytes = 0;
  std::size_t damaged = 0;  // damaged regions the reader skipped
  std::string error;        // not empty: the file could not be opened, and why
};

// Reads one file's summary (never throws; error says what failed).
LogEntry describeLog(const std::string& path);
// Every *.ppsession directly in the folders, newest first; a missing folder is skipped.
std::vector<LogEntry> scanLogs(const std::vector<std::string>& folders);
// "2026-12-18 15:33:08 UTC".
std::string formatUtc(std::int64_t unix_us);

// The agent time (s) at which the store's first take-off starts, else its first sample;
// nullopt when empty. Two runs overlaid are aligned at it.
std::optional<double> alignmentTime(const TelemetryStore& store);

// Another run, to compare with the one shown (its states and autopilot status in a store).
struct OverlayRun {
  std::string path;
  std::string label;  // the file's name
  TelemetryStore store;
  double align_s = 0;  // alignmentTime(store)
};
// Loads every state of the file (of the last agent run in it, when the agent restarted).
Result<std::shared_ptr<const OverlayRun>> loadOverlay(const std::string& path);

// Session time <-> agent time of a recording, from its states. An agent restart inside the
// recording (its clock goes back) starts a new segment.
class AgentTimeline {
 public:
  explicit AgentTimeline(const session::SessionReader& reader);
  // The agent time of the last state at or before session time t (the first state's before
  // it); nullopt without states.
  std::optional<double> agentSecondsAt(std::uint64_t session_us) const;
  // The session time of the first state at or after agent time t, in the agent run that is
  // playing at session time near_us; nullopt without states.
  std::optional<std::uint64_t> sessionUsAt(double agent_s, std::uint64_t near_us) const;
  bool empty() const { return points_.empty(); }

 private:
  struct Point {
    std::uint64_t session_us;
    double agent_s;
  };
  std::vector<Point> points_;          // session time order
  std::vector<std::size_t> segments_;  // first point of each agent run
};

}  // namespace pingpose::gs
