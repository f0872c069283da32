#pragma once
// Everything the ground station knows, fed only by TelemetryItems (from a live link or,
// later, a recorded session): the telemetry store, the event log, the latest thumbnail,
// command progress, link status and the agent's configuration. Single-threaded: the GUI
// thread owns it and feeds it from TelemetrySource::drain().
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "pingpose/gs/command_tracker.hpp"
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
// changes) are marked so.
struct LoggedEvent {
  protocol::Event event;
  bool local = false;
};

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
  std::uint64_t eventsVersion() const { return events_version_; }
  const std::optional<protocol::Thumbnail>& thumbnail() const { return thumbnail_; }
  std::uint64_t thumbnailVersion() const { return thumbnail_version_; }
  const std::optional<protocol::ConfigText>& config() const { return config_text_; }
  std::uint64_t configVersion() const { return config_version_; }
  // The recent state message closest in time to time_us (nullptr when none is kept).
  const protocol::StateMessage* stateNear(std::uint64_t time_us) const;
  // The flight state of the latest state message, else of the agent's heartbeat.
  std::optional<protocol::FlightState> flightState() const;

 private:
  void logLocal(protocol::Severity severity, const std::string& text);

  GroundSessionConfig config_;
  TelemetryStore store_;
  CommandTracker commands_;
  LinkStatus link_;
  std::deque<LoggedEvent> events_;
  std::uint64_t events_version_ = 0;
  std::optional<protocol::Thumbnail> thumbnail_;
  std::uint64_t thumbnail_version_ = 0;
  std::optional<protocol::ConfigText> config_text_;
  std::uint64_t config_version_ = 0;
  std::deque<protocol::StateMessage> recent_;
};

}  // namespace pingpose::gs
