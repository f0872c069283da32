#pragma once
// The onboard agent's 60 Hz pipeline: frame -> estimator -> flight manager and the four
// PIDs -> vehicle command, with per-stage timing. Never throws inside the loop: a bad frame
// or a failed stage is held and reported, and the flight manager's failsafes take over.
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <type_traits>

#include "pingpose/agent/core_config.hpp"
#include "pingpose/agent/interfaces.hpp"
#include "pingpose/agent/stats.hpp"
#include "pingpose/control/flight_manager.hpp"
#include "pingpose/estimator/estimator.hpp"
#include "pingpose/estimator/state_estimator.hpp"

namespace pingpose::agent {

// TickRecord::estimator_reason of a tick whose camera stalled (no frame to estimate).
inline constexpr const char* kCameraStalledReason = "camera stalled: no frame";

// Everything one tick produced, for telemetry, logs and scenario reports.
struct TickRecord {
  // The tick's time: the frame time for sources paced by the runtime (simulator, recorded
  // footage), else the agent clock at the start of the tick. Telemetry and logs carry it.
  std::uint64_t time_us = 0;
  std::uint64_t exposure_time_us = 0;  // of the frame used
  std::uint64_t frame_sequence = 0;
  bool pose_found = false;
  double confidence = 0;
  const char* estimator_reason = "";
  Eigen::Isometry3d T_world_body_est = Eigen::Isometry3d::Identity();
  std::array<Eigen::Vector2d, 4> markers_px{};  // L, M, R, S when found
  // The state estimate's pose at this tick's time; what the controller flies on.
  bool filter_accepted = false;  // the estimate passed the filter's gate (filter off: found)
  Eigen::Isometry3d T_world_body_filtered = Eigen::Isometry3d::Identity();
  Eigen::Vector3d velocity_world_m_s = Eigen::Vector3d::Zero();  // flight manager's estimate
  FlightOutput flight;                                           // state, setpoint, command, mode
  // The vehicle's autopilot after this tick (MAVLink vehicles; none for the simulator).
  std::optional<AutopilotReport> autopilot;
  PositionControlStatus control;  // each PID's P, I, D and output
  CameraHealth camera;            // the source's counts after this tick's grab
  // Stage times of this tick, microseconds.
  double capture_us = 0, detect_us = 0, pose_us = 0, control_us = 0;
  double latency_us = 0;  // frame available -> command sent
};

struct AgentTiming {
  RunningStats capture, detect, pose, control, latency, period_jitter;
  // Real time, sources paced by the runtime: how long after its frame time a tick started.
  RunningStats lateness;
  std::uint64_t ticks_late_over_one_frame = 0;  // lateness of a whole frame period or more
};

// The visibility envelope as the flight manager's guard, slewing at the flight manager's rates.
class EnvelopeGuard final : public SetpointGuard {
 public:
  explicit EnvelopeGuard(const AgentCoreConfig& config);
  std::optional<std::string> checkMove(const Eigen::Vector3d& from, double from_yaw,
                                       const Eigen::Vector3d& to, double to_yaw) const override {
    return envelope_.checkMove(from, from_yaw, to, to_yaw, rates_);
  }
  std::optional<std::string> checkLanding(double x, double y, double yaw, double z_from,
                                          double z_floor) const override {
    return envelope_.checkLanding(x, y, yaw, z_from, z_floor);
  }
  std::optional<std::string> checkClimb(double x, double y, double yaw, double z_floor,
                                        double z_to) const override {
    return envelope_.checkClimb(x, y, yaw, z_floor, z_to);
  }
  const VisibilityEnvelope& envelope() const { return envelope_; }

 private:
  VisibilityEnvelope envelope_;
  SlewRates rates_;
};

class Agent {
 public:
  // The parts are owned by the caller and outlive the agent.
  Agent(const AgentCoreConfig& config, CameraSource* camera, VehicleLink* vehicle, Clock* clock);

  // One pipeline cycle: grab a frame, estimate, fly, command. false when the camera
  // ended or failed (the vehicle then gets motors-off).
  // frame_time_us: the time the flight manager and filter run at, for sources paced by the
  // runtime (simulator time, so a late wake-up does not distort the controllers' dt);
  // unset: the clock's now.
  bool tick(bool link_alive = true, std::optional<std::uint64_t> frame_time_us = std::nullopt);

