#include "pingpose/gs/event_fold.hpp"

namespace pingpose::gs {

namespace {
bool sameKind(const LoggedEvent& a, const LoggedEvent& b) {
  return a.local == b.local && a.vehicle == b.vehicle && a.event.severity == b.event.severity &&
         a.event.text == b.event.text;
}
}  // namespace

EventFolder::Change EventFolder::add(const LoggedEvent& event) {
  const std::size_t n = rows_.size();
  for (std::size_t k = 0; k < config_.lookback && k < n; ++k) {
    EventRow& row = rows_[n - 1 - k];
    // Agent time only grows within one agent run; an event from before (a restart) is new.
    const bool recent =
        event.event.time_us >= row.last_time_us &&
        static_cast<double>(event.event.time_us - row.last_time_us) * 1e-6 <= config_.window_s;
    if (recent && sameKind(row.first, event)) {
      row.last_time_us = event.event.time_us;
      ++row.count;
      return {n - 1 - k, false, false};
    }
  }
  rows_.push_back({event, event.event.time_us, 1});
  Change c{rows_.size() - 1, true, false};
  if (rows_.size() > config_.max_rows) {
    rows_.pop_front();
    c.dropped_front = true;
    c.row = rows_.size() - 1;
  }
  return c;
}

}  // namespace pingpose::gs
