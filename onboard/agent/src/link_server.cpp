#include "pingpose/agent/link_server.hpp"

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pingpose/protocol/auth.hpp"

namespace pingpose::agent {

namespace {

protocol::FlightState toWire(FlightState s) {
  switch (s) {
    case pingpose::FlightState::kIdle:
      return protocol::FlightState::kIdle;
    case pingpose::FlightState::kArmed:
      return protocol::FlightState::kArmed;
    case pingpose::FlightState::kTakingOff:
      return protocol::FlightState::kTakingOff;
    case pingpose::FlightState::kHovering:
      return protocol::FlightState::kHovering;
    case pingpose::FlightState::kLanding:
      return protocol::FlightState::kLanding;
    case pingpose::FlightState::kLanded:
      return protocol::FlightState::kLanded;
    case pingpose::FlightState::kFailsafe:
      return protocol::FlightState::kFailsafe;
  }
  return protocol::FlightState::kIdle;
}

std::array<double, 3> arr(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

protocol::PidTerms terms(const PidStatus& s) {
  return {s.p, s.i, s.d, s.output};
}

protocol::Ack fromResult(const CommandResult& r) {
  return r.accepted ? protocol::Ack::accepted(r.reason) : protocol::Ack::rejected(r.reason);
}

}  // namespace

std::uint64_t AgentTimeClock::stamp10us() const {
  return protocol::wallClockStamp10us();
}

LinkServer::LinkServer(const LinkOptions& options, Agent* agent, const Clock* clock, SimWorld* sim)
    : options_(options),
      agent_(agent),
      sim_(sim),
      clock_(*clock),
      thumbnail_rate_hz_(options.thumbnail_rate_hz),
      thumbnail_w_(options.thumbnail_width_px),
      thumbnail_h_(options.thumbnail_height_px) {}

Result<std::unique_ptr<LinkServer>> LinkServer::start(const LinkOptions& options, Agent* agent,
                                                      const Clock* clock, SimWorld* sim) {
  using R = Result<std::unique_ptr<LinkServer>>;
  if (auto e = options.validate()) return R::failure(*e);
  const auto hp = parseHostPort(options.listen);
  const std::string key_path =
      options.key_file.empty() ? protocol::defaultKeyPath() : options.key_file;
  auto key = protocol::loadOrCreateKeyFile(key_path);
  if (!key) return R::failure(key.error());
  std::unique_ptr<LinkServer> s(new LinkServer(options, agent, clock, sim));
  protocol::AgentLinkConfig lc;
  lc.listen_host = hp->first;
  lc.listen_port = hp->second;
  lc.bounds = options.bounds;
  // "Heard since the last tick": the flight manager measures the silence itself
  // (flight.link_timeout_s), so the link's own window is just over one frame.
  lc.link_timeout_s = 1.5 / agent->config().camera.rate_hz;
  s->link_ = std::make_unique<protocol::AgentLink>(s->io_, lc, key.value(), *s, s->clock_);
  if (auto err = s->link_->open()) return R::failure("link.listen " + options.listen + ": " + *err);
  s->thread_ = std::thread([srv = s.get()] {
    auto guard = boost::asio::make_work_guard(srv->io_);
    srv->io_.run();
  });
  return R(std::move(s));
}

LinkServer::~LinkServer() {
  io_.stop();
  if (thread_.joinable()) thread_.join();
  link_->close();
}

void LinkServer::sendEvent(protocol::Severity severity, const std::string& text) {
  protocol::Event e;
  e.time_us = agent_->last().time_us;
  e.severity = severity;
  e.text = text;
  link_->sendEvent(e);
}

protocol::Ack LinkServer::handle(const protocol::Command& command, const protocol::Sender& sender) {
  using namespace protocol;
  std::lock_guard<std::mutex> lock(agent_->commandMutex());
  FlightManager& fm = agent_->flight();
  return std::visit(
      [&](const auto& c) -> Ack {
        using T = std::decay_t<decltype(c)>;
        if constexpr (std::is_same_v<T, ArmCmd>) {
          return fromResult(fm.arm());
        } else if constexpr (std::is_same_v<T, DisarmCmd>) {
          return fromResult(fm.disarm());
        } else if constexpr (std::is_same_v<T, TakeOffCmd>) {
          const CommandResult r = fm.takeOff(c.height_m);
          if (!r.accepted) return Ack::rejected(r.reason);
          std::lock_guard<std::mutex> l(mutex_);
          Ack done = Ack::done("hovering");
          done.command_id = command.id;
          done.kind = command.kind();
          pending_done_.push_back({sender, done, pingpose::FlightState::kHovering});
          return Ack::inProgress("taking off");
        } else if constexpr (std::is_same_v<T, LandCmd>) {
          const CommandResult r = fm.land();
          if (!r.accepted) return Ack::rejected(r.reason);
          std::lock_guard<std::mutex> l(mutex_);
          Ack done = Ack::done("landed");
          done.command_id = command.id;
          done.kind = command.kind();
          pending_done_.push_back({sender, done, pingpose::FlightState::kLanded});
          return Ack::inProgress("landing");
        } else if constexpr (std::is_same_v<T, HoldCmd>) {
          return fromResult(fm.hold());
        } else if constexpr (std::is_same_v<T, SetSetpointCmd>) {
          return fromResult(fm.setSetpoint(c.x_m, c.y_m, c.z_m, c.yaw_rad));
        } else if constexpr (std::is_same_v<T, SetGainsCmd>) {
          const pingpose::Axis axis = static_cast<pingpose::Axis>(static_cast<int>(c.axis));
          PidGains g = fm.controller().pid(axis).gains();
          g.kp = c.kp;
          g.ki = c.ki;
          g.kd = c.kd;
          if (c.limits_given) {
            g.output_min = c.output_min;
            g.output_max = c.output_max;
            g.integral_limit = c.integrator_limit;
          }
          if (auto err = g.validate(std::string("gains.") + toString(c.axis)))
            return Ack::rejected(*err);
          fm.controller().setGains(axis, g);
          return Ack::accepted();
        } else if constexpr (std::is_same_v<T, GetConfigCmd>) {
          return Ack::accepted();
        } else if constexpr (std::is_same_v<T, SetThumbnailsCmd>) {
          std::lock_guard<std::mutex> l(mutex_);
          thumbnail_rate_hz_ = c.rate_hz;
          thumbnail_w_ = c.width_px;
          thumbnail_h_ = c.height_px;
          return Ack::accepted();
        } else if constexpr (std::is_same_v<T, SetColourThresholdsCmd>) {
          ColourThresholds t;
          t.hue_min_deg = c.hue_min_deg;
          t.hue_max_deg = c.hue_max_deg;
          t.min_saturation = c.min_saturation;
          t.min_value = c.min_value;
          if (auto err = t.validate()) return Ack::rejected(*err);
          // The detector runs on the agent's thread: applied before its next frame.
          agent_->requestColourThresholdsLocked(t);
          return Ack::accepted();
        } else if constexpr (std::is_same_v<T, EmergencyStopCmd>) {
          fm.emergencyStop();
          return Ack::accepted("motors off");
        }
        return Ack::rejected("unknown command");
      },
      command.body);
}

std::string LinkServer::configYaml() {
  std::lock_guard<std::mutex> lock(agent_->commandMutex());
  AgentConfig c = agent_->config();
  const PositionController& pc = agent_->flight().controller();
  c.control.roll = pc.pid(pingpose::Axis::kRoll).gains();
  c.control.pitch = pc.pid(pingpose::Axis::kPitch).gains();
  c.control.yaw = pc.pid(pingpose::Axis::kYaw).gains();
  c.control.thrust = pc.pid(pingpose::Axis::kThrust).gains();
  c.estimator.detector.colour = agent_->estimator().config().detector.colour;
  return dumpAgentConfig(c);
}

void LinkServer::sendThumbnail(const TickRecord& r) {
  const CameraFrame& f = agent_->lastFrame();
  if (f.image.empty()) return;
  int w, h;
  {
    std::lock_guard<std::mutex> l(mutex_);
    w = thumbnail_w_;
    h = thumbnail_h_;
  }
  if (f.image.channels() == 1) {
    cv::cvtColor(f.image, bgr_, sim::bayerToBgrCode(f.format));
  } else {
    bgr_ = f.image;
  }
  cv::resize(bgr_, small_, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  cv::imencode(".jpg", small_, jpeg_, {cv::IMWRITE_JPEG_QUALITY, options_.jpeg_quality});
  protocol::Thumbnail t;
  t.time_us = r.exposure_time_us;
  t.width_px = static_cast<std::uint16_t>(w);
  t.height_px = static_cast<std::uint16_t>(h);
  t.jpeg = jpeg_;
  link_->sendThumbnail(t);
}

void LinkServer::afterTick(const TickRecord& r) {
  using namespace protocol;
  StateMessage m;
  m.time_us = r.time_us;
  m.flight_state = toWire(r.flight.state);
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
  if (sim_) {
    const auto& st = sim_->vehicle().state();
    StateMessage::Truth t;
    t.position_m = arr(st.position_world_m);
    t.rpy_rad = arr(rollPitchYaw(st.q_world_body.toRotationMatrix()));
    m.truth = t;
  }
  link_->sendState(m);

  if (!have_heartbeat_ || r.time_us >= last_heartbeat_us_ + 1000000) {
    Heartbeat hb;
    hb.role = Role::kAgent;
    hb.flight_state = m.flight_state;
    hb.simulating = sim_ != nullptr;
    hb.uptime_ms = static_cast<std::uint32_t>(r.time_us / 1000);
    link_->sendHeartbeat(hb);
    last_heartbeat_us_ = r.time_us;
    have_heartbeat_ = true;
  }
  double rate;
  {
    std::lock_guard<std::mutex> l(mutex_);
    rate = thumbnail_rate_hz_;
  }
  if (rate > 0 && (!have_thumbnail_ || r.time_us >= last_thumbnail_us_ + 1e6 / rate)) {
    sendThumbnail(r);
    last_thumbnail_us_ = r.time_us;
    have_thumbnail_ = true;
  }

  if (r.flight.state != last_state_) {
    std::string text = std::string("flight state ") + toString(last_state_) + " -> " +
                       toString(r.flight.state) + " (" + agent_->flight().lastTransitionReason() +
                       ")";
    sendEvent(
        r.flight.state == pingpose::FlightState::kFailsafe ? Severity::kWarning : Severity::kInfo,
        text);
    last_state_ = r.flight.state;
  }
  if (r.pose_found != last_found_) {
    sendEvent(r.pose_found ? Severity::kInfo : Severity::kWarning,
              r.pose_found ? "pattern found" : std::string("pattern lost: ") + r.estimator_reason);
    last_found_ = r.pose_found;
  }
  if (sim_ && sim_->vehicle().state().crashed && !was_crashed_) {
    sendEvent(Severity::kCritical,
              std::string("simulator: crash: ") + sim_->vehicle().state().crash_reason);
    was_crashed_ = true;
  }
  // Finish take-off / land acks.
  std::lock_guard<std::mutex> l(mutex_);
  for (auto it = resends_.begin(); it != resends_.end();) {
    if (r.time_us >= it->next_us) {
      link_->updateAck(it->sender, it->ack);
      it->next_us = r.time_us + 100000;
      if (--it->left == 0) {
        it = resends_.erase(it);
        continue;
      }
    }
    ++it;
  }
  for (auto it = pending_done_.begin(); it != pending_done_.end();) {
    const bool reached =
        r.flight.state == it->until || (it->until == pingpose::FlightState::kLanded &&
                                        r.flight.state == pingpose::FlightState::kIdle);
    const bool aborted = r.flight.state == pingpose::FlightState::kFailsafe ||
                         (it->until == pingpose::FlightState::kHovering &&
                          (r.flight.state == pingpose::FlightState::kLanding ||
                           r.flight.state == pingpose::FlightState::kIdle));
    if (reached || aborted) {
      Ack a = it->ack;
      if (!reached) {
        a.status = AckStatus::kRejected;
        a.reason = std::string("interrupted: ") + toString(r.flight.state);
      }
      link_->updateAck(it->sender, a);
      resends_.push_back({it->sender, a, 3, r.time_us + 100000});
      it = pending_done_.erase(it);
    } else {
      ++it;
    }
  }
}

}  // namespace pingpose::agent
