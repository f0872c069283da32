#pragma once
// The paper's experiments (section 5) rerun on the simulator, with reports in the paper's
// table layout:
//   paper-hover   N autonomous flights: take-off, hover at W (1.6, 0, 0.8) yaw pi, landing;
//                 Table 2 (hover |error| vs the setpoint) and Table 3 (after landing).
//   paper-manual  a scripted pilot flies over the whole operating range (the pilot sees the
//                 truth, as a person would); Table 1 (|estimate - truth|).
//   pattern-loss  the pattern is covered for 2 s during the hover; the vehicle must land
//                 without a crash.
//   link-loss     the ground-station link goes silent during the hover; hold, then land.
#include <array>
#include <string>
#include <vector>

#include <optional>
#include <string_view>

#include "pingpose/agent/config.hpp"
#include "pingpose/agent/stats.hpp"
#include "pingpose/common/mean_std.hpp"
#include "pingpose/common/result.hpp"

namespace pingpose::agent {

// The paper's scenarios; their command-line names are toString()'s.
enum class Scenario { kPaperHover, kPaperManual, kPatternLoss, kLinkLoss };
const char* toString(Scenario scenario);  // "paper-hover", ...
// Empty for an unknown name.
std::optional<Scenario> scenarioFromString(std::string_view name);
// "paper-hover, paper-manual, pattern-loss, link-loss"
std::string scenarioNames();

struct ScenarioOptions {
  Scenario scenario = Scenario::kPaperHover;
  int flights = 10;
  std::uint64_t seed = 1;
  double hover_s = 60.0;  // paper-hover, pattern-loss and link-loss hover length
  bool realtime = false;  // pace to the wall clock instead of lockstep
};

using pingpose::MeanStd;  // common/mean_std.hpp: sample standard deviation (n - 1)

struct FlightReport {
  int index = 0;
  std::uint64_t seed = 0;
  bool completed = false;  // reached landed (or, for paper-manual, flew the whole script)
  bool crashed = false;
  std::string crash_reason;
  std::string failsafe;  // "", "pose_loss", "link_loss"
  double sim_time_s = 0;
  double wall_time_s = 0;
  // Table 2: |truth - setpoint| during the hover: x, y, z (m), yaw (rad).
  std::array<MeanStd, 4> hover;
  // Table 3: |truth - setpoint| after landing: x, y (m), yaw (rad).
  std::array<double, 3> landing{};
  // Table 1: |estimate - truth|: x, y, z (m), roll, pitch, yaw (rad).
  std::array<MeanStd, 6> estimate;
  double pose_found_fraction = 0;
  std::vector<std::string> events;  // state transitions with times
};

struct ScenarioReport {
  ScenarioOptions options;
  std::vector<FlightReport> flights;
  std::array<MeanStd, 4> hover;     // pooled over flights (all samples)
  std::array<MeanStd, 3> landing;   // over flights
  std::array<MeanStd, 6> estimate;  // pooled
  int crashes = 0;
  int completed = 0;
  double sim_time_s = 0, wall_time_s = 0;
  // Per-stage timing over all flights, microseconds.
  RunningStats detect_us, pose_us, control_us, latency_us, jitter_us;
  RunningStats lateness_us;  // real time: tick start after its frame time
  std::uint64_t ticks_late_over_one_frame = 0;
  std::string disturbances;  // wind settings as text
};

Result<ScenarioReport> runScenario(const AgentConfig& config, const ScenarioOptions& options);

// The paper's tables for the scenario (cm and degrees).
std::string formatTables(const ScenarioReport& report);
std::string toJson(const ScenarioReport& report, const AgentConfig& config);

}  // namespace pingpose::agent
