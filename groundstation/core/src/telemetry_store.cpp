#include "pingpose/gs/telemetry_store.hpp"

#include "pingpose/common/transforms.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace pingpose::gs {

namespace {

const char* const kSeriesNames[kSeriesCount] = {"x",
                                                "y",
                                                "z",
                                                "setpoint_x",
                                                "setpoint_y",
                                                "setpoint_z",
                                                "setpoint_yaw",
                                                "roll",
                                                "pitch",
                                                "yaw",
                                                "vx",
                                                "vy",
                                                "vz",
                                                "confidence",
                                                "roll.p",
                                                "roll.i",
                                                "roll.d",
                                                "roll.output",
                                                "pitch.p",
                                                "pitch.i",
                                                "pitch.d",
                                                "pitch.output",
                                                "yaw.p",
                                                "yaw.i",
                                                "yaw.d",
                                                "yaw.output",
                                                "thrust.p",
                                                "thrust.i",
                                                "thrust.d",
                                                "thrust.output",
                                                "cmd_roll",
                                                "cmd_pitch",
                                                "cmd_yaw_rate",
                                                "cmd_thrust",
                                                "truth_x",
                                                "truth_y",
                                                "truth_z",
                                                "truth_roll",
                                                "truth_pitch",
                                                "truth_yaw",
                                                "flight_state",
                                                "pose_valid",
                                                "total_time_us",
                                                "markers_valid",
                                                "marker_L_u",
                                                "marker_L_v",
                                                "marker_M_u",
                                                "marker_M_v",
                                                "marker_R_u",
                                                "marker_R_v",
                                                "marker_S_u",
                                                "marker_S_v",
                                                "detect_us",
                                                "pose_us",
                                                "control_us",
                                                "motors_on",
                                                "yaw_unwrapped",
                                                "setpoint_yaw_unwrapped",
                                                "truth_yaw_unwrapped",
                                                "yaw_error",
                                                "error_x",
                                                "error_y",
                                                "error_z",
                                                "error_norm",
                                                "range_xy",
                                                "autopilot_connected",
                                                "autopilot_armed",
                                                "autopilot_system_status",
                                                "autopilot_landed_state",
                                                "autopilot_custom_mode",
                                                "autopilot_battery_v",
                                                "autopilot_battery_pct"};

}  // namespace

const char* seriesName(Series series) {
  const int i = static_cast<int>(series);
  return i >= 0 && i < kSeriesCount ? kSeriesNames[i] : "?";
}

std::optional<std::string> TelemetryStoreConfig::validate() const {
  if (capacity < 2) return "telemetry_store.capacity: must be >= 2";
  return std::nullopt;
}

TelemetryStore::TelemetryStore(TelemetryStoreConfig config) : config_(config) {}

void TelemetryStore::clear() {
  time_s_.clear();
  for (auto& v : values_) v.clear();
  start_ = 0;
  size_ = 0;
  latest_.reset();
  has_truth_ = false;
  autopilot_.reset();
  yaw_unwrapped_ = yaw_last_ = std::numeric_limits<double>::quiet_NaN();
  ++version_;
}

void TelemetryStore::setAutopilot(const std::optional<protocol::AutopilotStatus>& status) {
  autopilot_ = status;
}

