#pragma once
// Exports of a session (docs/session-format.md, "pingpose-export"): CSV per stream, MCAP for
// Foxglove/PlotJuggler, and the paper's statistics tables as markdown. Each takes a progress
// callback and a cancel flag so the ground station can run it behind a progress bar (call it
// from a worker thread; the callback runs on that thread).
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "pingpose/common/result.hpp"
#include "pingpose/session/reader.hpp"

namespace pingpose::session {

struct ExportControl {
  std::function<void(double fraction)> on_progress;  // 0..1, called often but cheaply
  const std::atomic<bool>* cancel = nullptr;         // set to abandon; output is removed
  // false: an existing output (a file, or a CSV folder that is not empty) is refused with
  // "PATH exists" and left alone; true: written over (CSV: the files of this export only).
  bool overwrite = false;
};

// The refusal of an existing output when overwrite is false (nullopt: go ahead).
std::optional<std::string> refuseExisting(const std::string& path, bool overwrite);

// Per output: messages (MCAP topic) or rows (CSV file) written.
struct ExportStats {
  std::map<std::string, std::uint64_t> counts;
  std::uint64_t bytes = 0;
};

// DIR/state.csv, events.csv, heartbeats.csv, commands.csv, acks.csv, thumbnails.csv (+ the
// JPEGs in DIR/thumbnails/), gains.csv, notes.csv, link_stats.csv, autopilot.csv,
// metadata.yaml. Header rows carry units
// (t_s, x_m, roll_rad, ...); t_s is session time in seconds; empty cells are missing values.
// Creates DIR. counts are keyed by file name (rows without the header).
Result<ExportStats> exportCsv(const SessionReader& session, const std::string& dir,
                              const ExportControl& control = {});

struct McapOptions {
  std::size_t chunk_bytes = 1 << 20;  // uncompressed chunk size target
  int zstd_level = 3;
};
// MCAP with zstd chunks, message indexes, a summary (schemas, channels, chunk indexes,
// statistics, metadata index) and summary offsets; JSON messages with a JSON Schema per
// channel. Topics (counts keyed by topic): /pingpose/state, /pingpose/pose and
// /pingpose/truth/pose (foxglove.PoseInFrame), /pingpose/camera (foxglove.CompressedImage),
// /pingpose/events (foxglove.Log), /pingpose/heartbeats, /pingpose/commands, /pingpose/acks,
// /pingpose/gains, /pingpose/notes, /pingpose/link_stats, /pingpose/autopilot. log_time =
// header.created_unix_us + session time (ns).
Result<ExportStats> exportMcap(const SessionReader& session, const std::string& path,
                               const McapOptions& options = {}, const ExportControl& control = {});

// The paper's Tables 1-3 (markdown) for the session's phases; see report.cpp for definitions.
std::string makeReport(const SessionReader& session, const std::string& title = {});
Result<ExportStats> exportReport(const SessionReader& session, const std::string& path,
                                 const ExportControl& control = {});

}  // namespace pingpose::session
