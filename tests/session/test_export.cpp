// Exports of synthetic sessions: CSV read back and compared numerically with the reader's
// items, MCAP opened by the official TypeScript reader (scripts/mcap-check) with the message
// counts per topic the session holds, the report's tables, and cancellation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "pingpose/session/export.hpp"
#include "temp_dir.hpp"
#include "test_helpers.hpp"

namespace pingpose::session {
namespace {

namespace pp = pingpose::protocol;
using test::TempDir;

// A small CSV parser (quoted cells with doubled quotes and line breaks).
std::vector<std::vector<std::string>> readCsv(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  std::vector<std::vector<std::string>> rows(1);
  std::string cell;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      rows.back().push_back(cell);
      cell.clear();
    } else if (c == '\n') {
      rows.back().push_back(cell);
      cell.clear();
      rows.emplace_back();
    } else {
      cell += c;
    }
  }
  rows.pop_back();  // after the final newline
  return rows;
}

double number(const std::string& s) {
  return s.empty() ? NAN : std::stod(s);
}

std::string run(const std::string& command, int* status) {
  return test_support::runCommand(command, status);
}

class ExportTest : public ::testing::TestWithParam<bool> {};

TEST_P(ExportTest, CsvRoundTripsEveryStream) {
  TempDir dir;
  SyntheticSessionConfig config;
  config.duration_s = 20;
  config.as_datagrams = GetParam();
  config.with_autopilot = true;
  const auto counts = test::writeSynthetic(dir.file("s.ppsession"), config);
  auto r = SessionReader::open(dir.file("s.ppsession"));
  ASSERT_TRUE(r.ok()) << r.error();
  const auto& session = *r.value();
  ASSERT_TRUE(session.clean());
  EXPECT_EQ(session.countOf(ItemKind::kState), counts.states);
  EXPECT_EQ(session.countOf(ItemKind::kThumbnail), counts.thumbnails);

  std::vector<double> seen;
  ExportControl control;
  control.on_progress = [&](double f) { seen.push_back(f); };
  auto stats = exportCsv(session, dir.file("csv"), control);
  ASSERT_TRUE(stats.ok()) << stats.error();
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back(), 1.0);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));

  const auto rows = readCsv(dir.file("csv/state.csv"));
  ASSERT_EQ(rows.size(), counts.states + 1);
  const auto& h = rows[0];
  EXPECT_EQ(h[0], "t_s");
  auto col = [&](const std::string& name) {
    auto it = std::find(h.begin(), h.end(), name);
    EXPECT_NE(it, h.end()) << name;
    return static_cast<std::size_t>(it - h.begin());
  };
  const auto& ids = session.itemsOf(ItemKind::kState);
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const auto& row = rows[k + 1];
    ASSERT_EQ(row.size(), h.size());
    const auto it = session.item(ids[k]);
    const auto& s = std::get<pp::StateMessage>(it->value);
    // Shortest round-trip text: the numbers come back bit for bit.
    EXPECT_EQ(number(row[col("t_s")]), static_cast<double>(it->time_us) * 1e-6);
    EXPECT_EQ(number(row[col("agent_t_s")]), static_cast<double>(s.time_us) * 1e-6);
    EXPECT_EQ(row[col("flight_state")], pp::toString(s.flight_state));
    EXPECT_EQ(number(row[col("x_m")]), s.position_m[0]);
    EXPECT_EQ(number(row[col("z_m")]), s.position_m[2]);
    EXPECT_EQ(number(row[col("yaw_rad")]), s.rpy_rad[2]);
    EXPECT_EQ(number(row[col("marker_S_v_px")]), s.markers_px[3][1]);
    EXPECT_EQ(number(row[col("setpoint_yaw_rad")]), s.setpoint_yaw_rad);
    EXPECT_EQ(number(row[col("pid_thrust_out_n")]), s.pid[3].output);
    EXPECT_EQ(number(row[col("cmd_thrust_n")]), s.command.thrust_n);
    EXPECT_EQ(number(row[col("total_us")]), s.timing.total_us);
    ASSERT_TRUE(s.truth.has_value());
    EXPECT_EQ(number(row[col("truth_valid")]), 1);
    EXPECT_EQ(number(row[col("truth_y_m")]), s.truth->position_m[1]);
    EXPECT_EQ(number(row[col("truth_pitch_rad")]), s.truth->rpy_rad[1]);
  }
  EXPECT_EQ(readCsv(dir.file("csv/events.csv")).size(), counts.events + 1);
  EXPECT_EQ(readCsv(dir.file("csv/commands.csv")).size(), counts.commands + 1);
  EXPECT_EQ(readCsv(dir.file("csv/acks.csv")).size(), counts.acks + counts.timeouts + 1);
  EXPECT_EQ(readCsv(dir.file("csv/gains.csv")).size(), counts.gains + 1);
  EXPECT_EQ(readCsv(dir.file("csv/heartbeats.csv")).size(), counts.heartbeats + 1);
  const auto notes = readCsv(dir.file("csv/notes.csv"));
  ASSERT_EQ(notes.size(), counts.notes + 1);
  EXPECT_EQ(notes[1][1], "gust from the door, \"strong\", x drifts");
  const auto thumbs = readCsv(dir.file("csv/thumbnails.csv"));
  ASSERT_EQ(thumbs.size(), counts.thumbnails + 1);
  EXPECT_EQ(thumbs[0], (std::vector<std::string>{"t_s", "agent_t_s", "width_px", "height_px",
                                                 "size_bytes", "file"}));
  const auto first =
      std::get<pp::Thumbnail>(session.item(session.itemsOf(ItemKind::kThumbnail)[0])->value);
  std::ifstream jpeg(dir.file("csv/" + thumbs[1][5]), std::ios::binary);
  std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(jpeg), {}};
  EXPECT_EQ(bytes, first.jpeg);
  EXPECT_EQ(stats.value().counts.at("state.csv"), counts.states);

  // The autopilot's status, one row per message, its field list's columns.
  const auto ap = readCsv(dir.file("csv/autopilot.csv"));
  ASSERT_GT(counts.autopilot, 20u);  // 1 Hz and the hand-over's changes
  ASSERT_EQ(ap.size(), counts.autopilot + 1);
  EXPECT_EQ(ap[0], (std::vector<std::string>{"t_s", "agent_t_s", "connected", "armed",
                                             "system_status", "landed_state", "custom_mode",
                                             "battery_voltage_v", "battery_remaining_pct",
                                             "autopilot", "mode", "phase", "link"}));
  const auto& ap_ids = session.itemsOf(ItemKind::kAutopilot);
  ASSERT_EQ(ap_ids.size(), counts.autopilot);
  bool saw_engaged = false;
  for (std::size_t k = 0; k < ap_ids.size(); ++k) {
    const auto it = session.item(ap_ids[k]);
    const auto& a = std::get<pp::AutopilotStatus>(it->value);
    const auto& row = ap[k + 1];
    ASSERT_EQ(row.size(), ap[0].size());
    EXPECT_EQ(number(row[0]), static_cast<double>(it->time_us) * 1e-6);
    EXPECT_EQ(number(row[1]), static_cast<double>(a.time_us) * 1e-6);
    EXPECT_EQ(row[3], a.armed ? "1" : "0");
    EXPECT_EQ(row[5], pp::toString(a.landed_state));
    EXPECT_EQ(number(row[6]), a.custom_mode);
    EXPECT_EQ(number(row[7]), a.battery_voltage_v);
    EXPECT_EQ(row[10], a.mode);
    EXPECT_EQ(row[12], "udp-listen:127.0.0.1:14540");
    saw_engaged = saw_engaged || (row[11] == "engaged" && row[10] == "OFFBOARD" && row[3] == "1");
  }
  EXPECT_TRUE(saw_engaged);
  EXPECT_EQ(stats.value().counts.at("autopilot.csv"), counts.autopilot);
}