  // Commands from other threads (the link) take this lock around flight() calls; tick()
  // holds it while it runs the flight manager.
  std::mutex& commandMutex() { return command_mutex_; }
  // The flight manager's state changes from number *seen on, under the command lock, as
  // fn(transition) or fn(number, transition); *seen becomes the count. Transitions that left
  // the log meanwhile are skipped.
  template <class Fn>
  void forEachTransitionSince(std::uint64_t* seen, Fn fn) const {
    std::lock_guard<std::mutex> lock(command_mutex_);
    const std::uint64_t n = flight_.transitionCount();
    for (std::uint64_t k = *seen; k < n; ++k) {
      const auto* t = flight_.transitionAt(k);
      if (!t) continue;
      if constexpr (std::is_invocable_v<Fn, std::uint64_t, const FlightManager::Transition&>)
        fn(k, *t);
      else
        fn(*t);
    }
    *seen = n;
  }
  // The vehicle's events (autopilot status texts, link changes) from number *seen on, under
  // the command lock, as fn(number, event); *seen becomes the count. The last
  // kVehicleEventLog are kept; older ones are skipped.
  static constexpr std::uint64_t kVehicleEventLog = 64;
  template <class Fn>
  void forEachVehicleEventSince(std::uint64_t* seen, Fn fn) const {
    std::lock_guard<std::mutex> lock(command_mutex_);
    const std::uint64_t n = vehicle_event_count_;
    for (std::uint64_t k = std::max(*seen, n > kVehicleEventLog ? n - kVehicleEventLog : 0); k < n;
         ++k)
      fn(k, vehicle_events_[k % kVehicleEventLog]);
    *seen = n;
  }
  // Applied by the next tick, before its frame is processed (the detector is not
  // thread-safe). Any thread.
  void requestColourThresholds(const ColourThresholds& t);
  // The same with commandMutex() already held by the caller.
  void requestColourThresholdsLocked(const ColourThresholds& t) { pending_colour_ = t; }
  // The reset command, with commandMutex() held: the flight manager leaves its latched state
  // now; the vehicle (the simulator: back to its start pose) and the pose filter are reset at
  // the start of the next tick. Empty when taken, else why not.
  std::optional<std::string> resetLocked();
  // The simulator command, with commandMutex() held: checks the ranges (a place also as
  // resetLocked(): only with the motors off) and queues it for the next tick. Empty when
  // taken, else why not, naming the argument. The caller knows the vehicle is simulated.
  std::optional<std::string> simulatorLocked(const SimulatorRequest& request);
  // +1 on each configuration change taken from the link (gains, colour thresholds,
  // thumbnails): heartbeats carry it so ground stations refetch the configuration. Any thread.
  std::uint32_t configVersion() const { return config_version_.load(); }
  void noteConfigChange() { ++config_version_; }
  const CameraFrame& lastFrame() const { return frame_; }

  FlightManager& flight() { return flight_; }
  const FlightManager& flight() const { return flight_; }
  Estimator& estimator() { return estimator_; }
  const TickRecord& last() const { return last_; }
  const AgentTiming& timing() const { return timing_; }
  void resetTiming() { timing_ = AgentTiming{}; }
  const AgentCoreConfig& config() const { return config_; }
  // Called at the end of every tick with its record (telemetry, logging, scenarios).
  void setTickObserver(std::function<void(const TickRecord&)> f) { observer_ = std::move(f); }

 private:
  // The vehicle's notices and refusals into the flight manager; command lock held.
  void applyVehicleNotices();

  AgentCoreConfig config_;
  CameraSource* camera_;
  VehicleLink* vehicle_;
  Clock* clock_;
  Estimator estimator_;
  StateEstimator state_;
  FlightManager flight_;
  std::unique_ptr<EnvelopeGuard> guard_;  // null when flight.envelope.enabled is false
  CameraFrame frame_;
  TickRecord last_;
  AgentTiming timing_;
  std::uint64_t last_tick_start_us_ = 0;
  bool have_last_tick_ = false;
  std::function<void(const TickRecord&)> observer_;
  mutable std::mutex command_mutex_;
  std::optional<ColourThresholds> pending_colour_;
  bool pending_reset_ = false;
  std::vector<SimulatorRequest> pending_simulator_;            // in arrival order
  std::string vehicle_arm_refusal_, vehicle_takeoff_refusal_;  // as last given to flight_
  std::array<VehicleEvent, kVehicleEventLog> vehicle_events_{};
  std::uint64_t vehicle_event_count_ = 0;
  std::vector<VehicleEvent> vehicle_events_in_;  // scratch for takeEvents()
  std::atomic<std::uint32_t> config_version_{1};
};

// Lockstep: time is whatever the simulator says; waiting jumps.
class LockstepClock final : public Clock {
 public:
  std::uint64_t nowUs() const override { return now_us_; }
  void waitUntilUs(std::uint64_t t) override { now_us_ = std::max(now_us_, t); }
  bool realtime() const override { return false; }

 private:
  std::uint64_t now_us_ = 0;
};

// Wall clock (steady), zero at construction.
class RealtimeClock final : public Clock {
 public:
  // spin_wait_us: sleep until that long before a deadline, then busy-wait to it.
  explicit RealtimeClock(double spin_wait_us = 0.0);
  // Zero becomes now. Only before anything read the clock (the parts' construction would
  // otherwise make the first ticks late).
  void restart();
  std::uint64_t nowUs() const override;
  void waitUntilUs(std::uint64_t t_us) override;
  bool realtime() const override { return true; }

 private:
  std::int64_t start_ns_;
  std::int64_t spin_ns_;
};

}  // namespace pingpose::agent
