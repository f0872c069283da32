#include "pingpose/agent/telemetry.hpp"

#include "pingpose/common/image_cv.hpp"
#include "pingpose/protocol/codec.hpp"

#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace pingpose::agent {

namespace {

std::array<double, 3> arr(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}
protocol::PidTerms terms(const PidStatus& s) {
  return {s.p, s.i, s.d, s.output};
}

// The payload as the wire carries it, the time left out, and with the battery left out too.
void wireBytes(protocol::AutopilotStatus status, std::vector<std::uint8_t>* all,
               std::vector<std::uint8_t>* discrete) {
  status.time_us = 0;
  all->resize(protocol::kMaxDatagramBytes);
  all->resize(protocol::encodeUnsigned({}, status, *all));
  status.battery_voltage_v = status.battery_remaining_pct = 0;
  discrete->resize(protocol::kMaxDatagramBytes);
  discrete->resize(protocol::encodeUnsigned({}, status, *discrete));
}

}  // namespace

protocol::AutopilotStatus toAutopilotStatus(const AutopilotReport& r, std::uint64_t time_us) {
  using namespace protocol;
  AutopilotStatus a;
  a.time_us = time_us;
  a.connected = r.connected;
  a.armed = r.armed;
  a.system_status = r.system_status < kAutopilotSystemStatusCount
                        ? static_cast<AutopilotSystemStatus>(r.system_status)
                        : AutopilotSystemStatus::kUninit;
  a.landed_state = r.landed_state < kLandedStateCount ? static_cast<LandedState>(r.landed_state)
                                                      : LandedState::kUndefined;
  a.custom_mode = r.custom_mode;
  a.battery_voltage_v = r.battery_v;
  a.battery_remaining_pct = r.battery_remaining_pct >= 0
                                ? static_cast<double>(r.battery_remaining_pct)
                                : std::numeric_limits<double>::quiet_NaN();
  a.autopilot = r.autopilot;
  a.mode = r.mode;
  a.phase = r.phase;
  a.link = r.link;
  return a;
}

protocol::Severity severityFromMavlink(int s) {
  using protocol::Severity;
  if (s <= 2) return Severity::kCritical;
  if (s == 3) return Severity::kError;
  if (s == 4) return Severity::kWarning;
  if (s <= 6) return Severity::kInfo;
  return Severity::kDebug;
}

TelemetryBuilder::TelemetryBuilder(const Agent* agent, const TruthSource* truth,
                                   double thumbnail_rate_hz, int thumbnail_width_px,
                                   int thumbnail_height_px, int jpeg_quality)
    : agent_(agent),
      truth_(truth),
      jpeg_quality_(jpeg_quality),
      thumbnail_rate_hz_(thumbnail_rate_hz),
      thumbnail_w_(thumbnail_width_px),
      thumbnail_h_(thumbnail_height_px) {
  out_.events.reserve(16);
  queued_.reserve(16);
}

void TelemetryBuilder::setThumbnails(double rate_hz, int width_px, int height_px) {
  std::lock_guard<std::mutex> l(mutex_);
  thumbnail_rate_hz_ = rate_hz;
  thumbnail_w_ = width_px;
  thumbnail_h_ = height_px;
}

TelemetryBuilder::ThumbnailSettings TelemetryBuilder::thumbnails() {
  std::lock_guard<std::mutex> l(mutex_);
  return {thumbnail_rate_hz_, thumbnail_w_, thumbnail_h_};
}

void TelemetryBuilder::addEvent(protocol::Severity severity, std::string text) {
  std::lock_guard<std::mutex> l(mutex_);
  queued_.push_back({0, severity, std::move(text)});
}

void TelemetryBuilder::makeThumbnail(const TickRecord& r, int w, int h) {
  const CameraFrame& f = agent_->lastFrame();
  if (f.image.empty()) return;
  if (f.image.channels() == 1)
    cv::cvtColor(f.image, bgr_, bayerToBgrCode(f.format));
  else
    bgr_ = f.image;
  cv::resize(bgr_, small_, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  cv::imencode(".jpg", small_, jpeg_, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality_});
  protocol::Thumbnail t;
  t.time_us = r.exposure_time_us;
  t.width_px = static_cast<std::uint16_t>(w);
  t.height_px = static_cast<std::uint16_t>(h);
  t.jpeg = jpeg_;
  out_.thumbnail = std::move(t);
}

