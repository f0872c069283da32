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
};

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
  bool last_found_ = false;
  cv::Mat bgr_, small_;
  std::vector<std::uint8_t> jpeg_;
};

}  // namespace pingpose::agent
