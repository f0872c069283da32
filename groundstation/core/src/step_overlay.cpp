#include "pingpose/gs/step_overlay.hpp"

#include <array>
#include <cmath>

#include "pingpose/common/transforms.hpp"

namespace pingpose::gs {

StepTrace traceOf(const TelemetryStore& store, const StepResponse& step, double duration_s) {
  // The series latestStepResponse() measured the step on.
  static constexpr std::array<Series, 4> kEstimate = {Series::kX, Series::kY, Series::kZ,
                                                      Series::kYaw};
  static constexpr std::array<Series, 4> kTruth = {Series::kTruthX, Series::kTruthY,
                                                   Series::kTruthZ, Series::kTruthYaw};
  StepTrace out;
  out.step = step;
  const auto a = static_cast<std::size_t>(step.axis);
  const Series s = step.against_truth ? kTruth[a] : kEstimate[a];
  const double span = step.to - step.from;
  const bool yaw = step.axis == ErrorAxis::kYaw;
  if (std::abs(span) < 1e-9) return out;
  for (std::size_t i = store.lowerBound(step.step_time_s); i < store.size(); ++i) {
    const double t = store.time(i) - step.step_time_s;
    if (t > duration_s) break;
    const double v = store.value(s, i);
    if (!std::isfinite(v)) continue;
    const double d = yaw ? wrapAngle(v - step.from) : v - step.from;
    out.t_s.push_back(t);
    out.progress.push_back(d / span);
  }
  return out;
}

void StepOverlay::setAxis(ErrorAxis axis) {
  if (axis == axis_) return;
  *this = StepOverlay(axis);
}

bool StepOverlay::update(const TelemetryStore& store, std::optional<double> gain_change_s) {
  bool changed = false;
  if (gain_change_s != gain_change_s_) {
    // A new gain change: what the old gains did is now "before".
    if (gain_change_s_ && after_) before_ = std::move(after_);
    after_.reset();
    gain_change_s_ = gain_change_s;
    changed = true;
  }
  if (store.version() == seen_version_ && !changed) return false;
  seen_version_ = store.version();
  const auto step = latestStepResponse(store, axis_);
  if (!step) return changed;
  const bool after = gain_change_s_ && step->step_time_s >= *gain_change_s_;
  std::optional<StepTrace>& slot = after ? after_ : before_;
  StepTrace t = traceOf(store, *step);
  if (!slot || slot->t_s.size() != t.t_s.size() || slot->step.step_time_s != t.step.step_time_s) {
    slot = std::move(t);
    changed = true;
  }
  return changed;
}

}  // namespace pingpose::gs
