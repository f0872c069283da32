#include "pingpose/agent/agent.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>
#include <utility>

namespace pingpose::agent {

namespace {
using SteadyClock = std::chrono::steady_clock;
double usBetween(SteadyClock::time_point a, SteadyClock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}
std::int64_t steadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(SteadyClock::now().time_since_epoch())
      .count();
}
}  // namespace

RealtimeClock::RealtimeClock(double spin_wait_us)
    : start_ns_(steadyNs()),
      spin_ns_(static_cast<std::int64_t>(std::max(0.0, spin_wait_us) * 1e3)) {}

void RealtimeClock::restart() {
  start_ns_ = steadyNs();
}

std::uint64_t RealtimeClock::nowUs() const {
  return static_cast<std::uint64_t>((steadyNs() - start_ns_) / 1000);
}

void RealtimeClock::waitUntilUs(std::uint64_t t_us) {
  const std::int64_t target_ns = start_ns_ + static_cast<std::int64_t>(t_us) * 1000;
  if (target_ns - steadyNs() > spin_ns_)
    std::this_thread::sleep_until(
        SteadyClock::time_point(std::chrono::nanoseconds(target_ns - spin_ns_)));
  while (steadyNs() < target_ns) {
  }
}

namespace {
Eigen::AlignedBox3d suggestionBox(const AgentCoreConfig& c) {
  const FlightVolume& v = c.setpoint_volume;
  return Eigen::AlignedBox3d(
      Eigen::Vector3d(v.x_min_m, v.y_min_m, std::max(v.z_min_m, c.flight.min_takeoff_height_m)),
      Eigen::Vector3d(v.x_max_m, v.y_max_m, std::min(v.z_max_m, c.flight.max_height_m)));
}
Eigen::Vector2d facePoint(const AgentCoreConfig& c) {
  // The centre of the balls in the world: what yaw-towards-the-pattern faces.
  const Eigen::Isometry3d T = c.estimator.placement.T_world_pattern();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& m : c.pattern.markers_m) sum += T * m;
  return (sum / 4.0).head<2>();
}
StateEstimatorConfig stateEstimatorConfig(const AgentCoreConfig& c) {
  StateEstimatorConfig s;
  s.filter = c.filter;
  s.velocity_filter_hz = c.flight.velocity_filter_hz;
  s.max_difference_gap_s = c.flight.max_dt_s;
  return s;
}
SlewRates slewRates(const AgentCoreConfig& c) {
  const FlightManagerConfig& f = c.flight;
  SlewRates r;
  if (f.yaw_towards_pattern) r.face_point_world_m = facePoint(c);
  r.speed_xy_m_s = f.setpoint_speed_xy_m_s;
  r.climb_rate_m_s = f.takeoff_rate_m_s;
  r.descent_rate_m_s = f.landing_rate_m_s;
  r.yaw_rate_rad_s = f.setpoint_yaw_rate_rad_s;
  return r;
}
}  // namespace

EnvelopeGuard::EnvelopeGuard(const AgentCoreConfig& c)
    : envelope_(c.camera_model, c.estimator.mount, c.pattern, c.estimator.placement, c.envelope,
                suggestionBox(c)),
      rates_(slewRates(c)) {}

Agent::Agent(const AgentCoreConfig& config, CameraSource* camera, VehicleLink* vehicle,
             Clock* clock)
    : config_(config),
      camera_(camera),
      vehicle_(vehicle),
      clock_(clock),
      estimator_(config.camera_model, config.pattern, config.estimator),
      state_(stateEstimatorConfig(config)),
      flight_(config.flight, config.control) {
  flight_.setFacePoint(facePoint(config));
  if (config.envelope_enabled) {
    guard_ = std::make_unique<EnvelopeGuard>(config);
    flight_.setGuard(guard_.get());
  }
}

void Agent::requestColourThresholds(const ColourThresholds& t) {
  std::lock_guard<std::mutex> lock(command_mutex_);
  pending_colour_ = t;
}

std::optional<std::string> Agent::resetLocked() {
  const CommandResult r = flight_.reset();
  if (!r.accepted) return r.reason;
  pending_reset_ = true;
  return std::nullopt;
}

