#pragma once
// Everything the ground station knows, fed only by TelemetryItems (from a live link or,
// later, a recorded session): the telemetry store, the event log, the latest thumbnail,
// command progress, link status and the agent's configuration. Single-threaded: the GUI
// thread owns it and feeds it from TelemetrySource::drain().
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "pingpose/gs/command_tracker.hpp"
#include "pingpose/gs/parameters.hpp"
#include "pingpose/gs/telemetry.hpp"
#include "pingpose/gs/telemetry_store.hpp"

namespace pingpose::gs {

struct GroundSessionConfig {
  TelemetryStoreConfig store;
  std::size_t max_events = 10000;
  std::size_t recent_states = 120;  // kept whole, to match thumbnails with their frame
  std::optional<std::string> validate() const;
};

// An event with the time it was logged; local events (ground-station side: link state
// changes) are marked so, and so are the ones the agent's vehicle reported ("vehicle: ").
struct LoggedEvent {
  protocol::Event event;
  bool local = false;
  bool vehicle = false;
};

// A command this ground station sent, at the agent time of the newest state then: the plots
// mark it on their time axis.
struct CommandMark {
  double agent_time_s = 0;
  std::uint64_t ticket = 0;
  std::string text;  // the command's description, e.g. "take_off 0.80 m"
};

// How long after its latest status the autopilot panel calls it stale (agent time, by the
// state messages that keep coming): the agent sends one at least every second.
inline constexpr double kAutopilotStaleS = 3.0;
// The text the agent puts in front of what its vehicle reports (PROTOCOL.md, "Event").
inline constexpr const char* kVehicleEventPrefix = "vehicle: ";

class GroundSession {
 public:
  explicit GroundSession(GroundSessionConfig config = {});

  void ingest(const TelemetryItem& item);
  void ingest(const std::vector<TelemetryItem>& items) {
    for (const auto& i : items) ingest(i);
  }

  const TelemetryStore& store() const { return store_; }
  const CommandTracker& commands() const { return commands_; }
  const LinkStatus& link() const { return link_; }
  const std::deque<LoggedEvent>& events() const { return events_; }
  // The agent's gain changes, from any station (its "gains AXIS set by ..." events), oldest
  // first, at most the last max_events: the plots mark them on their time axis.
  const std::deque<protocol::Event>& gainChanges() const { return gain_changes_; }
  std::uint64_t eventsVersion() const { return events_version_; }
  // Newest last; at most max_events.
  const std::deque<CommandMark>& commandMarks() const { return command_marks_; }
  const std::optional<protocol::Thumbnail>& thumbnail() const { return thumbnail_; }
  std::uint64_t thumbnailVersion() const { return thumbnail_version_; }
  const std::optional<protocol::ConfigText>& config() const { return config_text_; }
  std::uint64_t configVersion() const { return config_version_; }
  // The agent's configuration schema as its pages arrive (get_schema), started over when
  // the agent restarts; the version is +1 each time it becomes complete.
  const SchemaPages& schemaPages() const { return schema_pages_; }
  std::uint64_t schemaVersion() const { return schema_version_; }
  // The recent state message closest in time to time_us (nullptr when none is kept).
  const protocol::StateMessage* stateNear(std::uint64_t time_us) const;
  // The flight state of the latest state message, else of the agent's heartbeat.
  std::optional<protocol::FlightState> flightState() const;
  // The latest status of the vehicle's autopilot; none from an agent without one (the
  // simulator), and none again after the agent restarts.
  const std::optional<protocol::AutopilotStatus>& autopilot() const { return autopilot_; }
  std::uint64_t autopilotVersion() const { return autopilot_version_; }
  // Agent seconds from the latest autopilot status to the latest state message (0 when the
  // status is the newer); nullopt without either.
  std::optional<double> autopilotAgeS() const;

 private:
  void logLocal(protocol::Severity severity, const std::string& text);
  void forgetAutopilot();

  GroundSessionConfig config_;
  TelemetryStore store_;
  CommandTracker commands_;
  LinkStatus link_;
  std::deque<LoggedEvent> events_;
  std::uint64_t events_version_ = 0;
  std::deque<CommandMark> command_marks_;
  std::optional<protocol::Thumbnail> thumbnail_;
  std::uint64_t thumbnail_version_ = 0;
  std::optional<protocol::ConfigText> config_text_;
  std::uint64_t config_version_ = 0;
  SchemaPages schema_pages_;
  std::deque<protocol::Event> gain_changes_;
  std::uint64_t schema_version_ = 0;
  std::deque<protocol::StateMessage> recent_;
  std::optional<protocol::AutopilotStatus> autopilot_;
  std::uint64_t autopilot_version_ = 0;
};

}  // namespace pingpose::gs
