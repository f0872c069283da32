#include "pingpose/agent/link_server.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pingpose/protocol/auth.hpp"

namespace pingpose::agent {

namespace {

protocol::Ack fromResult(const CommandResult& r) {
  return r.accepted ? protocol::Ack::accepted(r.reason) : protocol::Ack::rejected(r.reason);
}

}  // namespace

std::uint64_t AgentTimeClock::stamp10us() const {
  return protocol::wallClockStamp10us();
}

LinkServer::LinkServer(const AgentConfig& config, Agent* agent, const Clock* clock,
                       TelemetryBuilder* telemetry)
    : config_(config), agent_(agent), telemetry_(telemetry), clock_(*clock) {}

Result<std::unique_ptr<LinkServer>> LinkServer::start(const AgentConfig& config, Agent* agent,
                                                      const Clock* clock,
                                                      TelemetryBuilder* telemetry) {
  using R = Result<std::unique_ptr<LinkServer>>;
  const LinkOptions& options = config.link;
  if (auto e = options.validate()) return R::failure(*e);
  const auto hp = parseListenAddress(options.listen);
  const std::string key_path =
      options.key_file.empty() ? protocol::defaultKeyPath() : options.key_file;
  auto key = protocol::loadOrCreateKeyFile(key_path);
  if (!key) return R::failure(key.error());
  std::unique_ptr<LinkServer> s(new LinkServer(config, agent, clock, telemetry));
  protocol::AgentLinkConfig lc;
  lc.listen_host = hp->host;
  lc.listen_port = hp->port;
  lc.bounds = config.commandBounds();
  // One take-off and set-point height range on the link and in the flight manager.
  const FlightManagerConfig& fc = agent->config().flight;
  lc.bounds.take_off_min_m = std::max(lc.bounds.take_off_min_m, fc.min_takeoff_height_m);
  lc.bounds.volume.z_max_m = std::min(lc.bounds.volume.z_max_m, fc.max_height_m);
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

protocol::Ack LinkServer::handle(const protocol::Command& command, const protocol::Sender& sender) {
  protocol::Ack ack = execute(command, sender);
  if (command_observer_) command_observer_(command, ack);
  return ack;
}

protocol::Ack LinkServer::awaitFinal(const CommandResult& started, const protocol::Command& command,
                                     const protocol::Sender& sender, const char* progress,
                                     FlightState during, FlightState until, const char* done_text) {
  using protocol::Ack;
  if (!started.accepted) return Ack::rejected(started.reason);
  std::lock_guard<std::mutex> l(mutex_);
  Ack done = Ack::done(done_text);
  done.command_id = command.id;
  done.kind = command.kind();
  pending_done_.push_back({sender, done, during, until, agent_->flight().transitionCount()});
  return Ack::inProgress(progress);
}

protocol::Ack LinkServer::execute(const protocol::Command& command,
                                  const protocol::Sender& sender) {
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
          return awaitFinal(fm.takeOff(c.height_m), command, sender, "taking off",
                            FlightState::kTakingOff, FlightState::kHovering, "hovering");
        } else if constexpr (std::is_same_v<T, LandCmd>) {
          return awaitFinal(fm.land(), command, sender, "landing", FlightState::kLanding,
                            FlightState::kLanded, "landed");
        } else if constexpr (std::is_same_v<T, ResetCmd>) {
          if (auto why = agent_->resetLocked()) return Ack::rejected(*why);
          return Ack::accepted(config_.vehicle == "sim"
                                   ? "reset: idle; the simulated vehicle is back at its start pose"
                                   : "reset: idle");
        } else if constexpr (std::is_same_v<T, HoldCmd>) {
          return fromResult(fm.hold());
        } else if constexpr (std::is_same_v<T, SetSetpointCmd>) {
          return fromResult(fm.setSetpoint(c.x_m, c.y_m, c.z_m, c.yaw_rad));
        } else if constexpr (std::is_same_v<T, SetGainsCmd>) {
          const pingpose::Axis axis = c.axis;
          PidGains g = fm.controller().pid(axis).gains();
          g.kp = c.kp;
          g.ki = c.ki;
          g.kd = c.kd;
          if (c.limits_given) {
            g.output_min = c.output_min;
            g.output_max = c.output_max;
            g.integral_limit = c.integral_limit;
          }
          if (auto err = g.validate(std::string("control.") + protocol::toString(c.axis)))
            return Ack::rejected(*err);
          fm.controller().setGains(axis, g);
          agent_->noteConfigChange();
          char text[160];
          std::snprintf(text, sizeof text, "gains %s set by %s:%u: kp %g ki %g kd %g",
                        protocol::toString(c.axis), sender.address.c_str(), sender.port, g.kp, g.ki,
                        g.kd);
          telemetry_->addEvent(Severity::kInfo, text);
          return Ack::accepted();
        } else if constexpr (std::is_same_v<T, GetConfigCmd>) {
          return Ack::accepted();
        } else if constexpr (std::is_same_v<T, SetThumbnailsCmd>) {
          telemetry_->setThumbnails(c.rate_hz, c.width_px, c.height_px);
          agent_->noteConfigChange();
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
          agent_->noteConfigChange();
          telemetry_->addEvent(Severity::kInfo, "colour thresholds set by " + sender.address + ":" +
                                                    std::to_string(sender.port));
          return Ack::accepted();
        } else if constexpr (std::is_same_v<T, SimulatorCmd>) {
          if (config_.vehicle != "sim")
            return Ack::rejected("simulator: no simulator behind this agent (vehicle.type " +
                                 config_.vehicle + ")");
          SimulatorRequest q;
          using K = SimulatorRequest::Kind;
          q.kind = c.action == SimAction::kPlace    ? K::kPlace
                   : c.action == SimAction::kWindOn ? K::kWindOn
                   : c.action == SimAction::kGust   ? K::kGust
                                                    : K::kWindOff;
          q.x_m = c.x_m;
          q.y_m = c.y_m;
          q.yaw_rad = c.yaw_rad;
          q.speed_m_s = c.speed_m_s;
          q.direction_rad = c.direction_rad;
          q.duration_s = c.duration_s;
          if (auto why = agent_->simulatorLocked(q)) return Ack::rejected(*why);
          const std::string what = "simulator " + std::string(toString(c.action)) + " by " +
                                   sender.address + ":" + std::to_string(sender.port);
          telemetry_->addEvent(Severity::kInfo, what);
          return Ack::accepted(toString(c.action));
        } else if constexpr (std::is_same_v<T, EmergencyStopCmd>) {
          fm.emergencyStop();
          return Ack::accepted("motors off");
        }
        return Ack::rejected("unknown command");
      },
      command.body);
}

