// The plot workspace's Qt-free model: the field catalogue covers every numeric field of the
// state and autopilot messages, derived yaw fields, layouts (edits, YAML round trip, errors
// naming file and key), the event log's folding, the log catalogue, overlays and the replay's
// session <-> agent time mapping.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "pingpose/common/transforms.hpp"
#include "pingpose/gs/event_fold.hpp"
#include "pingpose/gs/log_catalog.hpp"
#include "pingpose/gs/plot_fields.hpp"
#include "pingpose/gs/plot_layout.hpp"
#include "pingpose/gs/session.hpp"
#include "pingpose/session/format.hpp"
#include "pingpose/session/synthetic.hpp"
#include "temp_dir.hpp"

namespace pingpose::gs {
namespace {

// Every plottable leaf of a message's field list, as "a.b.c" (pingpose-ctl's JSON keys).
struct LeafKeys : protocol::LeafWalk<LeafKeys> {
  std::vector<std::string> prefix;
  std::vector<std::string> keys;
  std::string join(const char* last) const {
    std::string k;
    for (const auto& p : prefix) k += p + ".";
    return k + last;
  }
  void time(const protocol::Field&, const std::uint64_t&) {}
  template <class E>
  void enumeration(const protocol::Field& f, const E&, int) {
    keys.push_back(join(f.key));
  }
  void flag(const protocol::Field& f, const bool&) { keys.push_back(join(f.key)); }
  void number(const protocol::Field& f, const double&) { keys.push_back(join(f.key)); }
  template <class T>
  void integer(const protocol::Field& f, const T&) {
    keys.push_back(join(f.key));
  }
  template <class A, class C>
  void vector(const protocol::Field& f, const A&, const C& components) {
    for (const char* c : components) keys.push_back(join((std::string(f.key) + "." + c).c_str()));
  }
  template <class M, class R, class C>
  void matrix(const protocol::Field& f, const M&, const R& rows, const C& columns) {
    for (const char* r : rows)
      for (const char* c : columns)
        keys.push_back(join((std::string(f.key) + "." + r + "." + c).c_str()));
  }
  template <class Fn>
  void group(const protocol::Field& f, Fn&& fn) {
    prefix.push_back(f.key);
    fn(*this);
    prefix.pop_back();
  }
  template <class T>
  void object(const protocol::Field& f, const T& member) {
    prefix.push_back(f.key);
    visitFields(*this, member);
    prefix.pop_back();
  }
  template <class A, class I, class U, class Fn>
  void indexed(const protocol::Field& f, const A& a, const I& names, const U&, Fn&& fn) {
    prefix.push_back(f.key);
    for (std::size_t i = 0; i < a.size(); ++i) {
      prefix.push_back(names[i]);
      fn(*this, a[i]);
      prefix.pop_back();
    }
    prefix.pop_back();
  }
  template <class T, class Fn>
  void optional(const protocol::Field& f, const std::optional<T>&, Fn&& fn) {
    prefix.push_back(f.key);
    const T present{};
    fn(*this, present);
    prefix.pop_back();
  }
  void text(const protocol::Field&, const std::string&) {}  // not a number to plot
  void padding(int) {}
  template <class T>
  void count(const protocol::Field&, const std::vector<T>&) {}
};

TEST(PlotFields, EveryNumericFieldOfTheStateAndAutopilotMessagesIsOffered) {
  LeafKeys state;
  const protocol::StateMessage s{};
  visitFields(state, s);
  LeafKeys autopilot;
  autopilot.prefix = {"autopilot"};
  const protocol::AutopilotStatus a{};
  visitFields(autopilot, a);
  ASSERT_EQ(state.keys.size(), 56u);  // a new field fails here until it is offered
  ASSERT_EQ(autopilot.keys.size(), 7u);
  for (const auto* list : {&state.keys, &autopilot.keys})
    for (const std::string& key : *list) EXPECT_NE(findPlotField(key), nullptr) << key;
  std::set<std::string> unique;
  for (const PlotField& f : plotFields()) EXPECT_TRUE(unique.insert(f.key).second) << f.key;
}

TEST(PlotFields, ValuesComeFromTheirStoreSeriesInDisplayUnits) {
  protocol::StateMessage s;
  s.time_us = 1'000'000;
  s.pose_valid = s.markers_valid = true;
  s.markers_px = {{{100, 50}, {120, 60}, {140, 50}, {150, 80}}};
  s.timing = {30, 1, 2, 40};
  s.rpy_rad = {0.1, 0.2, 0.3};
  s.pid[2] = {0.5, 0.0, 0.0, 0.5};
  protocol::AutopilotStatus ap;
  ap.battery_voltage_v = 15.5;
  ap.armed = true;
  TelemetryStore store;
  store.setAutopilot(ap);
  store.add(s);
  auto shown = [&store](const char* key) {
    const PlotField* f = findPlotField(key);
    EXPECT_NE(f, nullptr) << key;
    return f ? store.value(f->series, 0) * f->scale : NAN;
  };
  EXPECT_FLOAT_EQ(shown("markers_px.S.v"), 80);
  EXPECT_FLOAT_EQ(shown("markers_px.L.u"), 100);
  EXPECT_FLOAT_EQ(shown("timing_us.detect"), 30);
  EXPECT_NEAR(shown("rpy.pitch"), 0.2 * 180 / kPi, 1e-4);
  EXPECT_NEAR(shown("pid.yaw.p"), 0.5 * 180 / kPi, 1e-4);
  EXPECT_FLOAT_EQ(shown("autopilot.battery_voltage"), 15.5);
  EXPECT_FLOAT_EQ(shown("autopilot.armed"), 1);
  store.setAutopilot(std::nullopt);
  s.time_us += 16667;
  store.add(s);
  EXPECT_TRUE(std::isnan(store.value(Series::kApBatteryV, 1)));
}

protocol::StateMessage yawState(std::uint64_t i, double yaw, double setpoint_yaw) {
  protocol::StateMessage s;
  s.time_us = 1'000'000 + i * 16667;
  s.pose_valid = true;
  s.rpy_rad = {0, 0, wrapAngle(yaw)};
  s.setpoint_yaw_rad = wrapAngle(setpoint_yaw);
  s.truth = protocol::StateMessage::Truth{{0, 0, 0}, {0, 0, wrapAngle(yaw + 0.01)}};
  return s;
}

// At the default heading of 180 deg the wrapped yaw jumps between +-180: a band. Unwrapped
// it is a line of the noise's width, and the set-point and truth lie on its branch.
TEST(YawUnwrap, HeadingAround180IsALineNotABand) {
  TelemetryStore store;
  for (std::uint64_t i = 0; i < 600; ++i)
    store.add(yawState(i, kPi + 0.02 * std::sin(0.7 * static_cast<double>(i)), kPi));
  float raw_lo = 1e9f, raw_hi = -1e9f, lo = 1e9f, hi = -1e9f;
  for (std::size_t i = 0; i < store.size(); ++i) {
    raw_lo = std::min(raw_lo, store.value(Series::kYaw, i));
    raw_hi = std::max(raw_hi, store.value(Series::kYaw, i));
    lo = std::min(lo, store.value(Series::kYawUnwrapped, i));
    hi = std::max(hi, store.value(Series::kYawUnwrapped, i));
    EXPECT_NEAR(store.value(Series::kSetpointYawUnwrapped, i),
                store.value(Series::kYawUnwrapped, i), 0.021);
    EXPECT_NEAR(store.value(Series::kTruthYawUnwrapped, i) - store.value(Series::kYawUnwrapped, i),
                0.01, 1e-4);
    EXPECT_LT(std::abs(store.value(Series::kYawError, i)), 0.021);
  }
  EXPECT_GT(raw_hi - raw_lo, 6.0f);  // today's band
  EXPECT_LT(hi - lo, 0.041f);
}

TEST(YawUnwrap, TurnsAccumulateAndGapsKeepTheBranch) {
  TelemetryStore store;
  std::uint64_t i = 0;
  for (; i < 400; ++i) store.add(yawState(i, 0.05 * static_cast<double>(i), 0));
  EXPECT_NEAR(store.value(Series::kYawUnwrapped, store.size() - 1), 0.05 * 399, 1e-3);
  auto lost = yawState(i++, 0, 0);
  lost.pose_valid = false;
  store.add(lost);
  EXPECT_TRUE(std::isnan(store.value(Series::kYawUnwrapped, store.size() - 1)));
  store.add(yawState(i++, 0.05 * 401, 0));
  EXPECT_NEAR(store.value(Series::kYawUnwrapped, store.size() - 1), 0.05 * 401, 1e-3);
}

TEST(PlotLayoutModel, AddSplitRemoveAndDropFields) {
  PlotLayout l;
  const PlotIndex a = appendPlot(l, PlotKind::kTime);
  EXPECT_TRUE(addField(l, a, "position.x"));
  EXPECT_TRUE(addField(l, a, "position.x"));  // once only
  EXPECT_FALSE(addField(l, a, "no.such.field"));
  EXPECT_EQ(l.at(a)->fields, std::vector<std::string>{"position.x"});
  const auto right = splitPlot(l, a, SplitDirection::kRight);
  ASSERT_TRUE(right);
  EXPECT_EQ(*right, (PlotIndex{0, 1}));
  const auto below = splitPlot(l, a, SplitDirection::kBelow);
  ASSERT_TRUE(below);
  EXPECT_EQ(*below, (PlotIndex{1, 0}));
  EXPECT_EQ(l.plotCount(), 3);
  const PlotIndex xy = appendPlot(l, PlotKind::kXY);
  EXPECT_TRUE(addField(l, xy, "position.x"));  // the first field is x
  EXPECT_TRUE(addField(l, xy, "position.y"));
  EXPECT_EQ(l.at(xy)->x, "position.x");
  EXPECT_EQ(l.at(xy)->fields, std::vector<std::string>{"position.y"});
  EXPECT_EQ(l.indexOf(3), xy);
  EXPECT_FALSE(l.indexOf(4));
  EXPECT_TRUE(removePlot(l, *below));
  EXPECT_EQ(l.rows.size(), 2u);  // the emptied row went with it
  EXPECT_FALSE(removePlot(l, {5, 0}));
  EXPECT_TRUE(removeField(l, {0, 0}, "position.x"));
  EXPECT_TRUE(l.at({0, 0})->fields.empty());
}

TEST(PlotLayoutModel, SavedLayoutLoadsAsItWas) {
  test_support::TempDir dir("plotlayout");
  PlotLayout l = defaultPlotLayout();
  l.window_s = 600;
  splitPlot(l, {0, 1}, SplitDirection::kRight);
  addField(l, {0, 2}, "pid.thrust.output");
  const std::string path = dir.file("layout.yaml");
  ASSERT_FALSE(savePlotLayout(path, l));
  auto back = loadPlotLayout(path);
  ASSERT_TRUE(back) << back.error();
  EXPECT_EQ(back.value(), l);
  EXPECT_EQ(parsePlotLayout(serializePlotLayout(l), "text").value(), l);
}

TEST(PlotLayoutModel, BadLayoutsAreRefusedNamingFileAndKey) {
  auto error = [](const std::string& yaml) {
    auto r = parsePlotLayout(yaml, "my.yaml");
    EXPECT_FALSE(r);
    return r ? std::string() : r.error();
  };
  const std::string head = "format: pingpose-plot-layout\nversion: 1\n";
  EXPECT_EQ(error(head + "rows:\n  - - kind: time\n      fields: [position.x, bogus]\n"),
            "my.yaml: rows[0][0].fields[1]: unknown field 'bogus'");
  EXPECT_EQ(error(head + "rows:\n  - - kind: polar\n"),
            "my.yaml: rows[0][0].kind: 'polar' is not time or xy");
  EXPECT_EQ(error(head + "colour: red\nrows: []\n"), "my.yaml: unknown key 'colour'");
  EXPECT_EQ(error("format: other\nversion: 1\nrows: []\n"),
            "my.yaml: format: must be 'pingpose-plot-layout'");
  EXPECT_EQ(error(head + "rows:\n  - []\n"), "my.yaml: rows[0]: must be a non-empty list of plots");
  EXPECT_EQ(error(head + "rows:\n  - - kind: time\n      x: position.x\n"),
            "my.yaml: rows[0][0].x: only an xy plot has an x field");
  EXPECT_EQ(error("[unclosed"), error("[unclosed"));
  EXPECT_NE(error("[unclosed").find("my.yaml: not YAML"), std::string::npos);
  auto missing = loadPlotLayout("/nonexistent/dir/l.yaml");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error(), "/nonexistent/dir/l.yaml: cannot be read");
}

LoggedEvent event(double t_s, const char* text,
                  protocol::Severity severity = protocol::Severity::kInfo, bool local = false) {
  return {{static_cast<std::uint64_t>(t_s * 1e6), severity, text}, local, false};
}

// About 45 pattern lost / found pairs in 4 minutes on the ground: two rows, not ninety.
TEST(EventFold, FlickeringPatternIsTwoRowsWithCounts) {
  EventFolder folder;
  for (int k = 0; k < 45; ++k) {
    folder.add(event(10 + 5.3 * k, "pattern lost", protocol::Severity::kWarning));
    folder.add(event(11 + 5.3 * k, "pattern found"));
  }
  ASSERT_EQ(folder.rows().size(), 2u);
  EXPECT_EQ(folder.rows()[0].first.event.text, "pattern lost");
  EXPECT_EQ(folder.rows()[0].count, 45u);
  EXPECT_EQ(folder.rows()[1].count, 45u);
  EXPECT_EQ(folder.rows()[0].first.event.time_us, 10'000'000u);
  EXPECT_NEAR(static_cast<double>(folder.rows()[1].last_time_us) * 1e-6, 11 + 5.3 * 44, 1e-6);
}

TEST(EventFold, DuplicateRejectionsFoldOtherEventsDoNot) {
  EventFolder folder;
  const char* rejected = "set_setpoint rejected: z_m = 7.5 outside [0, 3]";
  auto c1 = folder.add(event(1, rejected, protocol::Severity::kWarning, true));
  auto c2 = folder.add(event(2, rejected, protocol::Severity::kWarning, true));
  EXPECT_TRUE(c1.added);
  EXPECT_FALSE(c2.added);
  EXPECT_EQ(c2.row, 0u);
  // Same text from the agent (not gs), another severity, too late, or three rows back: new.
  EXPECT_TRUE(folder.add(event(3, rejected, protocol::Severity::kWarning, false)).added);
  EXPECT_TRUE(folder.add(event(4, rejected, protocol::Severity::kError, true)).added);
  EXPECT_TRUE(folder.add(event(5, "armed")).added);
  EXPECT_TRUE(folder.add(event(6, rejected, protocol::Severity::kWarning, true)).added);
  EXPECT_TRUE(folder.add(event(200, "armed")).added);
  EXPECT_EQ(folder.rows().size(), 6u);
  EXPECT_EQ(folder.rows()[0].count, 2u);
  // An agent restart: its clock starts again, and the repeat is not folded into the past.
  EXPECT_TRUE(folder.add(event(1, "armed")).added);
}

TEST(EventFold, OldestRowsGoBeyondTheLimit) {
  EventFolder folder({.lookback = 2, .window_s = 60, .max_rows = 3});
  for (int k = 0; k < 3; ++k) folder.add(event(k, std::to_string(k).c_str()));
  auto c = folder.add(event(4, "new"));
  EXPECT_TRUE(c.added);
  EXPECT_TRUE(c.dropped_front);
  EXPECT_EQ(c.row, 2u);
  EXPECT_EQ(folder.rows().front().first.event.text, "1");
}

TEST(SessionCommandMarks, CommandsAreMarkedAtTheAgentTimeTheyWereSent) {
  GroundSession gs;
  protocol::StateMessage s;
  s.time_us = 12'500'000;
  gs.ingest(s);
  CommandUpdate u;
  u.ticket = 7;
  u.kind = protocol::CommandKind::kTakeOff;
  u.description = "take_off 0.80 m";
  gs.ingest(u);
  u.phase = CommandUpdate::Phase::kAck;
  gs.ingest(u);
  ASSERT_EQ(gs.commandMarks().size(), 1u);
  EXPECT_DOUBLE_EQ(gs.commandMarks()[0].agent_time_s, 12.5);
  EXPECT_EQ(gs.commandMarks()[0].text, "take_off 0.80 m");
}

class LogFiles : public ::testing::Test {
 protected:
  // A synthetic session: one flight (take-off at 10 % of it), one note, agent time = session
  // time + 5 s.
  std::string write(const std::string& name, double duration_s, bool ground_station,
                    std::uint64_t seed = 1) {
    const std::string path = dir_.file(name);
    session::SessionWriterConfig wc;
    wc.background_flush = false;
    wc.sync_on_close = false;
    auto writer = session::SessionWriter::create(path, wc);
    EXPECT_TRUE(writer) << writer.error();
    session::SyntheticSessionConfig sc;
    sc.duration_s = duration_s;
    sc.thumbnail_rate_hz = 0;
    sc.as_datagrams = ground_station;
    sc.seed = seed;
    auto counts = session::writeSyntheticSession(*writer.value(), sc);
    EXPECT_TRUE(counts) << counts.error();
    writer.value()->close();
    return path;
  }
  test_support::TempDir dir_{"logcatalog"};
};

TEST_F(LogFiles, BrowserListsDateDurationFlightsAndNotesNewestFirst) {
  const std::string gs = write("gs-a.ppsession", 20, true);
  const std::string onboard = write("agent-b.ppsession", 12, false);
  {
    std::ofstream broken(dir_.file("broken.ppsession"));
    broken << "not a session";
  }
  std::ofstream(dir_.file("other.txt")) << "ignored";
  const auto logs = scanLogs({dir_.path().string(), "/nonexistent/pingpose"});
  ASSERT_EQ(logs.size(), 3u);
  const LogEntry* a = nullptr;
  const LogEntry* b = nullptr;
  for (const auto& e : logs) {
    if (e.path == gs) a = &e;
    if (e.path == onboard) b = &e;
  }
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->role, "ground_station");
  EXPECT_EQ(b->role, "onboard");
  EXPECT_NEAR(a->duration_s, 20, 0.1);
  EXPECT_NEAR(b->duration_s, 12, 0.1);
  EXPECT_EQ(a->flights, 1);
  EXPECT_EQ(b->flights, 1);
  ASSERT_EQ(a->notes.size(), 1u);
  EXPECT_EQ(a->notes[0], "gust from the door, \"strong\", x drifts");
  EXPECT_EQ(a->states, 1200u);
  EXPECT_TRUE(a->error.empty());
  EXPECT_GT(b->started_unix_us, a->started_unix_us);  // written later: listed first
  EXPECT_EQ(logs[0].path, onboard);
  const LogEntry& bad = logs[2];
  EXPECT_EQ(bad.path, dir_.file("broken.ppsession"));
  EXPECT_FALSE(bad.error.empty());
  EXPECT_EQ(formatUtc(0), "1970-01-01 00:00:00 UTC");
}