void TelemetryStore::add(const protocol::StateMessage& state) {
  const double t = static_cast<double>(state.time_us) * 1e-6;
  if (size_ > 0 && !(t > lastTime())) {
    clear();
    ++restarts_;
  }
  constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
  std::array<float, kSeriesCount> row;
  auto set = [&row](Series s, double v) { row[static_cast<int>(s)] = static_cast<float>(v); };
  set(Series::kX, state.position_m[0]);
  set(Series::kY, state.position_m[1]);
  set(Series::kZ, state.position_m[2]);
  set(Series::kSetpointX, state.setpoint_position_m[0]);
  set(Series::kSetpointY, state.setpoint_position_m[1]);
  set(Series::kSetpointZ, state.setpoint_position_m[2]);
  set(Series::kSetpointYaw, state.setpoint_yaw_rad);
  set(Series::kRoll, state.rpy_rad[0]);
  set(Series::kPitch, state.rpy_rad[1]);
  set(Series::kYaw, state.rpy_rad[2]);
  set(Series::kVx, state.velocity_m_s[0]);
  set(Series::kVy, state.velocity_m_s[1]);
  set(Series::kVz, state.velocity_m_s[2]);
  set(Series::kConfidence, state.confidence);
  for (int a = 0; a < protocol::kAxisCount; ++a) {
    const auto axis = static_cast<protocol::Axis>(a);
    set(pidSeries(axis, 0), state.pid[a].p);
    set(pidSeries(axis, 1), state.pid[a].i);
    set(pidSeries(axis, 2), state.pid[a].d);
    set(pidSeries(axis, 3), state.pid[a].output);
  }
  set(Series::kCommandRoll, state.command.roll_rad);
  set(Series::kCommandPitch, state.command.pitch_rad);
  set(Series::kCommandYawRate, state.command.yaw_rate_rad_s);
  set(Series::kCommandThrust, state.command.thrust_n);
  if (state.truth) {
    has_truth_ = true;
    set(Series::kTruthX, state.truth->position_m[0]);
    set(Series::kTruthY, state.truth->position_m[1]);
    set(Series::kTruthZ, state.truth->position_m[2]);
    set(Series::kTruthRoll, state.truth->rpy_rad[0]);
    set(Series::kTruthPitch, state.truth->rpy_rad[1]);
    set(Series::kTruthYaw, state.truth->rpy_rad[2]);
  } else {
    for (Series s : {Series::kTruthX, Series::kTruthY, Series::kTruthZ, Series::kTruthRoll,
                     Series::kTruthPitch, Series::kTruthYaw})
      row[static_cast<int>(s)] = kNan;
  }
  set(Series::kFlightState, static_cast<double>(state.flight_state));
  set(Series::kPoseValid, state.pose_valid ? 1.0 : 0.0);
  set(Series::kTotalTimeUs, state.timing.total_us);
  set(Series::kMarkersValid, state.markers_valid ? 1.0 : 0.0);
  for (int m = 0; m < 4; ++m)
    for (int c = 0; c < 2; ++c)
      set(markerSeries(m, c), state.markers_valid ? state.markers_px[m][c] : kNan);
  set(Series::kDetectUs, state.timing.detect_us);
  set(Series::kPoseUs, state.timing.pose_us);
  set(Series::kControlUs, state.timing.control_us);
  set(Series::kMotorsOn, state.command.motors_on ? 1.0 : 0.0);

  // Yaw unwrapped: each step is the wrapped difference to the previous valid yaw, so a
  // heading around +-pi is a line, not a band. The set-point and truth go on the branch
  // nearest the estimate, so errors read as they are.
  if (state.pose_valid) {
    // The first value in (-90, 270] deg: the default heading, 180 deg, reads 180 in every
    // run (overlays line up), and a heading near 0 reads near 0.
    yaw_unwrapped_ = std::isnan(yaw_unwrapped_)
                         ? kPi / 2 + wrapAngle(state.rpy_rad[2] - kPi / 2)
                         : yaw_unwrapped_ + wrapAngle(state.rpy_rad[2] - yaw_last_);
    yaw_last_ = state.rpy_rad[2];
  }
  const double reference = std::isnan(yaw_unwrapped_) ? state.setpoint_yaw_rad : yaw_unwrapped_;
  const double reference_wrapped = std::isnan(yaw_last_) ? state.setpoint_yaw_rad : yaw_last_;
  set(Series::kYawUnwrapped, state.pose_valid ? yaw_unwrapped_ : kNan);
  set(Series::kSetpointYawUnwrapped,
      reference + wrapAngle(state.setpoint_yaw_rad - reference_wrapped));
  set(Series::kTruthYawUnwrapped,
      state.truth ? reference + wrapAngle(state.truth->rpy_rad[2] - reference_wrapped) : kNan);
  set(Series::kYawError, wrapAngle(state.setpoint_yaw_rad - state.rpy_rad[2]));
  const double ex = state.setpoint_position_m[0] - state.position_m[0];
  const double ey = state.setpoint_position_m[1] - state.position_m[1];
  const double ez = state.setpoint_position_m[2] - state.position_m[2];
  set(Series::kErrorX, ex);
  set(Series::kErrorY, ey);
  set(Series::kErrorZ, ez);
  set(Series::kErrorNorm, std::sqrt(ex * ex + ey * ey + ez * ez));
  set(Series::kRangeXy, std::hypot(state.position_m[0], state.position_m[1]));

  if (autopilot_) {
    const protocol::AutopilotStatus& a = *autopilot_;
    set(Series::kApConnected, a.connected ? 1.0 : 0.0);
    set(Series::kApArmed, a.armed ? 1.0 : 0.0);
    set(Series::kApSystemStatus, static_cast<double>(a.system_status));
    set(Series::kApLandedState, static_cast<double>(a.landed_state));
    set(Series::kApCustomMode, static_cast<double>(a.custom_mode));
    set(Series::kApBatteryV, a.battery_voltage_v);
    set(Series::kApBatteryPct, a.battery_remaining_pct);
  } else {
    for (Series s :
         {Series::kApConnected, Series::kApArmed, Series::kApSystemStatus, Series::kApLandedState,
          Series::kApCustomMode, Series::kApBatteryV, Series::kApBatteryPct})
      row[static_cast<int>(s)] = kNan;
  }

  // An invalid pose carries no position: show a gap, not a jump to the last value.
  if (!state.pose_valid) {
    for (Series s :
         {Series::kX, Series::kY, Series::kZ, Series::kRoll, Series::kPitch, Series::kYaw,
          Series::kVx, Series::kVy, Series::kVz, Series::kYawError, Series::kErrorX,
          Series::kErrorY, Series::kErrorZ, Series::kErrorNorm, Series::kRangeXy})
      row[static_cast<int>(s)] = kNan;
  }

  if (size_ < config_.capacity) {
    time_s_.push_back(t);
    for (int s = 0; s < kSeriesCount; ++s) values_[s].push_back(row[s]);
    ++size_;
  } else {
    time_s_[start_] = t;
    for (int s = 0; s < kSeriesCount; ++s) values_[s][start_] = row[s];
    start_ = start_ + 1 == config_.capacity ? 0 : start_ + 1;
  }
  latest_ = state;
  ++version_;
}

