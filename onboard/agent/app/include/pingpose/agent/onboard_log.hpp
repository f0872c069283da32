#pragma once
// The agent's onboard log: every tick's telemetry at full rate in a session file
// (docs/session-format.md), written whatever the link does. Crash-safe through the session
// writer's flush policy: after a kill -9 at most the last half second is missing.
#include <memory>
#include <string>

#include "pingpose/agent/config.hpp"
#include "pingpose/agent/telemetry.hpp"
#include "pingpose/common/result.hpp"
#include "pingpose/session/writer.hpp"

namespace pingpose::agent {

class OnboardLog {
 public:
  // Creates the file (refuses to overwrite) and writes the session metadata: date, agent
  // version, the effective configuration, the camera and pattern files.
  static Result<std::unique_ptr<OnboardLog>> create(const std::string& path,
                                                    const AgentConfig& config);
  void write(const TelemetryOutput& telemetry);
  // The link's counters (written with each heartbeat while the link runs).
  void writeLinkStats(const protocol::LinkStats& stats);
  // A command the agent took from the link and its ack (for the record).
  void writeCommand(const protocol::Command& command);
  const std::string& path() const { return writer_->path(); }
  session::SessionWriterStats stats() const { return writer_->stats(); }

 private:
  explicit OnboardLog(std::unique_ptr<session::SessionWriter> w) : writer_(std::move(w)) {}
  std::unique_ptr<session::SessionWriter> writer_;
};

// $XDG_STATE_HOME/pingpose/logs (or ~/.local/state/pingpose/logs)/agent-YYYYmmddTHHMMSSZ.ppsession
std::string defaultLogPath();

}  // namespace pingpose::agent