Result<std::string> LinkServer::schemaYaml(std::uint16_t page) {
  // The schema does not change while the agent runs: built at the first request.
  static const Result<std::vector<std::string>> pages = [] {
    using R = Result<std::vector<std::string>>;
    auto keys = loadConfigSchema();
    if (!keys) return R::failure("get_schema: " + keys.error());
    return R(configSchemaPages(keys.value()));
  }();
  if (!pages) return Result<std::string>::failure(pages.error());
  if (page >= pages.value().size())
    return Result<std::string>::failure("get_schema: page = " + std::to_string(page) +
                                        " outside [0, " + std::to_string(pages.value().size() - 1) +
                                        "]");
  return pages.value()[page];
}

std::string LinkServer::configYaml() {
  std::lock_guard<std::mutex> lock(agent_->commandMutex());
  AgentConfig c = config_;
  const PositionController& pc = agent_->flight().controller();
  c.control.roll = pc.pid(pingpose::Axis::kRoll).gains();
  c.control.pitch = pc.pid(pingpose::Axis::kPitch).gains();
  c.control.yaw = pc.pid(pingpose::Axis::kYaw).gains();
  c.control.thrust = pc.pid(pingpose::Axis::kThrust).gains();
  c.estimator.detector.colour = agent_->estimator().config().detector.colour;
  const TelemetryBuilder::ThumbnailSettings th = telemetry_->thumbnails();
  c.link.thumbnail_rate_hz = th.rate_hz;
  c.link.thumbnail_width_px = th.width_px;
  c.link.thumbnail_height_px = th.height_px;
  return dumpAgentConfig(c);
}