std::optional<std::string> Agent::simulatorLocked(const SimulatorRequest& q) {
  using K = SimulatorRequest::Kind;
  char buf[160];
  auto outside = [&](const char* what, double v, double lo, double hi) {
    std::snprintf(buf, sizeof buf, "simulator %s: %g outside [%g, %g]", what, v, lo, hi);
    return std::optional<std::string>(buf);
  };
  if (q.kind == K::kPlace) {
    for (auto [name, v] : {std::pair{"x_m", q.x_m}, std::pair{"y_m", q.y_m}})
      if (!(std::abs(v) <= kSimulatorPlaceMaxM))
        return outside((std::string("place ") + name).c_str(), v, -kSimulatorPlaceMaxM,
                       kSimulatorPlaceMaxM);
    if (!std::isfinite(q.yaw_rad)) return "simulator place: yaw_rad is not a number";
    const CommandResult r = flight_.reset();
    if (!r.accepted) return "simulator place: " + r.reason;
  } else if (q.kind == K::kGust) {
    if (!(q.speed_m_s > 0 && q.speed_m_s <= kSimulatorGustMaxMS))
      return outside("gust speed_m_s", q.speed_m_s, 0, kSimulatorGustMaxMS);
    if (!(q.duration_s >= kSimulatorGustMinS && q.duration_s <= kSimulatorGustMaxS))
      return outside("gust duration_s", q.duration_s, kSimulatorGustMinS, kSimulatorGustMaxS);
    if (!std::isfinite(q.direction_rad)) return "simulator gust: direction_rad is not a number";
  }
  pending_simulator_.push_back(q);
  return std::nullopt;
}

void Agent::applyVehicleNotices() {
  while (auto notice = vehicle_->takeNotice()) {
    if (notice->kind == VehicleNotice::Kind::kDisengaged)
      flight_.vehicleDisengaged(notice->reason);
    else
      flight_.vehicleRequestsLanding(notice->reason);
  }
  vehicle_events_in_.clear();
  vehicle_->takeEvents(&vehicle_events_in_);
  for (auto& e : vehicle_events_in_)
    vehicle_events_[vehicle_event_count_++ % kVehicleEventLog] = std::move(e);
  const std::string& arm = vehicle_->armRefusal();
  const std::string& takeoff = vehicle_->takeoffRefusal();
  if (arm != vehicle_arm_refusal_ || takeoff != vehicle_takeoff_refusal_) {
    vehicle_arm_refusal_ = arm;
    vehicle_takeoff_refusal_ = takeoff;
    flight_.setVehicleRefusals(arm, takeoff);
  }
}

