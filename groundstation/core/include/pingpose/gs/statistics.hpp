#pragma once
// Flight statistics from the telemetry store: the paper's Table 2 (mean and standard
// deviation of |error| in x, y, z and yaw during hover) and step-response figures after a
// setpoint change. Pure functions of the store.
#include <array>
#include <cstddef>
#include <optional>

#include "pingpose/gs/telemetry_store.hpp"

namespace pingpose::gs {

// The four columns of Table 2.
enum class ErrorAxis : int { kX = 0, kY = 1, kZ = 2, kYaw = 3 };
inline constexpr int kErrorAxisCount = 4;

struct ErrorStatsOptions {
  double window_s = 30.0;     // the last window_s seconds of the store
  bool hovering_only = true;  // only samples whose flight state is hovering
  // Error against the simulator truth when the store has it (as the paper measures against
  // its motion-capture truth), else against the estimate.
  bool prefer_truth = true;
  std::optional<std::string> validate() const;
};

struct ErrorStats {
  std::size_t samples = 0;
  bool against_truth = false;
  double t0_s = 0, t1_s = 0;       // time span of the samples used
  std::array<double, 4> mean{};    // |error|, m (x, y, z) and rad (yaw), by ErrorAxis
  std::array<double, 4> stddev{};  // sample standard deviation (n - 1) of |error|, 0 below 2
};

// |setpoint - pose| statistics over the window ending at the store's last sample; yaw
// errors wrapped to (-pi, pi]. samples == 0 when no sample qualifies.
ErrorStats computeErrorStats(const TelemetryStore& store, const ErrorStatsOptions& options);

struct StepResponseOptions {
  double min_step_m = 0.05;     // smaller setpoint changes are not steps (x, y, z)
  double min_step_rad = 0.087;  // yaw: 5 degrees
  // The setpoint may move as a ramp (the agent limits setpoint speed): changes closer than
  // this belong to the same step.
  double ramp_gap_s = 0.25;
  double settle_band_fraction = 0.05;  // settled within 5 % of the step ...
  double settle_band_min_m = 0.02;     // ... but at least 2 cm (x, y, z)
  double settle_band_min_rad = 0.035;  // ... or 2 degrees (yaw)
  double settle_hold_s = 1.0;          // must stay inside the band this long to count
  bool prefer_truth = true;
};

struct StepResponse {
  ErrorAxis axis = ErrorAxis::kX;
  double step_time_s = 0;   // when the setpoint started to change
  double from = 0, to = 0;  // setpoint before and after, m or rad
  bool against_truth = false;
  std::optional<double> rise_time_s;        // 10 % -> 90 % of the step
  std::optional<double> overshoot_percent;  // peak beyond the target, % of the step (>= 0)
  std::optional<double> settling_time_s;    // from step_time_s until it stays in the band
};

// The latest setpoint step of the axis in the store, if any. Only changes made while
// hovering count (hovering before the ramp and at its end): the jump when the agent
// initialises its setpoint on the ground is not a step, nor are take-off and landing ramps.
std::optional<StepResponse> latestStepResponse(const TelemetryStore& store, ErrorAxis axis,
                                               const StepResponseOptions& options = {});

}  // namespace pingpose::gs
