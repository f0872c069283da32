#pragma once
// Ring buffers of the state telemetry, one per series, sharing one time axis (seconds of
// agent time). Memory grows with the session up to the capacity, then the oldest samples
// are overwritten; values are stored as float (mm / 0.1 mrad resolution on the wire fits).
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "pingpose/protocol/messages.hpp"

namespace pingpose::gs {

enum class Series : int {
  kX,
  kY,
  kZ,  // estimated position in W, m
  kSetpointX,
  kSetpointY,
  kSetpointZ,    // m
  kSetpointYaw,  // rad
  kRoll,
  kPitch,
  kYaw,  // estimated attitude, rad
  kVx,
  kVy,
  kVz,                            // m/s
  kConfidence,                    // [0, 1]
  kPidFirst,                      // 16 series: axis (roll, pitch, yaw, thrust) x (p, i, d, output)
  kCommandRoll = kPidFirst + 16,  // rad
  kCommandPitch,                  // rad
  kCommandYawRate,                // rad/s
  kCommandThrust,                 // N
  kTruthX,
  kTruthY,
  kTruthZ,  // simulator truth, m (NaN when absent)
  kTruthRoll,
  kTruthPitch,
  kTruthYaw,      // rad (NaN when absent)
  kFlightState,   // protocol::FlightState as a number
  kPoseValid,     // 0 / 1
  kTotalTimeUs,   // agent's per-frame processing time
  kMarkersValid,  // 0 / 1
  kMarkerFirst,   // 8 series: markers L, M, R, S x (u, v), px (NaN without markers)
  kDetectUs = kMarkerFirst + 8,
  kPoseUs,
  kControlUs,  // per-stage processing time, us
  kMotorsOn,   // 0 / 1
  // Derived at add(), for plots (docs/groundstation.md, "Plot workspace"):
  kYawUnwrapped,          // rad, continuous across +-pi, starting in (-pi/2, 3pi/2]
  kSetpointYawUnwrapped,  // rad, on the branch nearest kYawUnwrapped
  kTruthYawUnwrapped,     // rad, on the branch nearest kYawUnwrapped
  kYawError,              // setpoint - yaw wrapped to (-pi, pi], rad
  kErrorX,
  kErrorY,
  kErrorZ,       // setpoint - position, m
  kErrorNorm,    // |setpoint - position|, m
  kRangeXy,      // horizontal distance from W's origin (below the pattern), m
  kApConnected,  // the vehicle's autopilot, held from its latest status (NaN without one):
  kApArmed,      // 0 / 1
  kApSystemStatus,
  kApLandedState,  // MAVLink's numbers
  kApCustomMode,
  kApBatteryV,
  kApBatteryPct,
  kCount
};
inline constexpr int kSeriesCount = static_cast<int>(Series::kCount);
// The PID term series of an axis: term 0 p, 1 i, 2 d, 3 output.
inline Series pidSeries(protocol::Axis axis, int term) {
  return static_cast<Series>(static_cast<int>(Series::kPidFirst) + 4 * static_cast<int>(axis) +
                             term);
}
const char* seriesName(Series series);
// Marker m (0 L, 1 M, 2 R, 3 S), pixel coordinate c (0 u, 1 v).
inline Series markerSeries(int marker, int coordinate) {
  return static_cast<Series>(static_cast<int>(Series::kMarkerFirst) + 2 * marker + coordinate);
}

struct TelemetryStoreConfig {
  // Samples kept per series; the default holds 4 hours of 60 Hz telemetry (about 260 MB
  // when full; memory grows with the session).
  std::size_t capacity = 4 * 3600 * 60;
  std::optional<std::string> validate() const;
};

class TelemetryStore {
 public:
  explicit TelemetryStore(TelemetryStoreConfig config = {});

  // Appends one state message. A time stamp not after the last one means the agent
  // restarted (its clock starts at 0): the store is cleared first and restarts() counts it.
  void add(const protocol::StateMessage& state);
  void clear();
  // The autopilot status the following states carry in the kAp* series (none: NaN).
  void setAutopilot(const std::optional<protocol::AutopilotStatus>& status);

  std::size_t size() const { return size_; }
  std::size_t capacity() const { return config_.capacity; }
  bool empty() const { return size_ == 0; }
  // Sample i, 0 = oldest kept. i < size().
  double time(std::size_t i) const { return time_s_[physical(i)]; }
  float value(Series s, std::size_t i) const { return values_[static_cast<int>(s)][physical(i)]; }
  double firstTime() const { return time(0); }  // store must not be empty
  double lastTime() const { return time(size_ - 1); }
  // Index of the first sample with time >= t_s (size() if none).
  std::size_t lowerBound(double t_s) const;
  const std::optional<protocol::StateMessage>& latest() const { return latest_; }
  bool hasTruth() const { return has_truth_; }
  std::uint64_t restarts() const { return restarts_; }
  // Incremented by every add() and clear(): views redraw only when it changed.
  std::uint64_t version() const { return version_; }
  // Bytes held by the sample buffers.
  std::size_t memoryBytes() const;

  // Min/max decimation of series s over [t0_s, t1_s] into at most 2 * buckets points, in
  // time order (each bucket contributes its minimum and maximum, in the order they occur).
  // A bucket with NaN samples emits a NaN point so plots show the gap. out_t/out_v are
  // cleared first; their capacity is reused.
  void decimate(Series s, double t0_s, double t1_s, std::size_t buckets, std::vector<double>& out_t,
                std::vector<double>& out_v) const;

 private:
  std::size_t physical(std::size_t i) const {
    const std::size_t p = start_ + i;
    return p >= config_.capacity ? p - config_.capacity : p;
  }

  TelemetryStoreConfig config_;
  std::vector<double> time_s_;
  std::array<std::vector<float>, kSeriesCount> values_;
  std::size_t start_ = 0;  // physical index of the oldest sample
  std::size_t size_ = 0;
  std::optional<protocol::StateMessage> latest_;
  bool has_truth_ = false;
  std::optional<protocol::AutopilotStatus> autopilot_;
  double yaw_unwrapped_ = std::numeric_limits<double>::quiet_NaN();  // of the latest state
  double yaw_last_ = std::numeric_limits<double>::quiet_NaN();       // its wrapped value
  std::uint64_t restarts_ = 0;
  std::uint64_t version_ = 0;
};

}  // namespace pingpose::gs
