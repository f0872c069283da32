#pragma once
// The swappable parts of the agent, so the same pipeline runs on the simulator and on
// hardware: where frames come from, where commands go, what time it is, and (in simulation
// only) what the truth was.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pingpose/common/image.hpp"
#include "pingpose/common/state_estimate.hpp"
#include "pingpose/common/vehicle.hpp"
#include "pingpose/control/flight_manager.hpp"

namespace pingpose::agent {

// Time of frame k of a source without a clock of its own, at rate_hz (microseconds).
inline std::uint64_t frameTimeUs(std::uint64_t k, double rate_hz) {
  return static_cast<std::uint64_t>(std::llround(static_cast<double>(k) * 1e6 / rate_hz));
}

struct CameraFrame {
  cv::Mat image;  // CV_8UC1 raw Bayer (format) or CV_8UC3 BGR; owned by the source, reused
  PixelFormat format = PixelFormat::kRggb;
  // Middle of the exposure: agent clock for live sources; the source's own time base (the
  // simulator's, the sequence's) for sources that pacedByClock().
  std::uint64_t exposure_time_us = 0;
  std::uint64_t sequence = 0;
  // No new frame came within the source's stall timeout: image is the last one (or empty)
  // and must not be estimated again; the tick runs on without a measurement.
  bool stalled = false;
};

// What a live source counts of its camera since it was opened.
struct CameraHealth {
  std::uint64_t frames = 0;   // frames the camera delivered
  std::uint64_t dropped = 0;  // lost: gaps of more than 1.5 frame periods between arrivals
                              // (the camera or driver dropped them) plus frames replaced
                              // before the loop took them (the loop was late)
  std::uint64_t stalls = 0;   // times no frame came within the stall timeout
  bool stalled = false;       // no frame now for longer than the stall timeout
  double longest_gap_s = 0;   // longest time between two frames
};

class CameraSource {
 public:
  virtual ~CameraSource() = default;
  // Waits for the next frame (a simulated source produces it at once). false: end of
  // stream or a device error (see lastError()); the agent then stops.
  virtual bool grab(CameraFrame* frame) = 0;
  virtual std::string lastError() const { return {}; }
  virtual std::string describe() const = 0;
  // true: the source has no clock of its own (the simulator, recorded images); the runtime
  // paces it to the frame rate and frame k happens at time k / rate, whatever the wall clock
  // does. false: a live camera, whose grab() blocks until the frame and whose time is the
  // agent's clock.
  virtual bool pacedByClock() const { return false; }
  // A live source's counts (threaded_camera.hpp); sources that cannot stall count nothing.
  virtual CameraHealth health() const { return {}; }
};

// What a tick gives the vehicle besides the command: a link to an autopilot feeds the pose
// to the autopilot's estimator and flies the set-point itself (MAVLink position control).
struct VehicleTickInput {
  std::uint64_t tick_time_us = 0;           // the time the estimate is for (TickRecord)
  const StateEstimate* estimate = nullptr;  // this tick's state estimate
  bool new_pose = false;                    // a camera pose was accepted this tick
  std::uint64_t exposure_time_us = 0;       // of that pose's frame, agent clock
  const FlightOutput* flight = nullptr;     // state, slewed set-point, command, control mode
};

// What the vehicle asks of the flight manager, taken once by the agent's tick.
struct VehicleNotice {
  enum class Kind {
    kDisengaged,  // the vehicle stopped taking commands (pilot took over, refused): to idle
    kLand,        // land now (the autopilot link is lost in flight)
  };
  Kind kind = Kind::kDisengaged;
  std::string reason;
};

// Something the vehicle reported, for the operator's event log (autopilot status texts,
// link changes). severity: MAVLink's (0 emergency .. 7 debug).
struct VehicleEvent {
  int severity = 6;
  std::string text;
};

// What a vehicle with an autopilot of its own reports about it, for telemetry, the ground
// station and the session files (the simulator and "none" have none).
struct AutopilotReport {
  bool connected = false;  // its heartbeat within the timeout
  std::string autopilot;   // "PX4", "ArduPilot", or "" before a heartbeat
  std::string mode;        // "OFFBOARD", "GUIDED_NOGPS", "POSCTL", ...
  std::uint32_t custom_mode = 0;
  bool armed = false;
  std::uint8_t system_status = 0;  // MAV_STATE
  std::uint8_t landed_state = 0;   // MAV_LANDED_STATE: 0 undefined, 1 on ground, 2 in air, ...
  double battery_v = std::numeric_limits<double>::quiet_NaN();  // NaN: unknown
  int battery_remaining_pct = -1;                               // -1: unknown
  std::string link;   // the transport, "udp-listen:0.0.0.0:14540"
  std::string phase;  // the hand-over: "idle", "engaged", ... (mavlink_vehicle.hpp)
  bool operator==(const AutopilotReport&) const = default;
};

// Every time_us a vehicle link is given is the tick's time (TickRecord::time_us): the agent
// clock for live cameras, the source's own time for paced ones (the simulator), so a
// simulated autopilot and its link keep one time base even when the loop runs late.
class VehicleLink {
 public:
  virtual ~VehicleLink() = default;
  static const std::string& noRefusal() {
    static const std::string empty;
    return empty;
  }
  // Takes in what the vehicle sent since the last call (non-blocking); at the start of each
  // tick, before accelerationWorld_m_s2() and notices are read.
  virtual void poll(std::uint64_t /*time_us*/) {}
  // This tick's estimate and flight output, just before send().
  virtual void observe(const VehicleTickInput& /*input*/, std::uint64_t /*time_us*/) {}
  // Sends the command for the next control period. Never blocks for long, never throws.
  virtual void send(const VehicleCommand& command, std::uint64_t time_us) = 0;
  // Why arming, or a take-off, is refused now (empty: allowed); the flight manager checks
  // them (setVehicleRefusals).
  // Read every tick: kept by the link, not built per call.
  virtual const std::string& armRefusal() const { return noRefusal(); }
  virtual const std::string& takeoffRefusal() const { return noRefusal(); }
  // The oldest notice not yet taken.
  virtual std::optional<VehicleNotice> takeNotice() { return std::nullopt; }
  // Appends the events since the last call.
  virtual void takeEvents(std::vector<VehicleEvent>* /*out*/) {}
  // The autopilot's state, for a vehicle that has one.
  // The autopilot's state, for a vehicle that has one (null: none), kept by the link and
  // read every tick.
  virtual const AutopilotReport* autopilotReport() const { return nullptr; }
  virtual std::string describe() const = 0;
  // The vehicle's inertial acceleration in the world frame (gravity removed), from its IMU
  // and attitude estimate, if the vehicle reports one (the AscTec low-level board does).
  virtual std::optional<Eigen::Vector3d> accelerationWorld_m_s2() const { return std::nullopt; }
  // Why the vehicle reports itself crashed (the simulator's crash detector); empty while it
  // does not. The agent then latches the flight manager in `crashed`.
  virtual std::string crashReason() const { return {}; }
  // Puts the vehicle back in its start state where that is possible (the simulator: on the
  // floor at its start pose, crash cleared). false: there is nothing this link can reset.
  virtual bool reset() { return false; }
  // The simulator's operator controls, on the loop thread; false: no simulator behind this
  // link. place: as reset(), on the floor at (x, y) in W facing yaw_rad.
  virtual bool place(double /*x_m*/, double /*y_m*/, double /*yaw_rad*/) { return false; }
  // on: the configured wind; off: still air (no mean wind, turbulence or gusts).
  virtual bool setWind(bool /*on*/) { return false; }
  // One gust of peak_m_s towards direction_rad (W, horizontal) over duration_s.
  virtual bool gust(double /*peak_m_s*/, double /*direction_rad*/, double /*duration_s*/) {
    return false;
  }
};

// A simulator control asked for by the link (the simulator command), validated; applied by
// the next tick.
struct SimulatorRequest {
  enum class Kind { kPlace, kWindOn, kWindOff, kGust } kind = Kind::kPlace;
  double x_m = 0, y_m = 0, yaw_rad = 0;                     // kPlace
  double speed_m_s = 0, direction_rad = 0, duration_s = 0;  // kGust
};
// Ranges of a request: the place within this of W's origin, a gust up to this speed and
// within these durations.
inline constexpr double kSimulatorPlaceMaxM = 20.0;
inline constexpr double kSimulatorGustMaxMS = 10.0;
inline constexpr double kSimulatorGustMinS = 0.1, kSimulatorGustMaxS = 10.0;

// Microseconds since the agent's start.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::uint64_t nowUs() const = 0;
  // Real time: sleeps until t. Lockstep: jumps to t at once.
  virtual void waitUntilUs(std::uint64_t t_us) = 0;
  virtual bool realtime() const = 0;
};

// Ground truth of the vehicle, where something knows it (the simulator). Telemetry carries
// it beside the estimate; the pipeline never reads it.
struct VehicleTruth {
  Eigen::Vector3d position_world_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
};

class TruthSource {
 public:
  virtual ~TruthSource() = default;
  // The vehicle's state now (the simulator's current step), on the caller's thread.
  virtual VehicleTruth vehicleTruth() const = 0;
};

}  // namespace pingpose::agent
