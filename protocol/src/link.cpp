#include "pingpose/protocol/link.hpp"

#include <boost/asio/buffer.hpp>
#include <boost/asio/ip/address.hpp>

#include <algorithm>
#include <cmath>

namespace pingpose::protocol {

namespace asio = boost::asio;
using udp = asio::ip::udp;

namespace {

std::chrono::nanoseconds seconds(double s) {
  return std::chrono::nanoseconds(static_cast<std::int64_t>(s * 1e9));
}

double msBetween(SteadyTime a, SteadyTime b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

std::optional<Endpoint> resolve(asio::io_context& io, const std::string& host, std::uint16_t port,
                                std::string* error) {
  boost::system::error_code ec;
  const auto addr = asio::ip::make_address(host, ec);
  if (!ec) return Endpoint(addr, port);
  udp::resolver resolver(io);
  auto results = resolver.resolve(udp::v4(), host, std::to_string(port), ec);
  if (ec || results.empty()) {
    if (error) *error = "cannot resolve " + host + ": " + ec.message();
    return std::nullopt;
  }
  return results.begin()->endpoint();
}

}  // namespace

Clock& systemClock() {
  static SystemClock clock;
  return clock;
}

std::uint64_t LinkCounters::droppedTotal() const {
  std::uint64_t n = 0;
  for (auto d : dropped) n += d;
  return n;
}

LinkStats LinkCounters::toMessage(std::uint64_t time_us, std::size_t ground_stations) const {
  auto u32 = [](std::uint64_t v) {
    return static_cast<std::uint32_t>(std::min<std::uint64_t>(v, 0xFFFFFFFFu));
  };
  LinkStats m;
  m.time_us = time_us;
  m.ground_stations = static_cast<std::uint8_t>(std::min<std::size_t>(ground_stations, 255));
  m.received = u32(received);
  m.accepted = u32(accepted);
  m.duplicate_commands = u32(duplicate_commands);
  for (int r = 1; r < kDropReasonCount; ++r) m.dropped.push_back(u32(dropped[r]));
  return m;
}

std::string toString(const Endpoint& endpoint) {
  boost::system::error_code ec;
  const std::string a = endpoint.address().to_string(ec);
  return (endpoint.address().is_v6() ? "[" + a + "]" : a) + ":" + std::to_string(endpoint.port());
}

const char* toString(AgentLinkStatus status) {
  switch (status) {
    case AgentLinkStatus::kConnecting:
      return "connecting";
    case AgentLinkStatus::kConnected:
      return "connected";
    case AgentLinkStatus::kNoAgent:
      return "no_agent";
    case AgentLinkStatus::kNoAnswer:
      return "no_answer";
    case AgentLinkStatus::kKeyRejected:
      return "key_rejected";
    case AgentLinkStatus::kStampRejected:
      return "stamp_rejected";
    case AgentLinkStatus::kLost:
      return "lost";
  }
  return "?";
}

void LossyFilter::send(std::span<const std::uint8_t> datagram, const Endpoint& to,
                       const EmitFn& emit) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (u(rng_) < config_.drop_probability) {
    ++dropped_;
  } else if (!held_ && u(rng_) < config_.reorder_probability) {
    held_.emplace(std::vector<std::uint8_t>(datagram.begin(), datagram.end()), to);
    ++reordered_;
    return;  // goes out after the next datagram
  } else {
    emit(datagram, to);
    if (u(rng_) < config_.duplicate_probability) {
      ++duplicated_;
      emit(datagram, to);
    }
  }
  if (held_) {
    auto held = std::move(*held_);
    held_.reset();
    emit(held.first, held.second);
  }
}

// ---------------------------------------------------------------------------------------
// AgentLink

std::optional<std::string> AgentLinkConfig::validate() const {
  if (!(ground_station_timeout_s > 0)) return "link.ground_station_timeout_s must be positive";
  if (!(link_timeout_s > 0)) return "link.link_timeout_s must be positive";
  if (max_ground_stations < 1) return "link.max_ground_stations must be at least 1";
  if (ack_cache_size < 1) return "link.ack_cache_size must be at least 1";
  if (sender_id && *sender_id == 0) return "link.sender_id must not be 0";
  if (auto e = bounds.validate()) return e;
  return verifier.validate();
}

AgentLink::AgentLink(asio::io_context& io, AgentLinkConfig config, const Key& key,
                     CommandHandler& handler, Clock& clock)
    : io_(io),
      config_(std::move(config)),
      handler_(handler),
      clock_(clock),
      socket_(io),
      signer_(key, config_.sender_id ? *config_.sender_id : randomSenderId()),
      verifier_(key, config_.verifier),
      started_(clock.steadyNow()),
      session_id_(config_.session_id && *config_.session_id ? *config_.session_id
                                                            : randomSessionId()) {
  heartbeat_.role = Role::kAgent;
  heartbeat_.session_id = session_id_;
}

AgentLink::~AgentLink() {
  close();
}

std::optional<std::string> AgentLink::open() {
  if (auto e = config_.validate()) return e;
  std::string error;
  auto ep = resolve(io_, config_.listen_host, config_.listen_port, &error);
  if (!ep) return error;
  boost::system::error_code ec;
  socket_.open(ep->protocol(), ec);
  if (!ec) socket_.bind(*ep, ec);
  if (ec) {
    socket_.close();
    return "cannot listen on " + config_.listen_host + ":" + std::to_string(config_.listen_port) +
           ": " + ec.message();
  }
  startReceive();
  return std::nullopt;
}

void AgentLink::close() {
  boost::system::error_code ec;
  socket_.close(ec);
}

std::uint16_t AgentLink::localPort() const {
  boost::system::error_code ec;
  const auto ep = socket_.local_endpoint(ec);
  return ec ? 0 : ep.port();
}

std::size_t AgentLink::poll() {
  if (io_.stopped()) io_.restart();
  return io_.poll();
}

void AgentLink::setSendFilter(DatagramFilter* filter) {
  std::lock_guard lock(mutex_);
  filter_ = filter;
}

void AgentLink::startReceive() {
  socket_.async_receive_from(asio::buffer(rx_buffer_), rx_from_,
                             [this](const boost::system::error_code& ec, std::size_t n) {
                               // Checked first: after close() or destruction `this` must not
                               // be touched.
                               if (ec == asio::error::operation_aborted) return;
                               if (!ec) onDatagram(n);
                               if (socket_.is_open()) startReceive();
                             });
}

void AgentLink::emitLocked(std::size_t bytes, const Endpoint& to) {
  auto out = [this](std::span<const std::uint8_t> d, const Endpoint& ep) {
    boost::system::error_code ec;
    socket_.send_to(asio::buffer(d.data(), d.size()), ep, 0, ec);
    if (ec)
      ++counters_.send_errors;
    else
      ++counters_.sent;
  };
  const std::span<const std::uint8_t> d(tx_buffer_.data(), bytes);
  if (filter_)
    filter_->send(d, to, out);
  else
    out(d, to);
}

void AgentLink::sendMessageLocked(const Message& message, GroundStation& to) {
  if (!socket_.is_open()) return;
  const std::size_t n =
      signer_.sealNumbered(message, clock_.stamp10us(), tx_buffer_, to.tx_sequence++);
  if (n) emitLocked(n, to.endpoint);
}

void AgentLink::broadcastLocked(const Message& message, SteadyTime now) {
  const auto timeout = seconds(config_.ground_station_timeout_s);
  for (auto it = ground_stations_.begin(); it != ground_stations_.end();) {
    if (now - it->second.last_heard > timeout) {
      it = ground_stations_.erase(it);
    } else {
      if (it->second.bound) sendMessageLocked(message, it->second);
      ++it;
    }
  }
}

void AgentLink::sendState(const StateMessage& state) {
  std::lock_guard lock(mutex_);
  broadcastLocked(state, clock_.steadyNow());
}

void AgentLink::sendHeartbeat(const Heartbeat& heartbeat) {
  std::lock_guard lock(mutex_);
  heartbeat_ = heartbeat;
  heartbeat_.role = Role::kAgent;
  heartbeat_.session_id = session_id_;
  broadcastLocked(heartbeat_, clock_.steadyNow());
}

LinkStats AgentLink::sendLinkStats(std::uint64_t time_us) {
  std::lock_guard lock(mutex_);
  const SteadyTime now = clock_.steadyNow();
  LinkStats stats = counters_.toMessage(time_us, liveLocked(now, config_.ground_station_timeout_s));
  broadcastLocked(stats, now);
  return stats;
}

std::size_t AgentLink::liveLocked(SteadyTime now, double window_s) const {
  const auto window = seconds(window_s);
  return static_cast<std::size_t>(std::count_if(
      ground_stations_.begin(), ground_stations_.end(),
      [&](const auto& g) { return g.second.bound && now - g.second.last_heard <= window; }));
}

void AgentLink::sendOnceLocked(const Message& message, const Endpoint& to) {
  if (!socket_.is_open()) return;
  const std::size_t n =
      signer_.sealNumbered(message, clock_.stamp10us(), tx_buffer_, once_sequence_++);
  if (n) emitLocked(n, to);
}

void AgentLink::dropLocked(const Verified& v, std::size_t bytes) {
  const auto r = static_cast<int>(v.reason);
  ++counters_.dropped[r];
  counters_.last_dropped_from[r] = rx_from_;
  // Notices answer only datagrams that carry this protocol's header and failed on
  // authentication, never more bytes than they came with, rate-limited: no reflector.
  const bool auth_failure = v.reason == DropReason::kBadTag || v.reason == DropReason::kReplayed ||
                            v.reason == DropReason::kFutureStamp ||
                            v.reason == DropReason::kUnbound || v.reason == DropReason::kBadVersion;
  constexpr std::size_t kNoticeBytes = kHeaderBytes + 12 + kTagBytes;
  if (!auth_failure || !v.header || bytes < kNoticeBytes) return;
  const SteadyTime now = clock_.steadyNow();
  // A duplicated or reordered datagram of a station served right now is no clock problem:
  // telling it "replayed" would only mislead its operator.
  if (v.reason == DropReason::kReplayed) {
    auto gs = ground_stations_.find(v.header->sender_id);
    if (gs != ground_stations_.end() && gs->second.bound &&
        now - gs->second.last_heard < std::chrono::seconds(1))
      return;
  }
  auto last = notice_last_.find(rx_from_);
  if (last != notice_last_.end() && now - last->second < std::chrono::seconds(1)) return;
  while (!notice_times_.empty() && now - notice_times_.front() >= std::chrono::seconds(1))
    notice_times_.pop_front();
  if (static_cast<double>(notice_times_.size()) >= config_.notice_rate_max_hz) return;
  if (notice_last_.size() >= 256) {
    for (auto it = notice_last_.begin(); it != notice_last_.end();)
      it = now - it->second >= std::chrono::seconds(1) ? notice_last_.erase(it) : std::next(it);
    if (notice_last_.size() >= 256) return;
  }
  notice_last_[rx_from_] = now;
  notice_times_.push_back(now);
  Notice notice;
  notice.reason = static_cast<std::uint8_t>(v.reason);
  notice.dropped_type = static_cast<std::uint8_t>(v.header->type);
  notice.session_id = session_id_;
  sendOnceLocked(notice, rx_from_);
  ++counters_.notices_sent;
}

AgentLink::GroundStation& AgentLink::registerLocked(std::uint16_t sender_id, SteadyTime now,
                                                    bool bound) {
  auto gs = ground_stations_.find(sender_id);
  if (gs == ground_stations_.end()) {
    if (ground_stations_.size() >= config_.max_ground_stations) {
      auto stalest = std::min_element(
          ground_stations_.begin(), ground_stations_.end(),
          [](const auto& a, const auto& b) { return a.second.last_heard < b.second.last_heard; });
      ground_stations_.erase(stalest);
    }
    gs = ground_stations_.emplace(sender_id, GroundStation{rx_from_, now, 0}).first;
  }
  gs->second.endpoint = rx_from_;
  if (bound) {
    gs->second.last_heard = now;
    gs->second.bound = true;
  }
  return gs->second;
}

void AgentLink::sendEvent(const Event& event) {
  std::lock_guard lock(mutex_);
  broadcastLocked(event, clock_.steadyNow());
}

void AgentLink::sendAutopilotStatus(const AutopilotStatus& status) {
  std::lock_guard lock(mutex_);
  broadcastLocked(status, clock_.steadyNow());
}

void AgentLink::sendThumbnail(const Thumbnail& thumbnail) {
  const auto blob = encodeThumbnailBlob(thumbnail);
  std::lock_guard lock(mutex_);
  const auto fragments = splitBlob(ContentType::kThumbnail, next_transfer_id_++, blob);
  const SteadyTime now = clock_.steadyNow();
  for (const auto& f : fragments) broadcastLocked(f, now);
}

void AgentLink::rememberAckLocked(std::uint16_t sender_id, const Ack& ack) {
  const auto key = std::make_pair(sender_id, ack.command_id);
  // A final status stays: an in_progress stored after it (the network thread's, racing the
  // agent thread's final ack) would be answered to repeats.
  if (auto it = ack_cache_.find(key);
      it != ack_cache_.end() && ack.status == AckStatus::kInProgress &&
      (it->second.status == AckStatus::kDone || it->second.status == AckStatus::kRejected))
    return;
  if (ack_cache_.insert_or_assign(key, ack).second) {
    ack_order_.push_back(key);
    while (ack_order_.size() > config_.ack_cache_size) {
      ack_cache_.erase(ack_order_.front());
      ack_order_.pop_front();
    }
  }
}

void AgentLink::updateAck(const Sender& sender, const Ack& ack) {
  std::lock_guard lock(mutex_);
  rememberAckLocked(sender.sender_id, ack);
  auto it = ground_stations_.find(sender.sender_id);
  if (it != ground_stations_.end()) sendMessageLocked(ack, it->second);
}

void AgentLink::sendText(std::uint16_t sender_id, std::uint32_t command_id, ContentType content,
                         const std::string& text) {
  const auto blob = encodeConfigBlob({command_id, text});
  std::lock_guard lock(mutex_);
  auto it = ground_stations_.find(sender_id);
  if (it == ground_stations_.end()) return;
  for (const auto& f : splitBlob(content, next_transfer_id_++, blob))
    sendMessageLocked(f, it->second);
}

void AgentLink::onDatagram(std::size_t bytes) {
  std::unique_lock lock(mutex_);
  ++counters_.received;
  Verified v = verifier_.open({rx_buffer_.data(), bytes}, clock_.stamp10us(), session_id_);
  const SteadyTime now = clock_.steadyNow();
  if (v.reason == DropReason::kMalformed && !v.bound && !v.malformed_command.empty()) {
    v.reason = DropReason::kUnbound;  // not bound to this run: not answered with an ack
    dropLocked(v, bytes);
    return;
  }
  if (v.reason == DropReason::kMalformed && v.bound && !v.malformed_command.empty()) {
    // Authentic and bound to this run, but its arguments do not parse: answered, not run.
    ++counters_.dropped[static_cast<int>(DropReason::kMalformed)];
    counters_.last_dropped_from[static_cast<int>(DropReason::kMalformed)] = rx_from_;
    const std::uint16_t sender_id = v.header->sender_id;
    GroundStation& gs = registerLocked(sender_id, now, true);
    Ack ack = Ack::rejected(v.malformed_command);
    ack.command_id = v.malformed_command_id;
    ack.kind = static_cast<CommandKind>(v.malformed_command_kind);
    rememberAckLocked(sender_id, ack);
    sendMessageLocked(ack, gs);
    return;
  }
  if (v.reason != DropReason::kNone) {
    dropLocked(v, bytes);
    return;
  }
  const Header& header = v.datagram->header;
  const Message& message = v.datagram->message;
  const auto* hb = std::get_if<Heartbeat>(&message);
  const auto* cmd = std::get_if<Command>(&message);
  if (!(hb && hb->role == Role::kGroundStation) && !cmd) {
    ++counters_.dropped[static_cast<int>(DropReason::kUnexpected)];
    counters_.last_dropped_from[static_cast<int>(DropReason::kUnexpected)] = rx_from_;
    return;
  }
  if (!v.bound) {
    if (hb) {
      // A hello: answered with this run's heartbeat (and its session id); it neither
      // registers the station for telemetry nor keeps the link alive.
      ++counters_.accepted;
      heartbeat_.uptime_ms = static_cast<std::uint32_t>(
          std::chrono::duration_cast<std::chrono::milliseconds>(now - started_).count());
      // Numbered in the station's sequence when it has an entry; a hello never evicts one.
      if (ground_stations_.count(header.sender_id) ||
          ground_stations_.size() < config_.max_ground_stations)
        sendMessageLocked(heartbeat_, registerLocked(header.sender_id, now, false));
      else
        sendOnceLocked(heartbeat_, rx_from_);
      return;
    }
    v.reason = DropReason::kUnbound;  // a command must be bound to this run
    dropLocked(v, bytes);
    return;
  }
  ++counters_.accepted;
  GroundStation* gs = &registerLocked(header.sender_id, now, true);
  if (!cmd) return;

  const std::uint16_t sender_id = header.sender_id;
  auto cached = ack_cache_.find({sender_id, cmd->id});
  if (cached != ack_cache_.end()) {
    // A repeat: answer again, never execute again.
    ++counters_.duplicate_commands;
    const Ack ack = cached->second;
    sendMessageLocked(ack, *gs);
    if (cmd->kind() == CommandKind::kGetConfig && ack.status != AckStatus::kRejected) {
      lock.unlock();
      sendText(sender_id, cmd->id, ContentType::kConfig, handler_.configYaml());
    } else if (cmd->kind() == CommandKind::kGetSchema && ack.status != AckStatus::kRejected) {
      lock.unlock();
      if (auto schema = handler_.schemaYaml(std::get<GetSchemaCmd>(cmd->body).page))
        sendText(sender_id, cmd->id, ContentType::kSchema, schema.value());
    }
    return;
  }

  Ack ack;
  const bool estop = cmd->kind() == CommandKind::kEmergencyStop;
  std::optional<std::string> invalid = estop ? std::nullopt : checkCommand(*cmd, config_.bounds);
  if (invalid) {
    ack = Ack::rejected(*invalid);
  } else if (cmd->kind() == CommandKind::kGetConfig) {
    ack = Ack::done();
    lock.unlock();
    sendText(sender_id, cmd->id, ContentType::kConfig, handler_.configYaml());
    lock.lock();
  } else if (cmd->kind() == CommandKind::kGetSchema) {
    lock.unlock();
    if (auto schema = handler_.schemaYaml(std::get<GetSchemaCmd>(cmd->body).page)) {
      ack = Ack::done();
      sendText(sender_id, cmd->id, ContentType::kSchema, schema.value());
    } else {
      ack = Ack::rejected(schema.error());
    }
    lock.lock();
  } else {
    const Sender sender{sender_id, rx_from_.address().to_string(), rx_from_.port()};
    lock.unlock();
    ack = handler_.handle(*cmd, sender);
    lock.lock();
    if (estop && ack.status == AckStatus::kRejected) {
      // The contract is that an emergency stop is always taken; say what the handler said.
      ack.status = AckStatus::kAccepted;
      ack.reason = "accepted (handler: " + ack.reason + ")";
    }
  }
  ack.command_id = cmd->id;
  ack.kind = cmd->kind();
  rememberAckLocked(sender_id, ack);
  auto again = ground_stations_.find(sender_id);  // the table may have changed while unlocked
  if (again != ground_stations_.end()) sendMessageLocked(ack, again->second);
}

bool AgentLink::linkAlive(SteadyTime now) const {
  std::lock_guard lock(mutex_);
  return liveLocked(now, config_.link_timeout_s) > 0;
}

std::size_t AgentLink::groundStationCount(SteadyTime now) const {
  std::lock_guard lock(mutex_);
  return liveLocked(now, config_.ground_station_timeout_s);
}

LinkCounters AgentLink::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

// ---------------------------------------------------------------------------------------
// GroundLink

std::optional<std::string> GroundLinkConfig::validate() const {
  if (!(heartbeat_period_s > 0)) return "link.heartbeat_period_s must be positive";
  if (!(retry_interval_s > 0)) return "link.retry_interval_s must be positive";
  if (!(progress_poll_s > 0)) return "link.progress_poll_s must be positive";
  if (!(progress_timeout_s >= 0)) return "link.progress_timeout_s must not be negative";
  if (max_attempts < 1) return "link.max_attempts must be at least 1";
  if (!(agent_timeout_s > 0)) return "link.agent_timeout_s must be positive";
  if (!(loss_window_s > 0)) return "link.loss_window_s must be positive";
  if (agent_port == 0) return "link.agent_port must not be 0";
  if (sender_id && *sender_id == 0) return "link.sender_id must not be 0";
  return verifier.validate();
}

GroundLink::GroundLink(asio::io_context& io, GroundLinkConfig config, const Key& key, Clock& clock)
    : io_(io),
      config_(std::move(config)),
      clock_(clock),
      socket_(io),
      signer_(key, config_.sender_id ? *config_.sender_id : randomSenderId()),
      verifier_(key, config_.verifier),
      started_(clock.steadyNow()) {
  // Random start, so a restarted ground station reusing a sender id does not collide with
  // ids the agent still remembers.
  std::random_device rd;
  next_command_id_ = (static_cast<std::uint32_t>(rd()) & 0x7FFFFFFF) | 1;
}

GroundLink::~GroundLink() {
  close();
}

std::optional<std::string> GroundLink::open() {
  if (auto e = config_.validate()) return e;
  std::string error;
  auto ep = resolve(io_, config_.agent_host, config_.agent_port, &error);
  if (!ep) return error;
  agent_ = *ep;
  boost::system::error_code ec;
  socket_.open(agent_.protocol(), ec);
  if (!ec) socket_.bind(Endpoint(agent_.protocol(), 0), ec);
  // Connected, so the host's "port unreachable" reaches this socket (AgentLinkStatus::kNoAgent)
  // and only the agent's address is heard.
  if (!ec) socket_.connect(agent_, ec);
  if (ec) {
    socket_.close();
    return "cannot open a UDP socket: " + ec.message();
  }
  opened_ = clock_.steadyNow();
  startReceive();
  sendHeartbeat(clock_.steadyNow());
  return std::nullopt;
}

void GroundLink::close() {
  boost::system::error_code ec;
  socket_.close(ec);
}

void GroundLink::startReceive() {
  socket_.async_receive(asio::buffer(rx_buffer_),
                        [this](const boost::system::error_code& ec, std::size_t n) {
                          if (ec == asio::error::operation_aborted) return;
                          if (ec == asio::error::connection_refused)
                            refused_at_ = clock_.steadyNow();
                          if (!ec) {
                            rx_from_ = agent_;
                            onDatagram(n);
                          }
                          if (socket_.is_open()) startReceive();
                        });
}

void GroundLink::send(const Message& message) {
  if (!socket_.is_open()) return;
  const std::size_t n = signer_.seal(message, clock_.stamp10us(), tx_buffer_, session_);
  if (!n) return;
  auto out = [this](std::span<const std::uint8_t> d, const Endpoint&) {
    boost::system::error_code ec;
    socket_.send(asio::buffer(d.data(), d.size()), 0, ec);
    if (ec == asio::error::connection_refused) refused_at_ = clock_.steadyNow();
    if (ec)
      ++counters_.send_errors;
    else
      ++counters_.sent;
  };
  const std::span<const std::uint8_t> d(tx_buffer_.data(), n);
  if (filter_)
    filter_->send(d, agent_, out);
  else
    out(d, agent_);
}

void GroundLink::sendHeartbeat(SteadyTime now) {
  Heartbeat hb;
  hb.role = Role::kGroundStation;
  hb.uptime_ms = static_cast<std::uint32_t>(
      std::chrono::duration_cast<std::chrono::milliseconds>(now - started_).count());
  send(hb);
  last_heartbeat_sent_ = now;
}

std::uint32_t GroundLink::sendCommand(const CommandBody& body, AckCallback on_ack) {
  std::uint32_t id = next_command_id_++;
  if (id == 0) id = next_command_id_++;
  Pending p;
  p.command = Command{id, body};
  p.on_ack = std::move(on_ack);
  p.attempts = 1;
  p.last_sent = clock_.steadyNow();
  const Command command = p.command;
  pending_.emplace(id, std::move(p));
  if (session_) send(command);  // else sent once the agent's session is known
  return id;
}

void GroundLink::adoptSession(std::uint64_t session, SteadyTime now) {
  if (session == 0 || session_ == session) return;
  const bool restarted = session_.has_value();
  session_ = session;
  if (restarted) {
    // A new agent run: commands meant for the old one are not carried over to it.
    std::vector<std::uint32_t> ids;
    for (const auto& [id, p] : pending_) ids.push_back(id);
    in_progress_.clear();
    for (auto id : ids) finish(id, std::nullopt);
    latest_state_.reset();
    latest_autopilot_.reset();
    agent_link_stats_.reset();
  } else {
    for (auto& [id, p] : pending_) {
      p.last_sent = now;
      send(p.command);
    }
  }
  sendHeartbeat(now);
}

void GroundLink::finish(std::uint32_t id, const std::optional<Ack>& ack) {
  auto it = pending_.find(id);
  if (it == pending_.end()) return;
  // A copy: ack may be the entry's own stored ack (get_config, get_schema), erased below.
  const std::optional<Ack> answer = ack;
  AckCallback cb = std::move(it->second.on_ack);
  pending_.erase(it);
  if (cb) cb(answer);
}

void GroundLink::tick() {
  const SteadyTime now = clock_.steadyNow();
  if (!last_heartbeat_sent_ || now - *last_heartbeat_sent_ >= seconds(config_.heartbeat_period_s))
    sendHeartbeat(now);
  std::vector<std::uint32_t> gave_up;
  std::vector<Command> resend;
  for (auto& [id, p] : pending_) {
    if (now - p.last_sent < seconds(config_.retry_interval_s)) continue;
    if (p.attempts >= config_.max_attempts) {
      gave_up.push_back(id);
      continue;
    }
    ++p.attempts;
    p.last_sent = now;
    if (session_) resend.push_back(p.command);
  }
  for (auto it = in_progress_.begin(); it != in_progress_.end();) {
    if (now - it->second.since > seconds(config_.progress_timeout_s)) {
      it = in_progress_.erase(it);
      continue;
    }
    if (now - it->second.last_sent >= seconds(config_.progress_poll_s)) {
      it->second.last_sent = now;
      resend.push_back(it->second.command);
    }
    ++it;
  }
  for (const auto& c : resend) send(c);
  for (auto id : gave_up) {
    auto it = pending_.find(id);
    // get_config whose ack came but whose text never did: report the ack anyway.
    finish(id, it != pending_.end() ? it->second.ack : std::nullopt);
  }
  reassembler_.expire(now);
}

std::size_t GroundLink::poll() {
  if (io_.stopped()) io_.restart();
  const std::size_t n = io_.poll();
  tick();
  return n;
}

void GroundLink::onDatagram(std::size_t bytes) {
  ++counters_.received;
  Verified v = verifier_.open({rx_buffer_.data(), bytes}, clock_.stamp10us());
  if (on_datagram_) on_datagram_({rx_buffer_.data(), bytes}, rx_from_, v.reason);
  if (v.reason != DropReason::kNone) {
    ++counters_.dropped[static_cast<int>(v.reason)];
    // This protocol's header from the agent's address, but not our key's tag: the agent
    // signs with another key (and so refuses ours).
    if (v.reason == DropReason::kBadTag) bad_tag_at_ = clock_.steadyNow();
    return;
  }
  const Header& header = v.datagram->header;
  Message& message = v.datagram->message;
  const SteadyTime now = clock_.steadyNow();
  if (std::holds_alternative<Command>(message) ||
      (std::holds_alternative<Heartbeat>(message) &&
       std::get<Heartbeat>(message).role != Role::kAgent)) {
    ++counters_.dropped[static_cast<int>(DropReason::kUnexpected)];
    return;
  }
  // One replay floor for the agent's address across its sender ids: an agent restarted with a
  // new id stamps later than everything of its last run, so a replay of that run (a new id
  // to this station's verifier) never binds this station to it.
  if (header.sender_id != agent_sender_id_ && header.stamp_10us <= agent_stamp_floor_) {
    ++counters_.dropped[static_cast<int>(DropReason::kReplayed)];
    return;
  }
  agent_stamp_floor_ = std::max(agent_stamp_floor_, header.stamp_10us);
  ++counters_.accepted;
  last_agent_datagram_ = now;
  // Loss from gaps in the agent's per-destination sequence numbers; a new sender id means a
  // restarted agent, so counting starts afresh.
  if (header.sender_id != agent_sender_id_) {
    agent_sender_id_ = header.sender_id;
    last_agent_sequence_.reset();
  }
  std::uint16_t gap = 0;
  if (last_agent_sequence_) {
    const auto g = static_cast<std::uint16_t>(header.sequence - *last_agent_sequence_ - 1);
    if (g < 0x8000) gap = g;
    sequence_gaps_ += gap;
  }
  last_agent_sequence_ = header.sequence;
  ++agent_datagrams_;
  loss_window_.emplace_back(now, gap);
  while (now - loss_window_.front().first > seconds(config_.loss_window_s))
    loss_window_.pop_front();

  if (auto* hb = std::get_if<Heartbeat>(&message)) {
    adoptSession(hb->session_id, now);
    agent_heartbeat_ = *hb;
    last_agent_heartbeat_ = now;
  } else if (auto* n = std::get_if<Notice>(&message)) {
    const auto why = static_cast<DropReason>(n->reason);
    if (why == DropReason::kReplayed || why == DropReason::kFutureStamp) {
      stamp_refused_at_ = now;
      stamp_refusal_ = why;
    }
    // Unbound or bound to an earlier run: bind to the session the agent signed here.
    adoptSession(n->session_id, now);
  } else if (auto* ls = std::get_if<LinkStats>(&message)) {
    agent_link_stats_ = *ls;
  } else if (auto* s = std::get_if<StateMessage>(&message)) {
    ++states_received_;
    state_times_.push_back(now);
    while (!state_times_.empty() && now - state_times_.front() > std::chrono::seconds(1))
      state_times_.pop_front();
    latest_state_ = std::move(*s);
    if (on_state_) on_state_(*latest_state_);
  } else if (auto* e = std::get_if<Event>(&message)) {
    if (on_event_) on_event_(*e);
  } else if (auto* ap = std::get_if<AutopilotStatus>(&message)) {
    latest_autopilot_ = std::move(*ap);
    if (on_autopilot_) on_autopilot_(*latest_autopilot_);
  } else if (auto* f = std::get_if<Fragment>(&message)) {
    auto blob = reassembler_.add(header.sender_id, *f, now);
    if (!blob) return;
    if (f->content == ContentType::kThumbnail) {
      if (auto t = decodeThumbnailBlob(*blob); t && on_thumbnail_) on_thumbnail_(*t);
    } else if (auto c = decodeConfigBlob(*blob)) {
      if (f->content == ContentType::kSchema) {
        if (on_schema_) on_schema_(*c);
      } else if (on_config_) {
        on_config_(*c);
      }
      auto it = pending_.find(c->command_id);
      if (it != pending_.end()) {
        it->second.config_received = true;
        if (it->second.ack) finish(c->command_id, it->second.ack);
      }
    }
  } else if (auto* a = std::get_if<Ack>(&message)) {
    if (on_any_ack_) on_any_ack_(*a);
    if (a->status != AckStatus::kInProgress) in_progress_.erase(a->command_id);
    auto it = pending_.find(a->command_id);
    if (it == pending_.end()) return;
    if (a->status == AckStatus::kInProgress)
      in_progress_.insert_or_assign(a->command_id, InProgress{it->second.command, now, now});
    last_rtt_ms_ = msBetween(it->second.last_sent, now);
    rtt_sum_ms_ += last_rtt_ms_;
    ++rtt_count_;
    if ((a->kind == CommandKind::kGetConfig || a->kind == CommandKind::kGetSchema) &&
        a->status != AckStatus::kRejected && !it->second.config_received) {
      it->second.ack = *a;  // keep asking until the text is here too
      return;
    }
    finish(a->command_id, *a);
  }
}

bool GroundLink::agentAlive() const {
  return last_agent_datagram_ &&
         clock_.steadyNow() - *last_agent_datagram_ <= seconds(config_.agent_timeout_s);
}

AgentDiagnosis GroundLink::diagnose() const {
  const SteadyTime now = clock_.steadyNow();
  const auto window = seconds(config_.agent_timeout_s);
  auto recent = [&](const std::optional<SteadyTime>& t) { return t && now - *t <= window; };
  const std::string addr = toString(agent_);
  char buf[64];
  // State telemetry reaches only stations the agent takes: with it arriving, a stray stamp
  // notice (a duplicated datagram) is no refusal.
  const bool states_flowing =
      !state_times_.empty() && now - state_times_.back() <= std::chrono::seconds(1);
  if (agentAlive() && session_ && (states_flowing || !recent(stamp_refused_at_))) {
    return {AgentLinkStatus::kConnected,
            "connected to the agent at " + addr + " (session " + sessionIdText(*session_) + ")"};
  }
  if (recent(stamp_refused_at_))
    return {AgentLinkStatus::kStampRejected,
            "the agent at " + addr + " refuses this station's time stamps (" +
                toString(stamp_refusal_) + "): check both hosts' clocks (NTP)"};
  if (recent(bad_tag_at_) && !agentAlive())
    return {
        AgentLinkStatus::kKeyRejected,
        "the agent at " + addr + " answers but does not accept this key (it signs with another)"};
  if (recent(refused_at_))
    return {AgentLinkStatus::kNoAgent, "no agent at " + addr + " (nothing listens on that port)"};
  const double silent_s =
      std::chrono::duration<double>(
          now - (last_agent_datagram_ ? *last_agent_datagram_ : opened_.value_or(now)))
          .count();
  std::snprintf(buf, sizeof buf, "%.0f", silent_s);
  if (last_agent_datagram_)
    return {AgentLinkStatus::kLost, "the agent at " + addr + " has been silent for " + buf + " s"};
  if (opened_ && now - *opened_ > window)
    return {AgentLinkStatus::kNoAnswer,
            "no answer from " + addr + " for " + buf +
                " s: no agent there, or the network drops its datagrams"};
  return {AgentLinkStatus::kConnecting, "connecting to " + addr + "..."};
}

GroundLinkStats GroundLink::stats() const {
  GroundLinkStats s;
  const SteadyTime now = clock_.steadyNow();
  s.state_rate_hz = static_cast<double>(
      std::count_if(state_times_.begin(), state_times_.end(),
                    [&](SteadyTime t) { return now - t <= std::chrono::seconds(1); }));
  s.states_received = states_received_;
  s.sequence_gaps = sequence_gaps_;
  const double total = static_cast<double>(agent_datagrams_ + sequence_gaps_);
  s.total_loss_percent = total > 0 ? 100.0 * static_cast<double>(sequence_gaps_) / total : 0.0;
  std::uint64_t got = 0, missed = 0;
  for (const auto& [t, gap] : loss_window_)
    if (now - t <= seconds(config_.loss_window_s)) ++got, missed += gap;
  s.loss_percent = got + missed > 0
                       ? 100.0 * static_cast<double>(missed) / static_cast<double>(got + missed)
                       : 0.0;
  s.last_rtt_ms = last_rtt_ms_;
  s.mean_rtt_ms = rtt_count_ ? rtt_sum_ms_ / static_cast<double>(rtt_count_) : -1;
  if (last_agent_heartbeat_)
    s.since_agent_heartbeat_s = std::chrono::duration<double>(now - *last_agent_heartbeat_).count();
  s.agent_heartbeat = agent_heartbeat_;
  s.agent_link_stats = agent_link_stats_;
  s.session_id = session_;
  return s;
}

}  // namespace pingpose::protocol