std::size_t TelemetryStore::lowerBound(double t_s) const {
  std::size_t lo = 0, hi = size_;
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (time(mid) < t_s)
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo;
}

std::size_t TelemetryStore::memoryBytes() const {
  std::size_t bytes = time_s_.capacity() * sizeof(double);
  for (const auto& v : values_) bytes += v.capacity() * sizeof(float);
  return bytes;
}

void TelemetryStore::decimate(Series s, double t0_s, double t1_s, std::size_t buckets,
                              std::vector<double>& out_t, std::vector<double>& out_v) const {
  out_t.clear();
  out_v.clear();
  if (size_ == 0 || !(t1_s >= t0_s) || buckets == 0) return;
  const std::size_t begin = lowerBound(t0_s);
  std::size_t end = lowerBound(t1_s);
  while (end < size_ && time(end) <= t1_s) ++end;
  if (begin >= end) return;
  const std::size_t n = end - begin;
  const std::vector<float>& values = values_[static_cast<int>(s)];
  if (n <= 2 * buckets) {
    for (std::size_t i = begin; i < end; ++i) {
      const std::size_t p = physical(i);
      out_t.push_back(time_s_[p]);
      out_v.push_back(values[p]);
    }
    return;
  }
  // Buckets by sample index: telemetry is (nearly) evenly spaced, and index buckets keep
  // every bucket non-empty.
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t i0 = begin + n * b / buckets;
    const std::size_t i1 = begin + n * (b + 1) / buckets;
    if (i0 >= i1) continue;
    std::size_t imin = i0, imax = i0;
    bool has_nan = false;
    float vmin = std::numeric_limits<float>::infinity();
    float vmax = -std::numeric_limits<float>::infinity();
    for (std::size_t i = i0; i < i1; ++i) {
      const float v = values[physical(i)];
      if (std::isnan(v)) {
        has_nan = true;
        continue;
      }
      if (v < vmin) {
        vmin = v;
        imin = i;
      }
      if (v > vmax) {
        vmax = v;
        imax = i;
      }
    }
    if (!(vmin <= vmax)) {  // all NaN
      out_t.push_back(time(i0));
      out_v.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    const std::size_t first = std::min(imin, imax), second = std::max(imin, imax);
    out_t.push_back(time(first));
    out_v.push_back(values[physical(first)]);
    if (second != first) {
      out_t.push_back(time(second));
      out_v.push_back(values[physical(second)]);
    }
    if (has_nan) {
      out_t.push_back(time(i1 - 1));
      out_v.push_back(std::numeric_limits<double>::quiet_NaN());
    }
  }
}

}  // namespace pingpose::gs