bool Agent::tick(bool link_alive, std::optional<std::uint64_t> frame_time_us) {
  TickRecord& r = last_;
  const std::uint64_t clock_us = clock_->nowUs();
  r.time_us = frame_time_us.value_or(clock_us);
  const auto wall_start = SteadyClock::now();
  if (have_last_tick_ && clock_->realtime()) {
    const double period_us = 1e6 / config_.camera.rate_hz;
    const double actual_us = static_cast<double>(clock_us - last_tick_start_us_);
    timing_.period_jitter.add(std::abs(actual_us - period_us));
  }
  if (frame_time_us && clock_->realtime()) {
    const double late_us =
        clock_us > *frame_time_us ? static_cast<double>(clock_us - *frame_time_us) : 0.0;
    timing_.lateness.add(late_us);
    if (late_us >= 1e6 / config_.camera.rate_hz) ++timing_.ticks_late_over_one_frame;
  }
  last_tick_start_us_ = clock_us;
  have_last_tick_ = true;

  {
    // What the link asked for between ticks, applied before this tick's frame.
    std::lock_guard<std::mutex> lock(command_mutex_);
    if (pending_reset_) {
      vehicle_->reset();
      state_.reset();
      pending_reset_ = false;
    }
    for (const SimulatorRequest& q : pending_simulator_) {
      using K = SimulatorRequest::Kind;
      if (q.kind == K::kPlace) {
        vehicle_->place(q.x_m, q.y_m, q.yaw_rad);
        state_.reset();  // the pose jumps: the filter starts again, as after a reset
      } else if (q.kind == K::kGust) {
        vehicle_->gust(q.speed_m_s, q.direction_rad, q.duration_s);
      } else {
        vehicle_->setWind(q.kind == K::kWindOn);
      }
    }
    pending_simulator_.clear();
    if (pending_colour_) {
      estimator_.setColourThresholds(*pending_colour_);
      pending_colour_.reset();
    }
  }
  vehicle_->poll(r.time_us);
  if (!camera_->grab(&frame_)) {
    VehicleCommand off;
    vehicle_->send(off, r.time_us);
    return false;
  }
  const auto frame_ready = SteadyClock::now();
  r.capture_us = usBetween(wall_start, frame_ready);
  r.exposure_time_us = frame_.exposure_time_us;
  r.frame_sequence = frame_.sequence;

  r.camera = camera_->health();

  PoseMeasurement measurement;
  measurement.exposure_time_s = static_cast<double>(r.exposure_time_us) * 1e-6;
  if (frame_.stalled) {
    // A stalled camera gives no measurement; the state estimate predicts and the flight
    // manager's pose-loss failsafe takes over as it would for a lost pattern.
    r.detect_us = r.pose_us = 0;
    r.pose_found = false;
    r.confidence = 0;
    r.estimator_reason = kCameraStalledReason;
  } else {
    const ImageView view{frame_.image.data, frame_.image.cols, frame_.image.rows,
                         static_cast<int>(frame_.image.step[0]), frame_.format};
    const Estimate& e = estimator_.process(view);
    r.detect_us = e.detect_us;
    r.pose_us = e.pose_us;
    r.pose_found = e.found;
    r.confidence = e.confidence;
    r.estimator_reason = e.reason;
    if (e.found) {
      r.T_world_body_est = e.T_world_body;
      r.markers_px = e.pose.image_px;
    }
    measurement.found = e.found;
    measurement.T_world_body = e.T_world_body;
    measurement.confidence = e.confidence;
  }

  const auto control_start = SteadyClock::now();
  const double now_s = static_cast<double>(r.time_us) * 1e-6;
  const StateEstimate& state =
      state_.update(now_s, measurement, vehicle_->accelerationWorld_m_s2());
  r.filter_accepted = state_.accepted();
  r.T_world_body_filtered = state.T_world_body;
  {
    std::lock_guard<std::mutex> lock(command_mutex_);
    // A crash the vehicle reports latches (also one after the motors were cut: a failsafe
    // descent's end, an emergency stop); one still flagged while a reset is pending, or in
    // idle after it, is the old one.
    const FlightState fs = flight_.state();
    if (!pending_reset_ && fs != FlightState::kIdle && fs != FlightState::kCrashed) {
      const std::string why = vehicle_->crashReason();
      if (!why.empty())
        flight_.vehicleCrashed("vehicle crashed: " + why + "; motors off until reset");
    }
    applyVehicleNotices();
    r.flight = flight_.update(now_s, state, link_alive);
    r.control = flight_.controller().status();
    r.velocity_world_m_s = flight_.velocityEstimate_world_m_s();
  }
  VehicleTickInput input;
  input.tick_time_us = r.time_us;
  input.estimate = &state;
  input.new_pose = state_.accepted();
  input.exposure_time_us = r.exposure_time_us;
  input.flight = &r.flight;
  vehicle_->observe(input, r.time_us);
  vehicle_->send(r.flight.command, r.time_us);
  const auto sent = SteadyClock::now();
  // Copied only when it changed (its texts rarely do; no allocation per tick).
  if (const AutopilotReport* a = vehicle_->autopilotReport()) {
    if (!r.autopilot || !(*r.autopilot == *a)) r.autopilot = *a;
  } else if (r.autopilot) {
    r.autopilot.reset();
  }
  r.control_us = usBetween(control_start, sent);
  r.latency_us = usBetween(frame_ready, sent);

  timing_.capture.add(r.capture_us);
  timing_.detect.add(r.detect_us);
  timing_.pose.add(r.pose_us);
  timing_.control.add(r.control_us);
  timing_.latency.add(r.latency_us);
  if (observer_) observer_(r);
  return true;
}

}  // namespace pingpose::agent