// Where the agent writes its onboard logs and the browser looks for them.
TEST(LogFolders, OnboardLogsFollowXdgStateHomeThenHome) {
  const char* xdg = std::getenv("XDG_STATE_HOME");
  const std::string saved_xdg = xdg ? xdg : "";
  const char* home = std::getenv("HOME");
  const std::string saved_home = home ? home : "";
  ::setenv("XDG_STATE_HOME", "/srv/state", 1);
  EXPECT_EQ(session::defaultOnboardLogFolder(), "/srv/state/pingpose/logs");
  ::unsetenv("XDG_STATE_HOME");
  ::setenv("HOME", "/home/pilot", 1);
  EXPECT_EQ(session::defaultOnboardLogFolder(), "/home/pilot/.local/state/pingpose/logs");
  if (xdg) ::setenv("XDG_STATE_HOME", saved_xdg.c_str(), 1);
  if (home)
    ::setenv("HOME", saved_home.c_str(), 1);
  else
    ::unsetenv("HOME");
}

TEST_F(LogFiles, OverlayIsAlignedAtTheFirstTakeOff) {
  const std::string path = write("gs-a.ppsession", 20, true);
  auto run = loadOverlay(path);
  ASSERT_TRUE(run) << run.error();
  EXPECT_EQ(run.value()->store.size(), 1200u);
  EXPECT_NEAR(run.value()->align_s, 5 + 0.10 * 20, 1.0 / 60);  // agent time of the take-off
  EXPECT_EQ(run.value()->label, "gs-a.ppsession");
  auto missing = loadOverlay(dir_.file("none.ppsession"));
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().rfind(dir_.file("none.ppsession"), 0), 0u);
}

TEST_F(LogFiles, AgentTimeAndSessionTimeMapBothWays) {
  const std::string path = write("gs-a.ppsession", 10, true);
  auto reader = session::SessionReader::open(path);
  ASSERT_TRUE(reader);
  AgentTimeline timeline(*reader.value());
  ASSERT_FALSE(timeline.empty());
  EXPECT_NEAR(*timeline.agentSecondsAt(3'000'000), 8.0, 1.0 / 60);
  const auto back = timeline.sessionUsAt(8.0, 0);
  ASSERT_TRUE(back);
  EXPECT_NEAR(static_cast<double>(*back) * 1e-6, 3.0, 1.0 / 60);
  EXPECT_NEAR(static_cast<double>(*timeline.sessionUsAt(1e9, 0)) * 1e-6, 10, 0.05);  // clamped
}

}  // namespace
}  // namespace pingpose::gs
