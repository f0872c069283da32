#include "pingpose/gs/telemetry_store.hpp"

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
                                                "total_time_us"};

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
  ++version_;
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
  // An invalid pose carries no position: show a gap, not a jump to the last value.
  if (!state.pose_valid) {
    for (Series s : {Series::kX, Series::kY, Series::kZ, Series::kRoll, Series::kPitch,
                     Series::kYaw, Series::kVx, Series::kVy, Series::kVz})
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
