// Ground-station targets: a replot of a 10-minute window of 60 Hz series <= 16 ms median (the
// fixed plots, and the plot workspace with 12 fields);
// RSS after a simulated 1-hour session (60 Hz state with truth, 10 Hz thumbnails, events)
// <= 300 MB. Runs offscreen (QT_QPA_PLATFORM=offscreen unless set).
#include <benchmark/benchmark.h>

#include <QApplication>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "pingpose/gs/session.hpp"
#include "plot_workspace.hpp"
#include "plots_view.hpp"

namespace {

using namespace pingpose;

protocol::StateMessage syntheticState(std::uint64_t i, std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, 0.01);
  const double t = static_cast<double>(i) / 60.0;
  protocol::StateMessage s;
  s.time_us = i * 16667;
  s.flight_state = protocol::FlightState::kHovering;
  s.pose_valid = s.markers_valid = true;
  s.confidence = 0.9 + 0.05 * std::sin(t);
  s.position_m = {1.6 + 0.05 * std::sin(0.3 * t) + noise(rng),
                  0.03 * std::sin(0.5 * t) + noise(rng),
                  0.8 + 0.02 * std::sin(0.7 * t) + noise(rng)};
  s.rpy_rad = {0.02 * std::sin(2 * t), 0.02 * std::cos(2 * t), 3.1 + 0.03 * std::sin(0.2 * t)};
  s.setpoint_position_m = {1.6, 0.0, 0.8};
  s.setpoint_yaw_rad = 3.14159;
  for (auto& p : s.pid) p = {noise(rng), 0.01, noise(rng), noise(rng)};
  s.truth = protocol::StateMessage::Truth{s.position_m, s.rpy_rad};
  return s;
}

// This thread's CPU time, ms: the replot's own cost, which other processes on the shared
// cores do not inflate the way they do the wall time.
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

double rssMb() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return -1;
}

