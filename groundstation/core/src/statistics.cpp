#include "pingpose/gs/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "pingpose/common/mean_std.hpp"
#include "pingpose/common/transforms.hpp"

namespace pingpose::gs {

namespace {

constexpr std::array<Series, 4> kSetpointSeries = {Series::kSetpointX, Series::kSetpointY,
                                                   Series::kSetpointZ, Series::kSetpointYaw};
constexpr std::array<Series, 4> kEstimateSeries = {Series::kX, Series::kY, Series::kZ,
                                                   Series::kYaw};
constexpr std::array<Series, 4> kTruthSeries = {Series::kTruthX, Series::kTruthY, Series::kTruthZ,
                                                Series::kTruthYaw};

double error(ErrorAxis axis, double setpoint, double value) {
  const double e = setpoint - value;
  return axis == ErrorAxis::kYaw ? wrapAngle(e) : e;
}

}  // namespace

std::optional<std::string> ErrorStatsOptions::validate() const {
  if (!(window_s > 0)) return "statistics.window_s: must be > 0";
  return std::nullopt;
}

ErrorStats computeErrorStats(const TelemetryStore& store, const ErrorStatsOptions& options) {
  ErrorStats out;
  if (store.empty()) return out;
  const bool truth = options.prefer_truth && store.hasTruth();
  out.against_truth = truth;
  const auto& pose = truth ? kTruthSeries : kEstimateSeries;
  const std::size_t begin = store.lowerBound(store.lastTime() - options.window_s);
  std::array<MeanStdAccumulator, 4> acc;
  const float hovering = static_cast<float>(protocol::FlightState::kHovering);
  for (std::size_t i = begin; i < store.size(); ++i) {
    if (options.hovering_only && store.value(Series::kFlightState, i) != hovering) continue;
    std::array<double, 4> e{};
    bool ok = true;
    for (int a = 0; a < kErrorAxisCount; ++a) {
      const double v = store.value(pose[a], i);
      const double sp = store.value(kSetpointSeries[a], i);
      if (!std::isfinite(v) || !std::isfinite(sp)) {
        ok = false;
        break;
      }
      e[a] = std::abs(error(static_cast<ErrorAxis>(a), sp, v));
    }
    if (!ok) continue;
    if (out.samples == 0) out.t0_s = store.time(i);
    out.t1_s = store.time(i);
    ++out.samples;
    for (int a = 0; a < kErrorAxisCount; ++a) acc[a].add(e[a]);
  }
  if (out.samples == 0) return out;
  for (int a = 0; a < kErrorAxisCount; ++a) {
    const MeanStd m = acc[a].result();
    out.mean[a] = m.mean;
    out.stddev[a] = m.stddev;
  }
  return out;
}

std::optional<StepResponse> latestStepResponse(const TelemetryStore& store, ErrorAxis axis,
                                               const StepResponseOptions& options) {
  const std::size_t n = store.size();
  if (n < 3) return std::nullopt;
  const int a = static_cast<int>(axis);
  const Series sp_series = kSetpointSeries[a];
  const bool truth = options.prefer_truth && store.hasTruth();
  const Series pose = truth ? kTruthSeries[a] : kEstimateSeries[a];
  const bool is_yaw = axis == ErrorAxis::kYaw;
  const double min_step = is_yaw ? options.min_step_rad : options.min_step_m;
  // Quantisation on the wire is 1 mm / 1e-4 rad: anything below is no change.
  const double eps = is_yaw ? 5e-5 : 5e-4;
  auto sp = [&](std::size_t i) { return static_cast<double>(store.value(sp_series, i)); };
  auto changed = [&](std::size_t i) { return std::abs(error(axis, sp(i), sp(i - 1))) > eps; };

  // Walk back over ramps: find the newest change, then the start of its ramp; repeat
  // further back while the ramp's total change is below a step.
  std::size_t i = n - 1;
  while (i >= 1) {
    while (i >= 1 && !changed(i)) --i;
    if (i < 1) return std::nullopt;
    const std::size_t ramp_end = i;
    std::size_t ramp_start = i;
    std::size_t j = i;
    while (j >= 1) {
      if (changed(j)) {
        ramp_start = j;
      } else if (store.time(ramp_start) - store.time(j) > options.ramp_gap_s) {
        break;
      }
      --j;
    }
    const double from = sp(ramp_start - 1), to = sp(ramp_end);
    const double step = is_yaw ? wrapAngle(to - from) : to - from;
    // A step is a set-point the operator moved while hovering: on the ground the agent
    // re-initialises its set-point (idle, armed), and take-off and landing ramps are
    // manoeuvres, not steps (a landing would read "Z 80.0 -> -4.0 cm, not reached").
    auto hovering = [&](std::size_t k) {
      return static_cast<protocol::FlightState>(store.value(Series::kFlightState, k)) ==
             protocol::FlightState::kHovering;
    };
    if (std::abs(step) < min_step || !hovering(ramp_start - 1) || !hovering(ramp_end)) {
      i = ramp_start - 1;
      continue;
    }
    StepResponse r;
    r.axis = axis;
    r.step_time_s = store.time(ramp_start);
    r.from = from;
    r.to = to;
    r.against_truth = truth;
    const double sign = step > 0 ? 1.0 : -1.0;
    const double mag = std::abs(step);
    // Progress along the step, 0 at "from", 1 at "to".
    auto progress = [&](std::size_t k) {
      const double v = store.value(pose, k);
      return sign * (is_yaw ? wrapAngle(v - from) : v - from) / mag;
    };
    const double band = std::max(options.settle_band_fraction * mag,
                                 is_yaw ? options.settle_band_min_rad : options.settle_band_min_m) /
                        mag;
    std::optional<double> t10, t90;
    double peak = -1e300;
    std::optional<std::size_t> last_outside;
    bool any = false;
    for (std::size_t k = ramp_start; k < n; ++k) {
      const double p = progress(k);
      if (!std::isfinite(p)) continue;
      any = true;
      if (!t10 && p >= 0.1) t10 = store.time(k);
      if (!t90 && p >= 0.9) t90 = store.time(k);
      peak = std::max(peak, p);
      if (std::abs(p - 1.0) > band) last_outside = k;
    }
    if (!any) return r;
    if (t10 && t90) r.rise_time_s = *t90 - *t10;
    if (t90) r.overshoot_percent = std::max(0.0, (peak - 1.0) * 100.0);
    const double settle_from = last_outside
                                   ? (*last_outside + 1 < n ? store.time(*last_outside + 1) : -1.0)
                                   : store.time(ramp_start);
    if (settle_from >= 0 && store.lastTime() - settle_from >= options.settle_hold_s)
      r.settling_time_s = settle_from - r.step_time_s;
    return r;
  }
  return std::nullopt;
}

}  // namespace pingpose::gs
