#include "pingpose/gs/link_client.hpp"

#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>

#include <cmath>

#include "pingpose/gs/command_tracker.hpp"
#include "pingpose/gs/recording.hpp"
#include "pingpose/protocol/auth.hpp"

namespace pingpose::gs {

namespace {
std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s));
}
}  // namespace

std::optional<std::string> LinkClientConfig::validate() const {
  if (agent_host.empty()) return "link.agent_host: must not be empty";
  if (agent_port == 0) return "link.agent_port: must be in [1, 65535]";
  if (!(agent_timeout_s > 0)) return "link.agent_timeout_s: must be > 0";
  if (!(status_period_s > 0)) return "link.status_period_s: must be > 0";
  if (!(tick_period_s > 0)) return "link.tick_period_s: must be > 0";
  return std::nullopt;
}

LinkClient::LinkClient(LinkClientConfig config) : config_(std::move(config)) {}

LinkClient::~LinkClient() {
  stop();
}

std::optional<std::string> LinkClient::start() {
  if (running_) return "link already running";
  if (auto e = config_.validate()) return e;
  const std::string key_path =
      config_.key_path.empty() ? protocol::defaultKeyPath() : config_.key_path;
  auto key = protocol::loadKeyFile(key_path);
  if (!key) return key.error();

  io_ = std::make_unique<boost::asio::io_context>();
  protocol::GroundLinkConfig link_config;
  link_config.agent_host = config_.agent_host;
  link_config.agent_port = config_.agent_port;
  link_config.agent_timeout_s = config_.agent_timeout_s;
  link_ = std::make_unique<protocol::GroundLink>(*io_, link_config, key.value());
  link_->onDatagram([this](std::span<const std::uint8_t> datagram, const protocol::Endpoint& from,
                           protocol::DropReason drop) {
    if (auto r = recorder()) r->writeDatagram(r->nowUs(), datagram, toSourceAddress(from), drop);
  });
  link_->onState([this](const protocol::StateMessage& s) { queue_.push(s); });
  link_->onEvent([this](const protocol::Event& e) { queue_.push(e); });
  link_->onAutopilotStatus([this](const protocol::AutopilotStatus& a) { queue_.push(a); });
  link_->onThumbnail([this](const protocol::Thumbnail& t) { queue_.push(t); });
  link_->onConfig([this](const protocol::ConfigText& c) { queue_.push(c); });
  link_->onSchema([this](const protocol::ConfigText& c) {
    queue_.push(SchemaText{c.command_id, c.yaml});
  });
  link_->onAnyAck([this](const protocol::Ack& ack) {
    const auto it = ticket_of_command_.find(ack.command_id);
    if (it == ticket_of_command_.end()) return;
    CommandUpdate u;
    u.ticket = it->second;
    u.command_id = ack.command_id;
    u.kind = ack.kind;
    u.phase = CommandUpdate::Phase::kAck;
    u.ack = ack;
    queue_.push(std::move(u));
  });
  if (auto e = link_->open()) {
    link_.reset();
    io_.reset();
    return "cannot open the link to " + config_.agent_host + ":" +
           std::to_string(config_.agent_port) + ": " + *e;
  }
  timer_ = std::make_unique<boost::asio::steady_timer>(*io_);
  ever_connected_ = false;
  last_status_ = {};
  LinkStatus connecting;
  connecting.state = LinkStatus::State::kConnecting;
  connecting.diagnosis_text = link_->diagnose().text;
  queue_.push(connecting);
  running_ = true;
  scheduleTick();
  thread_ = std::thread([this] { io_->run(); });
  return std::nullopt;
}

void LinkClient::scheduleTick() {
  timer_->expires_after(seconds(config_.tick_period_s));
  timer_->async_wait([this](const boost::system::error_code& ec) {
    if (ec || !running_) return;
    link_->tick();
    const auto now = std::chrono::steady_clock::now();
    if (now - last_status_ >= seconds(config_.status_period_s)) {
      last_status_ = now;
      publishStatus();
    }
    scheduleTick();
  });
}