// One frame of the live view: new samples arrived, the visible tab is redrawn. Arg 0: tab
// (0 position: 3 plots x 3 traces, 2 PID terms: 4 plots x 4 traces); arg 1: window, s.
void BM_Replot(benchmark::State& state) {
  const int tab = static_cast<int>(state.range(0));
  const double window_s = static_cast<double>(state.range(1));
  gs::TelemetryStore store;
  std::mt19937 rng(1);
  std::uint64_t i = 0;
  // 12 minutes of history, so the 10-minute window is full.
  for (; i < 12 * 60 * 60; ++i) store.add(syntheticState(i, rng));
  gs::ui::PlotsView view;
  view.resize(1000, 800);
  view.show();
  view.showTab(tab);
  view.setWindowSeconds(window_s);
  QApplication::processEvents();
  std::vector<double> ms, prep_ms, cpu_ms;
  for (auto _ : state) {
    for (int k = 0; k < 2; ++k) store.add(syntheticState(i++, rng));  // 2 samples per 30 fps frame
    const double c0 = threadCpuMs();
    const auto t0 = std::chrono::steady_clock::now();
    view.refresh(store, true);
    const auto t1 = std::chrono::steady_clock::now();
    view.replotNow();
    const auto t2 = std::chrono::steady_clock::now();
    cpu_ms.push_back(threadCpuMs() - c0);
    ms.push_back(std::chrono::duration<double, std::milli>(t2 - t0).count());
    prep_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  state.counters["median_ms"] = ms[ms.size() / 2];
  state.counters["p90_ms"] = ms[ms.size() * 9 / 10];
  std::sort(cpu_ms.begin(), cpu_ms.end());
  state.counters["cpu_median_ms"] = cpu_ms[cpu_ms.size() / 2];
  std::sort(prep_ms.begin(), prep_ms.end());
  state.counters["data_median_ms"] = prep_ms[prep_ms.size() / 2];
  state.counters["points_graph0"] = view.pointCount(0, 0);
}
BENCHMARK(BM_Replot)->Args({0, 600})->Args({2, 600})->Args({0, 0})->Iterations(120)->Unit(
    benchmark::kMillisecond);

// The same frame in the plot workspace with 12 plotted fields (4 plots x 3 in two rows), a
// 10-minute window, event and command marks; run beside BM_Replot for the ratio. Arg: window, s.
void BM_WorkspaceReplot(benchmark::State& state) {
  const double window_s = static_cast<double>(state.range(0));
  gs::GroundSession session;
  std::mt19937 rng(1);
  std::uint64_t i = 0;
  for (; i < 12 * 60 * 60; ++i) {
    session.ingest(syntheticState(i, rng));
    if (i % 300 == 0)
      session.ingest(protocol::Event{i * 16667, protocol::Severity::kInfo, "pattern found"});
  }
  gs::PlotLayout layout;
  layout.window_s = window_s;
  layout.rows = {
      {{gs::PlotKind::kTime, "", {"position.x", "setpoint.position.x", "truth.position.x"}},
       {gs::PlotKind::kTime, "", {"position.y", "setpoint.position.y", "truth.position.y"}}},
      {{gs::PlotKind::kTime, "", {"position.z", "setpoint.position.z", "truth.position.z"}},
       {gs::PlotKind::kTime,
        "",
        {"derived.yaw_unwrapped", "derived.setpoint_yaw_unwrapped", "confidence"}}}};
  gs::ui::PlotWorkspace view;
  view.setPlotLayout(layout);
  view.resize(1230, 800);  // the plot area about as large as BM_Replot's 1000 x 800
  view.show();
  view.setCursorTime(600.0);
  QApplication::processEvents();
  std::vector<double> ms, prep_ms, cpu_ms;
  for (auto _ : state) {
    for (int k = 0; k < 2; ++k) session.ingest(syntheticState(i++, rng));
    const double c0 = threadCpuMs();
    const auto t0 = std::chrono::steady_clock::now();
    view.refresh(session, true);
    const auto t1 = std::chrono::steady_clock::now();
    view.replotNow();
    const auto t2 = std::chrono::steady_clock::now();
    cpu_ms.push_back(threadCpuMs() - c0);
    ms.push_back(std::chrono::duration<double, std::milli>(t2 - t0).count());
    prep_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  state.counters["median_ms"] = ms[ms.size() / 2];
  state.counters["p90_ms"] = ms[ms.size() * 9 / 10];
  std::sort(cpu_ms.begin(), cpu_ms.end());
  state.counters["cpu_median_ms"] = cpu_ms[cpu_ms.size() / 2];
  std::sort(prep_ms.begin(), prep_ms.end());
  state.counters["data_median_ms"] = prep_ms[prep_ms.size() / 2];
  state.counters["fields"] = 12;
  state.counters["marks_plot0"] = view.markerCount(0);
}
BENCHMARK(BM_WorkspaceReplot)->Arg(600)->Iterations(120)->Unit(benchmark::kMillisecond);

// Memory after a 1-hour session fed through the same path as live telemetry.
void BM_SessionMemory1h(benchmark::State& state) {
  for (auto _ : state) {
    const double rss_before = rssMb();
    gs::GroundSession session;
    std::mt19937 rng(2);
    std::vector<std::uint8_t> jpeg(5000);
    for (auto& b : jpeg) b = static_cast<std::uint8_t>(rng());
    std::vector<gs::TelemetryItem> batch;
    const std::uint64_t n = 3600 * 60;
    for (std::uint64_t i = 0; i < n; ++i) {
      batch.push_back(syntheticState(i, rng));
      if (i % 6 == 0) batch.push_back(protocol::Thumbnail{i * 16667, 160, 120, jpeg});
      if (i % 600 == 0)
        batch.push_back(protocol::Event{i * 16667, protocol::Severity::kInfo, "synthetic event"});
      if (batch.size() >= 64) {  // about one 30 fps frame's worth, as the GUI drains it
        session.ingest(batch);
        batch.clear();
      }
    }
    session.ingest(batch);
    const double rss_after = rssMb();
    state.counters["rss_mb"] = rss_after;
    state.counters["rss_growth_mb"] = rss_after - rss_before;
    state.counters["store_mb"] =
        static_cast<double>(session.store().memoryBytes()) / (1024.0 * 1024.0);
    state.counters["samples"] = static_cast<double>(session.store().size());
    benchmark::DoNotOptimize(session.store().lastTime());
  }
}
BENCHMARK(BM_SessionMemory1h)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