TEST_P(ExportTest, McapOpensInTheOfficialReaderWithTheSessionsCounts) {
  TempDir dir;
  SyntheticSessionConfig config;
  config.duration_s = 30;
  config.as_datagrams = GetParam();
  config.with_autopilot = true;
  const auto counts = test::writeSynthetic(dir.file("s.ppsession"), config);
  auto r = SessionReader::open(dir.file("s.ppsession"));
  ASSERT_TRUE(r.ok());
  McapOptions options;
  options.chunk_bytes = 256 * 1024;  // several chunks
  auto stats = exportMcap(*r.value(), dir.file("s.mcap"), options);
  ASSERT_TRUE(stats.ok()) << stats.error();
  const auto& c = stats.value().counts;
  EXPECT_EQ(c.at("/pingpose/state"), counts.states);
  EXPECT_EQ(c.at("/pingpose/pose"), counts.states);  // every synthetic pose is valid
  EXPECT_EQ(c.at("/pingpose/truth/pose"), counts.states);
  EXPECT_EQ(c.at("/pingpose/camera"), counts.thumbnails);
  EXPECT_EQ(c.at("/pingpose/events"), counts.events);
  EXPECT_EQ(c.at("/pingpose/commands"), counts.commands);
  EXPECT_EQ(c.at("/pingpose/acks"), counts.acks + counts.timeouts);
  ASSERT_GT(counts.autopilot, 0u);
  EXPECT_EQ(c.at("/pingpose/autopilot"), counts.autopilot);

  const std::string check = PINGPOSE_MCAP_CHECK_DIR;
  int status = 0;
  const std::string install = run("bash '" + check + "/install.sh' 2>&1", &status);
  if (status != 0) {
    // No node/npm or no registry: this is a missing dependency, not a pass.
    FAIL() << "scripts/mcap-check/install.sh failed (needs nodejs and npm): " << install;
  }
  const std::string out =
      run("node '" + check + "/check.mjs' '" + dir.file("s.mcap") + "'", &status);
  ASSERT_EQ(status, 0) << out;
  // The checker prints one JSON object; compare "topic":count pairs textually.
  for (const auto& [topic, n] : c) {
    if (n == 0) continue;
    const std::string pair = "\"" + topic + "\":" + std::to_string(n);
    const auto topics_end = out.find("},\"schemas\"");
    const auto at = out.find(pair);
    EXPECT_TRUE(at != std::string::npos && at < topics_end) << pair << " not read back: " << out;
    EXPECT_NE(out.find(pair, topics_end), std::string::npos) << pair << " not in statistics";
  }
  EXPECT_NE(out.find("\"/pingpose/pose\":\"foxglove.PoseInFrame\""), std::string::npos);
  EXPECT_NE(out.find("\"/pingpose/camera\":\"foxglove.CompressedImage\""), std::string::npos);
  EXPECT_NE(out.find("\"/pingpose/autopilot\":\"pingpose.AutopilotStatus\""), std::string::npos)
      << out;
  EXPECT_NE(out.find("\"compression\":[\"zstd\"]"), std::string::npos);
  EXPECT_NE(out.find("\"jpeg_images\":" + std::to_string(counts.thumbnails)), std::string::npos);
  EXPECT_NE(out.find("\"out_of_order\":0"), std::string::npos);
  EXPECT_EQ(out.find("\"chunks\":1,"), std::string::npos) << "expected several chunks: " << out;
}