const TelemetryOutput& TelemetryBuilder::build(const TickRecord& r) {
  using namespace protocol;
  out_.heartbeat.reset();
  out_.thumbnail.reset();
  out_.events.clear();
  out_.autopilot.reset();
  StateMessage& m = out_.state;
  m.time_us = r.time_us;
  m.flight_state = r.flight.state;
  m.pose_valid = r.pose_found;
  m.markers_valid = r.pose_found;
  m.confidence = r.confidence;
  m.position_m = arr(r.T_world_body_est.translation());
  m.rpy_rad = arr(rollPitchYaw(r.T_world_body_est.linear()));
  m.velocity_m_s = arr(r.velocity_world_m_s);
  for (int i = 0; i < 4; ++i) m.markers_px[i] = {r.markers_px[i].x(), r.markers_px[i].y()};
  m.setpoint_position_m = arr(r.flight.setpoint.position_world_m);
  m.setpoint_yaw_rad = r.flight.setpoint.yaw_rad;
  m.pid[static_cast<int>(protocol::Axis::kRoll)] = terms(r.control.roll);
  m.pid[static_cast<int>(protocol::Axis::kPitch)] = terms(r.control.pitch);
  m.pid[static_cast<int>(protocol::Axis::kYaw)] = terms(r.control.yaw);
  m.pid[static_cast<int>(protocol::Axis::kThrust)] = terms(r.control.thrust);
  const VehicleCommand& c = r.flight.command;
  m.command = {c.roll_rad, c.pitch_rad, c.yaw_rate_rad_s, c.thrust_n, c.motors_on};
  m.timing = {r.detect_us, r.pose_us, r.control_us, r.capture_us + r.latency_us};
  if (truth_) {
    const VehicleTruth st = truth_->vehicleTruth();
    StateMessage::Truth t;
    t.position_m = arr(st.position_world_m);
    t.rpy_rad = arr(rollPitchYaw(st.q_world_body.toRotationMatrix()));
    m.truth = t;
  } else {
    m.truth.reset();
  }

  if (!have_heartbeat_ || r.time_us >= last_heartbeat_us_ + 1000000) {
    Heartbeat hb;
    hb.role = Role::kAgent;
    hb.flight_state = m.flight_state;
    hb.simulating = truth_ != nullptr;  // only a simulator knows the truth
    hb.uptime_ms = static_cast<std::uint32_t>(r.time_us / 1000);
    hb.config_version = agent_->configVersion();
    out_.heartbeat = hb;
    last_heartbeat_us_ = r.time_us;
    have_heartbeat_ = true;
  }
  double rate;
  int w, h;
  {
    std::lock_guard<std::mutex> l(mutex_);
    rate = thumbnail_rate_hz_;
    w = thumbnail_w_;
    h = thumbnail_h_;
    for (auto& e : queued_) {
      e.time_us = r.time_us;
      out_.events.push_back(std::move(e));
    }
    queued_.clear();
  }
  if (rate > 0 && (!have_thumbnail_ || r.time_us >= last_thumbnail_us_ + 1e6 / rate)) {
    makeThumbnail(r, w, h);
    last_thumbnail_us_ = r.time_us;
    have_thumbnail_ = true;
  }

  auto event = [&](Severity s, std::string text) {
    out_.events.push_back({r.time_us, s, std::move(text)});
  };
  // Every state change, also several between two ticks (arm and take-off sent at once).
  // A crash the vehicle reports reaches the operator as the change to crashed.
  agent_->forEachTransitionSince(&transitions_seen_, [&](const FlightManager::Transition& t) {
    const Severity s = t.to == pingpose::FlightState::kCrashed ? Severity::kCritical
                       : t.to == pingpose::FlightState::kFailsafe ||
                               t.to == pingpose::FlightState::kEmergencyStopped
                           ? Severity::kWarning
                           : Severity::kInfo;
    event(s, "flight state " + toString(t));
  });
  // The vehicle's own events (the autopilot's status texts, its link), marked as the vehicle's.
  agent_->forEachVehicleEventSince(&vehicle_events_seen_,
                                   [&](std::uint64_t, const VehicleEvent& e) {
                                     event(severityFromMavlink(e.severity), "vehicle: " + e.text);
                                   });
  if (r.autopilot) {
    AutopilotStatus a = toAutopilotStatus(*r.autopilot, r.time_us);
    wireBytes(a, &autopilot_now_, &autopilot_discrete_now_);
    const bool changed = autopilot_now_ != autopilot_sent_;
    const bool discrete_changed = autopilot_discrete_now_ != autopilot_discrete_sent_;
    if (!have_autopilot_ || out_.heartbeat || discrete_changed ||
        (changed && r.time_us >= autopilot_sent_us_ + kAutopilotMinPeriodUs)) {
      out_.autopilot = std::move(a);
      autopilot_sent_.swap(autopilot_now_);
      autopilot_discrete_sent_.swap(autopilot_discrete_now_);
      autopilot_sent_us_ = r.time_us;
      have_autopilot_ = true;
    }
  }
  // The camera's stalls and drops (live cameras, threaded_camera.hpp), with their counts;
  // drops at most once a second.
  if (r.camera.stalled && !camera_seen_.stalled) {
    event(Severity::kWarning, "camera stalled: no frame (stall " + std::to_string(r.camera.stalls) +
                                  ", " + std::to_string(r.camera.frames) + " frames so far)");
  } else if (!r.camera.stalled && camera_seen_.stalled) {
    event(Severity::kInfo, "camera resumed; longest gap " +
                               std::to_string(static_cast<int>(r.camera.longest_gap_s * 1000)) +
                               " ms");
  }
  camera_seen_.stalled = r.camera.stalled;
  if (r.camera.dropped > camera_seen_.dropped &&
      (!have_drop_event_ || r.time_us >= camera_drop_event_us_ + 1000000)) {
    event(Severity::kWarning,
          "camera dropped " + std::to_string(r.camera.dropped - camera_seen_.dropped) +
              " frames (" + std::to_string(r.camera.dropped) + " of " +
              std::to_string(r.camera.frames + r.camera.dropped) + " since start)");
    camera_seen_.dropped = r.camera.dropped;
    camera_drop_event_us_ = r.time_us;
    have_drop_event_ = true;
  }
  if (r.pose_found != last_found_) {
    event(r.pose_found ? Severity::kInfo : Severity::kWarning,
          r.pose_found ? std::string("pattern found")
                       : std::string("pattern lost: ") + r.estimator_reason);
    last_found_ = r.pose_found;
  }
  return out_;
}

}  // namespace pingpose::agent