void LinkClient::publishStatus() {
  const protocol::GroundLinkStats s = link_->stats();
  LinkStatus status;
  // One source: connected is what the link's diagnosis says (alive, bound, stamps taken).
  const protocol::AgentDiagnosis d = link_->diagnose();
  const bool connected = d.status == protocol::AgentLinkStatus::kConnected;
  if (connected) ever_connected_ = true;
  status.state =
      connected ? LinkStatus::State::kConnected
                : (ever_connected_ ? LinkStatus::State::kLost : LinkStatus::State::kConnecting);
  status.state_rate_hz = s.state_rate_hz;
  status.loss_percent = s.loss_percent;
  status.rtt_ms = s.last_rtt_ms;
  status.since_heartbeat_s = s.since_agent_heartbeat_s;
  status.simulating = s.agent_heartbeat && s.agent_heartbeat->simulating;
  status.states_received = s.states_received;
  status.diagnosis = d.status;
  status.diagnosis_text = d.text;
  status.session_id = s.session_id;
  if (s.agent_heartbeat) {
    status.config_version = s.agent_heartbeat->config_version;
    status.agent_flight_state = s.agent_heartbeat->flight_state;
  }
  status.agent_link_stats = s.agent_link_stats;
  queue_.push(status);
}

void LinkClient::stop() {
  if (!running_.exchange(false)) return;
  boost::asio::post(*io_, [this] {
    timer_->cancel();
    link_->close();
    io_->stop();
  });
  if (thread_.joinable()) thread_.join();
  timer_.reset();
  link_.reset();
  io_.reset();
  ticket_of_command_.clear();
  LinkStatus stopped;
  stopped.state = LinkStatus::State::kDisconnected;
  queue_.push(stopped);
}

std::uint64_t LinkClient::sendCommand(const protocol::CommandBody& body) {
  if (!running_) return 0;
  const std::uint64_t ticket = next_ticket_++;
  boost::asio::post(*io_, [this, ticket, body] {
    const protocol::CommandKind kind = protocol::Command{0, body}.kind();
    // The timeout callback runs later on this thread, after the id is known.
    auto id_of = std::make_shared<std::uint32_t>(0);
    const std::uint32_t id = link_->sendCommand(
        body, [this, ticket, kind, id_of](const std::optional<protocol::Ack>& ack) {
          if (ack) return;  // answers arrive through onAnyAck
          if (auto r = recorder()) r->writeCommandTimeout(r->nowUs(), *id_of);
          CommandUpdate u;
          u.ticket = ticket;
          u.kind = kind;
          u.phase = CommandUpdate::Phase::kTimedOut;
          queue_.push(std::move(u));
        });
    *id_of = id;
    ticket_of_command_[id] = ticket;
    if (auto r = recorder()) {
      const std::uint64_t now_us = r->nowUs();
      r->writeCommand(now_us, protocol::Command{id, body});
      if (const auto* gains = std::get_if<protocol::SetGainsCmd>(&body))
        r->writeGainChange(now_us, session::GainChange{id, *gains});
    }
    // Ticket order is send order, so the tracker sees "sent" before any answer: answers are
    // processed by this thread only after this handler returns.
    CommandUpdate u;
    u.ticket = ticket;
    u.command_id = id;
    u.kind = kind;
    u.phase = CommandUpdate::Phase::kSent;
    u.description = describe(body);
    queue_.push(std::move(u));
  });
  return ticket;
}

}  // namespace pingpose::gs

namespace pingpose::gs {

void LinkClient::setRecorder(std::shared_ptr<session::SessionWriter> writer) {
  std::lock_guard<std::mutex> lock(recorder_mutex_);
  recorder_ = std::move(writer);
}

std::shared_ptr<session::SessionWriter> LinkClient::recorder() const {
  std::lock_guard<std::mutex> lock(recorder_mutex_);
  return recorder_;
}

}  // namespace pingpose::gs
