#pragma once
// What the agent tells the world each tick, built once and handed to every sink: the
// ground-station link and the onboard log (so both hold the same streams, and a link dropout
// leaves no hole in the log).
#include <array>
#include <mutex>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "pingpose/agent/agent.hpp"
#include "pingpose/protocol/messages.hpp"

namespace pingpose::agent {

struct TelemetryOutput {
  protocol::StateMessage state;
  std::optional<protocol::Heartbeat> heartbeat;  // at 1 Hz
  std::optional<protocol::Thumbnail> thumbnail;  // at the thumbnail rate
  std::vector<protocol::Event> events;           // what happened this tick (usually none)
  // Only for a vehicle with an autopilot: at its first tick, with every heartbeat, in the
  // tick anything but the battery changes on the wire, and for a battery change at most
  // every kAutopilotMinPeriodUs.
  std::optional<protocol::AutopilotStatus> autopilot;
};

// A changing battery reading alone goes out at most at 10 Hz.
inline constexpr std::uint64_t kAutopilotMinPeriodUs = 100000;

// The autopilot status message of a vehicle's report. MAVLink values this protocol does not
// name (a newer MAV_STATE, MAV_LANDED_STATE) go out as 0 (uninit, undefined).
protocol::AutopilotStatus toAutopilotStatus(const AutopilotReport& report, std::uint64_t time_us);
// MAVLink's severity (0 emergency .. 7 debug) as an event severity: emergency, alert and
// critical are critical, error error, warning warning, notice and info info, debug debug.
protocol::Severity severityFromMavlink(int mavlink_severity);

class TelemetryBuilder {
 public:
  // agent and truth must outlive the builder. truth: the simulator's (null on real
  // hardware); it also decides the heartbeat's `simulating` flag.
  TelemetryBuilder(const Agent* agent, const TruthSource* truth, double thumbnail_rate_hz,
                   int thumbnail_width_px, int thumbnail_height_px, int jpeg_quality);

  // Call after each tick on the agent's thread. The result is valid until the next call.
  const TelemetryOutput& build(const TickRecord& record);

  // Any thread (the link's set_thumbnails). rate 0: none.
  void setThumbnails(double rate_hz, int width_px, int height_px);
  // Any thread: the thumbnail settings now (link.thumbnail_* as set_thumbnails left them).
  struct ThumbnailSettings {
    double rate_hz;
    int width_px, height_px;
  };
  ThumbnailSettings thumbnails();
  // Any thread: an event to go out with the next tick's telemetry.
  void addEvent(protocol::Severity severity, std::string text);

 private:
  void makeThumbnail(const TickRecord& record, int w, int h);

  const Agent* agent_;
  const TruthSource* truth_;
  int jpeg_quality_;
  std::mutex mutex_;  // guards the thumbnail settings and queued events
  double thumbnail_rate_hz_;
  int thumbnail_w_, thumbnail_h_;
  std::vector<protocol::Event> queued_;

  TelemetryOutput out_;
  std::uint64_t last_heartbeat_us_ = 0, last_thumbnail_us_ = 0;
  bool have_heartbeat_ = false, have_thumbnail_ = false;
  std::uint64_t transitions_seen_ = 0;
  std::uint64_t vehicle_events_seen_ = 0;
  // The autopilot status last sent, as wire bytes without its time (a change is what the
  // wire can tell), also without the battery (discrete), and when.
  std::vector<std::uint8_t> autopilot_sent_, autopilot_now_;
  std::vector<std::uint8_t> autopilot_discrete_sent_, autopilot_discrete_now_;
  std::uint64_t autopilot_sent_us_ = 0;
  bool have_autopilot_ = false;
  bool last_found_ = false;
  CameraHealth camera_seen_;  // the camera's counts at the last camera event
  std::uint64_t camera_drop_event_us_ = 0;
  bool have_drop_event_ = false;
  cv::Mat bgr_, small_;
  std::vector<std::uint8_t> jpeg_;
};

}  // namespace pingpose::agent
