#include "pingpose/gs/log_catalog.hpp"

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <system_error>

namespace pingpose::gs {

namespace {

std::optional<protocol::StateMessage> stateAt(const session::SessionReader& r, std::size_t i) {
  auto item = r.item(i);
  if (!item) return std::nullopt;
  if (const auto* s = std::get_if<protocol::StateMessage>(&item->value)) return *s;
  return std::nullopt;
}

}  // namespace

LogEntry describeLog(const std::string& path) {
  LogEntry e;
  e.path = path;
  std::error_code ec;
  e.bytes = std::filesystem::file_size(path, ec);
  auto opened = session::SessionReader::open(path);
  if (!opened) {
    e.error = opened.error();
    return e;
  }
  const session::SessionReader& r = *opened.value();
  e.started_unix_us = r.header().created_unix_us;
  e.duration_s = static_cast<double>(r.endUs() - r.startUs()) * 1e-6;
  e.damaged = r.issues().size();
  const auto& meta = r.metadata();
  const auto role = meta.find("role");
  e.role = role != meta.end() ? role->second : r.header().writer_name;
  e.events = r.countOf(session::ItemKind::kEvent);
  const auto& states = r.itemsOf(session::ItemKind::kState);
  e.states = states.size();
  std::optional<FlightState> previous;
  for (std::size_t i : states) {
    const auto s = stateAt(r, i);
    if (!s) continue;
    if (s->flight_state == FlightState::kTakingOff && previous != FlightState::kTakingOff)
      ++e.flights;
    previous = s->flight_state;
  }
  for (std::size_t i : r.itemsOf(session::ItemKind::kNote)) {
    auto item = r.item(i);
    if (!item) continue;
    if (const auto* n = std::get_if<session::Note>(&item->value)) e.notes.push_back(n->text);
  }
  return e;
}

std::vector<LogEntry> scanLogs(const std::vector<std::string>& folders) {
  std::vector<LogEntry> out;
  std::vector<std::string> seen;
  for (const std::string& folder : folders) {
    std::error_code ec;
    const std::filesystem::path dir(folder);
    if (!std::filesystem::is_directory(dir, ec)) continue;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
      if (!entry.is_regular_file(ec) || entry.path().extension() != ".ppsession") continue;
      const std::string canonical = std::filesystem::weakly_canonical(entry.path(), ec).string();
      if (std::find(seen.begin(), seen.end(), canonical) != seen.end()) continue;
      seen.push_back(canonical);
      out.push_back(describeLog(entry.path().string()));
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const LogEntry& a, const LogEntry& b) {
    return a.started_unix_us != b.started_unix_us ? a.started_unix_us > b.started_unix_us
                                                  : a.path < b.path;
  });
  return out;
}

std::string formatUtc(std::int64_t unix_us) {
  const std::time_t t = static_cast<std::time_t>(unix_us / 1000000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[40];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return text;
}

std::optional<double> alignmentTime(const TelemetryStore& store) {
  if (store.empty()) return std::nullopt;
  const float taking_off = static_cast<float>(FlightState::kTakingOff);
  for (std::size_t i = 0; i < store.size(); ++i)
    if (store.value(Series::kFlightState, i) == taking_off) return store.time(i);
  return store.firstTime();
}

Result<std::shared_ptr<const OverlayRun>> loadOverlay(const std::string& path) {
  using R = Result<std::shared_ptr<const OverlayRun>>;
  auto opened = session::SessionReader::open(path);
  if (!opened) return R::failure(path + ": " + opened.error());
  const session::SessionReader& r = *opened.value();
  auto run = std::make_shared<OverlayRun>();
  run->path = path;
  run->label = std::filesystem::path(path).filename().string();
  for (std::size_t i = 0; i < r.itemCount(); ++i) {
    const auto kind = r.itemKind(i);
    if (kind != session::ItemKind::kState && kind != session::ItemKind::kAutopilot) continue;
    auto item = r.item(i);
    if (!item) continue;
    if (const auto* s = std::get_if<protocol::StateMessage>(&item->value))
      run->store.add(*s);
    else if (const auto* a = std::get_if<protocol::AutopilotStatus>(&item->value))
      run->store.setAutopilot(*a);
  }
  if (run->store.empty()) return R::failure(path + ": no state messages to compare");
  run->align_s = *alignmentTime(run->store);
  return std::shared_ptr<const OverlayRun>(std::move(run));
}

AgentTimeline::AgentTimeline(const session::SessionReader& reader) {
  const auto& states = reader.itemsOf(session::ItemKind::kState);
  points_.reserve(states.size());
  for (std::size_t i : states) {
    const auto s = stateAt(reader, i);
    if (!s) continue;
    const double agent_s = static_cast<double>(s->time_us) * 1e-6;
    if (points_.empty() || !(agent_s > points_.back().agent_s)) segments_.push_back(points_.size());
    points_.push_back({reader.itemTimeUs(i), agent_s});
  }
}

std::optional<double> AgentTimeline::agentSecondsAt(std::uint64_t session_us) const {
  if (points_.empty()) return std::nullopt;
  auto it = std::upper_bound(points_.begin(), points_.end(), session_us,
                             [](std::uint64_t t, const Point& p) { return t < p.session_us; });
  if (it == points_.begin()) return points_.front().agent_s;
  return std::prev(it)->agent_s;
}

std::optional<std::uint64_t> AgentTimeline::sessionUsAt(double agent_s,
                                                        std::uint64_t near_us) const {
  if (points_.empty()) return std::nullopt;
  // The agent run playing at near_us: the last segment starting at or before it.
  std::size_t seg = 0;
  for (std::size_t k = 0; k < segments_.size(); ++k)
    if (points_[segments_[k]].session_us <= near_us) seg = k;
  const auto first = points_.begin() + static_cast<std::ptrdiff_t>(segments_[seg]);
  const auto last = seg + 1 < segments_.size()
                        ? points_.begin() + static_cast<std::ptrdiff_t>(segments_[seg + 1])
                        : points_.end();
  auto it = std::lower_bound(first, last, agent_s,
                             [](const Point& p, double t) { return p.agent_s < t; });
  if (it == last) --it;
  return it->session_us;
}

}  // namespace pingpose::gs