INSTANTIATE_TEST_SUITE_P(DatagramsAndMessages, ExportTest, ::testing::Bool());

TEST(Report, TablesOneToThreeFromTheSessionsPhases) {
  TempDir dir;
  SyntheticSessionConfig config;
  config.duration_s = 40;
  test::writeSynthetic(dir.file("s.ppsession"), config);
  auto r = SessionReader::open(dir.file("s.ppsession"));
  const std::string report = makeReport(*r.value());
  EXPECT_NE(report.find("## Table 1"), std::string::npos);
  EXPECT_NE(report.find("| | X | Y | Z | roll | pitch | yaw |"), std::string::npos) << report;
  EXPECT_NE(report.find("| | X | Y | Z | yaw |"), std::string::npos);
  EXPECT_NE(report.find("| | X | Y | yaw |"), std::string::npos);
  EXPECT_NE(report.find("Pose source: sim truth"), std::string::npos);
  EXPECT_NE(report.find("| hovering |"), std::string::npos);
  EXPECT_EQ(report.find("n/a"), std::string::npos) << report;

  // Table 1's mean |x error| equals the mean over the states of |estimate - truth|.
  double sum = 0;
  int n = 0;
  for (std::size_t i : r.value()->itemsOf(ItemKind::kState)) {
    const auto s = std::get<pp::StateMessage>(r.value()->item(i)->value);
    sum += std::abs(s.position_m[0] - s.truth->position_m[0]) * 100;
    ++n;
  }
  char expect[64];
  std::snprintf(expect, sizeof expect, "| mean | %.2f |", sum / n);
  EXPECT_NE(report.find(expect), std::string::npos) << expect << "\n" << report;

  // Without truth Table 1 is unavailable and Tables 2 and 3 use the estimate.
  config.with_truth = false;
  test::writeSynthetic(dir.file("hw.ppsession"), config);
  const std::string hw = makeReport(*SessionReader::open(dir.file("hw.ppsession")).value());
  EXPECT_NE(hw.find("no sim truth"), std::string::npos);
  EXPECT_NE(hw.find("Pose source: the estimate"), std::string::npos);
}

