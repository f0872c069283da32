#pragma once
// Two step responses of one axis overlaid, before and after the newest gain change: what a
// tuning step did. Each trace is the response normalised to its step (0 at the set-point
// it left, 1 at the new one) against the time since the step, so steps of different sizes
// and directions compare. Fed by the telemetry store and the session's gain changes.
#include <cstdint>
#include <optional>
#include <vector>

#include "pingpose/gs/statistics.hpp"

namespace pingpose::gs {

struct StepTrace {
  StepResponse step;
  std::vector<double> t_s;       // since step.step_time_s
  std::vector<double> progress;  // (value - from) / (to - from); yaw wrapped
};

// The response to step from its start for at most duration_s (less while it is recent),
// against the same series latestStepResponse() used (truth or estimate).
StepTrace traceOf(const TelemetryStore& store, const StepResponse& step, double duration_s = 6.0);

class StepOverlay {
 public:
  explicit StepOverlay(ErrorAxis axis = ErrorAxis::kX) : axis_(axis) {}
  // gain_change_s: agent time of the newest gain change (nullopt: none yet). The latest step
  // that started before it is "before", the latest one after it "after"; at a new gain
  // change the "after" trace becomes "before". Returns true when a trace changed.
  bool update(const TelemetryStore& store, std::optional<double> gain_change_s);
  void setAxis(ErrorAxis axis);
  ErrorAxis axis() const { return axis_; }
  const std::optional<StepTrace>& before() const { return before_; }
  const std::optional<StepTrace>& after() const { return after_; }

 private:
  ErrorAxis axis_;
  std::optional<double> gain_change_s_;
  std::optional<StepTrace> before_, after_;
  std::uint64_t seen_version_ = ~std::uint64_t{0};
};

}  // namespace pingpose::gs
