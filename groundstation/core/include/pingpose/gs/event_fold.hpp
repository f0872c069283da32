#pragma once
// The event log's rows (docs/groundstation.md, "Events"): a repeated event folds into the row
// it repeats, with a count, so that a pattern flickering in and out on the ground is two rows
// ("pattern lost" x45, "pattern found" x45), not ninety.
#include <cstddef>
#include <cstdint>
#include <deque>

#include "pingpose/gs/session.hpp"

namespace pingpose::gs {

struct EventFoldConfig {
  // An event folds into one of the newest `lookback` rows with the same text, severity and
  // origin (agent, gs, vehicle) when it comes within window_s (agent time) of that row's
  // latest occurrence. 2 folds alternating pairs (lost / found).
  std::size_t lookback = 2;
  double window_s = 60;
  std::size_t max_rows = 2000;  // the oldest rows go beyond this
};

struct EventRow {
  LoggedEvent first;               // the first occurrence (its time and text)
  std::uint64_t last_time_us = 0;  // agent time of the latest occurrence
  std::size_t count = 1;
};

class EventFolder {
 public:
  explicit EventFolder(EventFoldConfig config = {}) : config_(config) {}

  struct Change {
    std::size_t row = 0;         // the row added or updated (index into rows() after the call)
    bool added = false;          // a new row at the end; else rows()[row].count went up
    bool dropped_front = false;  // the oldest row was removed to keep max_rows
  };
  Change add(const LoggedEvent& event);
  const std::deque<EventRow>& rows() const { return rows_; }
  void clear() { rows_.clear(); }

 private:
  EventFoldConfig config_;
  std::deque<EventRow> rows_;
};

}  // namespace pingpose::gs