TEST(Export, CancelStopsAndRemovesTheOutput) {
  TempDir dir;
  SyntheticSessionConfig config;
  config.duration_s = 30;
  test::writeSynthetic(dir.file("s.ppsession"), config);
  auto r = SessionReader::open(dir.file("s.ppsession"));
  std::atomic<bool> cancel{false};
  ExportControl control;
  control.cancel = &cancel;
  control.on_progress = [&](double f) {
    if (f > 0.3) cancel = true;
  };
  auto m = exportMcap(*r.value(), dir.file("s.mcap"), {}, control);
  EXPECT_FALSE(m.ok());
  EXPECT_FALSE(std::filesystem::exists(dir.file("s.mcap")));
  cancel = false;
  auto c = exportCsv(*r.value(), dir.file("csv"), control);
  EXPECT_FALSE(c.ok());
  EXPECT_FALSE(std::filesystem::exists(dir.file("csv/state.csv")));
}

// Commands cross the wire as float32: the CSV and the MCAP print them as typed (1.3), not as
// the float's binary expansion (1.2999999523162842), and still read back to the same float.
TEST(Export, CommandsPrintAsTypedNotAsTheirFloatExpansion) {
  TempDir dir;
  {
    auto w = SessionWriter::create(dir.file("c.ppsession"), test::testWriterConfig());
    ASSERT_TRUE(w.ok()) << w.error();
    const auto f32 = [](double v) { return static_cast<double>(static_cast<float>(v)); };
    w.value()->writeCommand(
        1000, {7, pp::SetSetpointCmd{f32(1.3), f32(-0.1), f32(0.9), f32(3.14159265)}});
    w.value()->writeCommand(2000, {8, pp::TakeOffCmd{f32(0.8)}});
    pp::SimulatorCmd gust;
    gust.action = pp::SimAction::kGust;
    gust.speed_m_s = f32(1.3);
    gust.direction_rad = f32(1.5707963);
    gust.duration_s = f32(1.5);
    w.value()->writeCommand(3000, {9, gust});
    w.value()->close();
  }
  auto r = SessionReader::open(dir.file("c.ppsession"));
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_TRUE(exportCsv(*r.value(), dir.file("csv")).ok());
  const auto rows = readCsv(dir.file("csv/commands.csv"));
  ASSERT_EQ(rows.size(), 4u);
  const auto& h = rows[0];
  auto cell = [&](std::size_t row, const std::string& name) {
    const auto it = std::find(h.begin(), h.end(), name);
    EXPECT_NE(it, h.end()) << name;
    return rows[row][static_cast<std::size_t>(it - h.begin())];
  };
  EXPECT_EQ(cell(1, "x_m"), "1.3");
  EXPECT_EQ(cell(1, "y_m"), "-0.1");
  EXPECT_EQ(cell(1, "z_m"), "0.9");
  EXPECT_EQ(cell(1, "yaw_rad"), "3.1415927");
  EXPECT_EQ(static_cast<float>(number(cell(1, "yaw_rad"))), static_cast<float>(3.14159265));
  EXPECT_EQ(cell(2, "height_m"), "0.8");
  EXPECT_EQ(cell(3, "kind"), "simulator");
  EXPECT_EQ(cell(3, "sim_action"), "gust");
  EXPECT_EQ(cell(3, "speed_m_s"), "1.3");
  EXPECT_EQ(cell(3, "duration_s"), "1.5");
  EXPECT_EQ(cell(3, "x_m"), "");
  // The same numbers in the MCAP's JSON.
  ASSERT_TRUE(exportMcap(*r.value(), dir.file("c.mcap")).ok());
  std::ifstream f(dir.file("c.mcap"), std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_EQ(ss.str().find("1.2999999523162842"), std::string::npos);
}

// An existing output is refused, named, and left as it was; overwrite (--force) writes it.
TEST(Export, AnExistingOutputIsNotOverwrittenWithoutForce) {
  TempDir dir;
  SyntheticSessionConfig config;
  config.duration_s = 3;
  test::writeSynthetic(dir.file("s.ppsession"), config);
  auto r = SessionReader::open(dir.file("s.ppsession"));
  for (const char* name : {"s.mcap", "r.md"}) std::ofstream(dir.file(name)) << "keep me";
  std::filesystem::create_directories(dir.file("csv"));
  std::ofstream(dir.file("csv/state.csv")) << "keep me";
  auto m = exportMcap(*r.value(), dir.file("s.mcap"));
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error(), dir.file("s.mcap") + " exists: not overwritten");
  auto c = exportCsv(*r.value(), dir.file("csv"));
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().find(dir.file("csv")), std::string::npos) << c.error();
  EXPECT_FALSE(exportReport(*r.value(), dir.file("r.md")).ok());
  auto content = [&](const std::string& name) {
    std::ifstream f(dir.file(name));
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  };
  EXPECT_EQ(content("s.mcap"), "keep me");
  EXPECT_EQ(content("csv/state.csv"), "keep me");
  EXPECT_EQ(content("r.md"), "keep me");
  // An empty folder holds nothing to lose.
  std::filesystem::create_directories(dir.file("empty"));
  EXPECT_TRUE(exportCsv(*r.value(), dir.file("empty")).ok());

  int status = 0;
  const std::string tool = std::string(PINGPOSE_EXPORT_TOOL) + " '" + dir.file("s.ppsession") +
                           "' --csv '" + dir.file("csv") + "' --mcap '" + dir.file("s.mcap") +
                           "' --report '" + dir.file("r.md") + "'";
  const std::string refused = run(tool + " 2>&1", &status);
  EXPECT_EQ(WEXITSTATUS(status), 1) << refused;
  EXPECT_NE(refused.find(dir.file("s.mcap") + " exists: not overwritten (--force writes over it)"),
            std::string::npos)
      << refused;
  EXPECT_EQ(content("s.mcap"), "keep me");
  const std::string forced = run(tool + " --force 2>&1", &status);
  EXPECT_EQ(status, 0) << forced;
  EXPECT_NE(content("s.mcap"), "keep me");
  EXPECT_NE(content("csv/state.csv"), "keep me");
  EXPECT_NE(content("r.md").find("# Session report"), std::string::npos);
}