namespace {
// The final ack of a take-off or land that transition t ended (t.from was its state): done,
// superseded by the command that ended it, or interrupted by the flight manager.
protocol::Ack finalAck(protocol::Ack done, FlightState until, const FlightManager::Transition& t) {
  if (t.to == until) return done;
  done.status = protocol::AckStatus::kRejected;
  done.reason =
      t.command ? std::string("superseded by ") + t.command : "interrupted: " + toString(t);
  return done;
}
}  // namespace

void LinkServer::afterTick(const TickRecord& r, const TelemetryOutput& t) {
  using namespace protocol;
  link_->sendState(t.state);
  sent_link_stats_.reset();
  // The autopilot's status before the counters: a station that has the counters of a
  // second has its autopilot status too.
  if (t.heartbeat) link_->sendHeartbeat(*t.heartbeat);
  if (t.autopilot) link_->sendAutopilotStatus(*t.autopilot);
  if (t.heartbeat) sent_link_stats_ = link_->sendLinkStats(r.time_us);
  if (t.thumbnail) link_->sendThumbnail(*t.thumbnail);
  for (const auto& e : t.events) link_->sendEvent(e);

  // Dropped datagrams, summed up at most every 5 s (agent time).
  if (r.time_us >= last_summary_us_ + 5000000) {
    const LinkCounters now = link_->counters();
    std::string text;
    std::uint64_t total = 0;
    for (int k = 1; k < kDropReasonCount; ++k) {
      const std::uint64_t n = now.dropped[k] - summarised_.dropped[k];
      if (!n) continue;
      total += n;
      const auto& from = now.last_dropped_from[k];
      text += (text.empty() ? "" : ", ") + std::string(toString(static_cast<DropReason>(k))) + " " +
              std::to_string(n) + " (last from " + protocol::toString(from) + ")";
    }
    if (total) {
      const std::string line =
          "link: dropped " + std::to_string(total) + " datagram(s) in the last 5 s: " + text;
      std::fprintf(stderr, "pingpose-agent: %s\n", line.c_str());
      telemetry_->addEvent(Severity::kWarning, line);
    }
    summarised_ = now;
    last_summary_us_ = r.time_us;
  }

  // Final acks of take-off and land, from the flight manager's transitions.
  std::vector<std::pair<Sender, Ack>> finished;
  agent_->forEachTransitionSince(
      &transitions_seen_, [&](std::uint64_t k, const FlightManager::Transition& tr) {
        std::lock_guard<std::mutex> l(mutex_);
        for (auto it = pending_done_.begin(); it != pending_done_.end();) {
          if (k >= it->after && tr.from == it->during) {
            finished.emplace_back(it->sender, finalAck(it->ack, it->until, tr));
            it = pending_done_.erase(it);
          } else {
            ++it;
          }
        }
      });
  std::lock_guard<std::mutex> l(mutex_);
  // Transitions that left the log before they were seen: decide on the state itself.
  for (auto it = pending_done_.begin(); it != pending_done_.end();) {
    if (it->after < transitions_seen_ && r.flight.state != it->during) {
      FlightManager::Transition tr{it->during, r.flight.state, "state changed", nullptr};
      finished.emplace_back(it->sender, finalAck(it->ack, it->until, tr));
      it = pending_done_.erase(it);
    } else {
      ++it;
    }
  }
  for (auto& [sender, a] : finished) {
    link_->updateAck(sender, a);
    resends_.push_back({sender, a, 3, r.time_us + 100000});
  }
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
}

}  // namespace pingpose::agent
