#pragma once
// A recorded session played back as a TelemetrySource (docs/groundstation.md, "Replay"):
// drain() hands out the session's items (states, events, thumbnails, config, commands and
// their acks) whose record time is at or before the playback time, so the window shows the
// session as it was at that moment. The clock is explicit: the owner calls advance() with the
// wall time that passed (the GUI's frame timer; tests with fixed steps), so no sleeps.
//
// Seeking backwards cannot un-ingest: reset() then reports true once and drain() refills
// from the session's start; the owner gives its GroundSession a fresh start before ingesting.
// Single-threaded (the GUI thread).
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "pingpose/gs/telemetry.hpp"
#include "pingpose/session/reader.hpp"

namespace pingpose::gs {

inline constexpr double kMinReplaySpeed = 0.25;
inline constexpr double kMaxReplaySpeed = 8.0;

class ReplaySource final : public TelemetrySource {
 public:
  // Playback starts paused at the session's first record.
  explicit ReplaySource(std::shared_ptr<const session::SessionReader> reader);

  void drain(std::vector<TelemetryItem>& out) override;
  bool live() const override { return false; }

  const std::shared_ptr<const session::SessionReader>& reader() const { return reader_; }
  // Session time span (microseconds of session time).
  std::uint64_t startUs() const { return start_us_; }
  std::uint64_t endUs() const { return end_us_; }
  std::uint64_t timeUs() const { return time_us_; }

  void play();
  void pause();
  bool playing() const { return playing_; }
  // Clamped to [kMinReplaySpeed, kMaxReplaySpeed].
  void setSpeed(double speed);
  double speed() const { return speed_; }
  // While playing: playback time += wall_s * speed, stopping (paused) at the end.
  void advance(double wall_s);
  // Jumps to t (clamped to the session's span); backwards sets reset().
  void seek(std::uint64_t time_us);
  // Seeks to the next event after / the last event before the playback time; false if none.
  bool nextEvent();
  bool previousEvent();
  // True once after a backwards seek: clear what was ingested before the next drain().
  bool takeReset();

 private:
  std::shared_ptr<const session::SessionReader> reader_;
  std::uint64_t start_us_ = 0, end_us_ = 0;
  std::uint64_t time_us_ = 0;
  double fraction_us_ = 0;     // sub-microsecond remainder of advance()
  std::size_t next_item_ = 0;  // first item not yet handed out
  // The kind of each recorded command by id: a timeout record carries only the id.
  std::map<std::uint32_t, protocol::CommandKind> command_kinds_;
  double speed_ = 1.0;
  bool playing_ = false;
  bool reset_ = false;
};

}  // namespace pingpose::gs