// Into a pipe or a file the progress is not redrawn with carriage returns.
TEST(PingposeExport, NoCarriageReturnsWhenTheOutputIsNotATerminal) {
  TempDir dir;
  SyntheticSessionConfig config;
  config.duration_s = 5;
  test::writeSynthetic(dir.file("s.ppsession"), config);
  int status = 0;
  const std::string out =
      run(std::string(PINGPOSE_EXPORT_TOOL) + " '" + dir.file("s.ppsession") + "' --csv '" +
              dir.file("csv") + "' --mcap '" + dir.file("s.mcap") + "' 2>&1 | cat",
          &status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_EQ(out.find('\r'), std::string::npos) << out;
  EXPECT_NE(out.find("csv: "), std::string::npos) << out;  // the summary lines stay
  EXPECT_NE(out.find("mcap: "), std::string::npos) << out;
}

// Table 3 never says "no landing" when the phase table lists one: a landing that did not
// end landed is named with what followed it.
TEST(Report, ALandingThatDidNotEndLandedIsNamedNotDenied) {
  TempDir dir;
  {
    auto w = SessionWriter::create(dir.file("l.ppsession"), test::testWriterConfig());
    ASSERT_TRUE(w.ok()) << w.error();
    std::uint64_t t = 0;
    auto states = [&](pp::FlightState f, int n) {
      for (int i = 0; i < n; ++i, t += 16667) {
        pp::StateMessage s;
        s.time_us = t;
        s.flight_state = f;
        s.pose_valid = true;
        w.value()->writeMessage(t, s);
      }
    };
    states(pp::FlightState::kHovering, 30);
    states(pp::FlightState::kLanding, 30);
    states(pp::FlightState::kCrashed, 10);
    states(pp::FlightState::kIdle, 10);
    states(pp::FlightState::kLanding, 20);  // the recording stops during this one
    w.value()->close();
  }
  const std::string report = makeReport(*SessionReader::open(dir.file("l.ppsession")).value());
  EXPECT_NE(report.find("| landing |"), std::string::npos) << report;
  EXPECT_EQ(report.find("no landing"), std::string::npos) << report;
  EXPECT_NE(report.find("2 landing phase(s), none ended landed"), std::string::npos) << report;
  EXPECT_NE(report.find("it ended crashed"), std::string::npos) << report;
  EXPECT_NE(report.find("the recording ends during it"), std::string::npos) << report;
}

TEST(PingposeExport, CommandLineWritesAllThreeOutputs) {
  TempDir dir;
  SyntheticSessionConfig config;
  config.duration_s = 10;
  test::writeSynthetic(dir.file("s.ppsession"), config);
  int status = 0;
  const std::string out =
      run(std::string(PINGPOSE_EXPORT_TOOL) + " '" + dir.file("s.ppsession") + "' --csv '" +
              dir.file("csv") + "' --mcap '" + dir.file("s.mcap") + "' --report '" +
              dir.file("r.md") + "' --quiet --info 2>&1",
          &status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_NE(out.find("state 600"), std::string::npos) << out;
  EXPECT_TRUE(std::filesystem::exists(dir.file("csv/state.csv")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("s.mcap")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("r.md")));
  run(std::string(PINGPOSE_EXPORT_TOOL) + " --bogus 2>&1", &status);
  EXPECT_EQ(WEXITSTATUS(status), 2);
  run(std::string(PINGPOSE_EXPORT_TOOL) + " '" + dir.file("missing") + "' 2>&1", &status);
  EXPECT_EQ(WEXITSTATUS(status), 1);
}

}  // namespace
}  // namespace pingpose::session
