#pragma once
// Asio endpoints of the link: AgentLink (the vehicle side) and GroundLink (a ground station:
// the GUI, pingpose-ctl). Both are driven by the caller's io_context: run it in a thread, or
// call poll() from a test; time comes from an injectable Clock, so tests need no sleeps.
#include <array>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "pingpose/common/result.hpp"
#include "pingpose/protocol/auth.hpp"
#include "pingpose/protocol/codec.hpp"
#include "pingpose/protocol/fragment.hpp"
#include "pingpose/protocol/messages.hpp"
#include "pingpose/protocol/validate.hpp"

namespace pingpose::protocol {

using SteadyTime = std::chrono::steady_clock::time_point;
using Endpoint = boost::asio::ip::udp::endpoint;
// "1.2.3.4:5", "[::1]:5".
std::string toString(const Endpoint& endpoint);

class Clock {
 public:
  virtual ~Clock() = default;
  virtual SteadyTime steadyNow() const = 0;     // timeouts, rates, retries
  virtual std::uint64_t stamp10us() const = 0;  // signing stamps (wall clock, see auth.hpp)
};

class SystemClock final : public Clock {
 public:
  SteadyTime steadyNow() const override { return std::chrono::steady_clock::now(); }
  std::uint64_t stamp10us() const override { return wallClockStamp10us(); }
};
Clock& systemClock();

// Test double: time moves only when advance() is called. The wall stamp moves with it.
class ManualClock final : public Clock {
 public:
  ManualClock() : steady_(SteadyTime{} + std::chrono::hours(1)), stamp_(wallClockStamp10us()) {}
  SteadyTime steadyNow() const override { return steady_; }
  std::uint64_t stamp10us() const override { return stamp_; }
  void advance(std::chrono::microseconds dt) {
    steady_ += dt;
    stamp_ += static_cast<std::uint64_t>(dt.count() / 10);
  }

 private:
  SteadyTime steady_;
  std::uint64_t stamp_;
};

// The send path of a link passes through a filter (loss, duplication, reordering in tests;
// capture for replay tests). The filter calls emit zero or more times.
using EmitFn = std::function<void(std::span<const std::uint8_t>, const Endpoint&)>;
class DatagramFilter {
 public:
  virtual ~DatagramFilter() = default;
  virtual void send(std::span<const std::uint8_t> datagram, const Endpoint& to,
                    const EmitFn& emit) = 0;
};

struct LossConfig {
  double drop_probability = 0.0;
  double duplicate_probability = 0.0;
  double reorder_probability = 0.0;  // held back and sent after the next datagram
  std::uint64_t seed = 1;
};

// Seeded lossy channel: drops, duplicates and reorders datagrams.
class LossyFilter final : public DatagramFilter {
 public:
  explicit LossyFilter(LossConfig config) : config_(config), rng_(config.seed) {}
  void send(std::span<const std::uint8_t> datagram, const Endpoint& to,
            const EmitFn& emit) override;
  std::uint64_t dropped() const { return dropped_; }
  std::uint64_t duplicated() const { return duplicated_; }
  std::uint64_t reordered() const { return reordered_; }

 private:
  LossConfig config_;
  std::mt19937_64 rng_;
  std::optional<std::pair<std::vector<std::uint8_t>, Endpoint>> held_;
  std::uint64_t dropped_ = 0, duplicated_ = 0, reordered_ = 0;
};

// Dropped datagrams by reason, plus totals.
struct LinkCounters {
  std::uint64_t received = 0;
  std::uint64_t accepted = 0;
  std::uint64_t sent = 0;
  std::uint64_t send_errors = 0;
  std::uint64_t duplicate_commands = 0;  // repeats of a known (sender, id): answered, not run
  std::array<std::uint64_t, kDropReasonCount> dropped{};       // indexed by DropReason
  std::array<Endpoint, kDropReasonCount> last_dropped_from{};  // source of the latest drop
  std::uint64_t notices_sent = 0;
  std::uint64_t droppedTotal() const;
  std::uint64_t droppedBy(DropReason r) const { return dropped[static_cast<int>(r)]; }
  // The LinkStats message of these counters (reasons 1..kDropReasonCount-1).
  LinkStats toMessage(std::uint64_t time_us, std::size_t ground_stations) const;
};

// Who sent a command.
struct Sender {
  std::uint16_t sender_id = 0;
  std::string address;
  std::uint16_t port = 0;
};

// The agent implements this. handle() runs on the thread running the io_context, once per
// (sender, command id): repeats get the stored ack. Arguments have passed checkCommand()
// with AgentLinkConfig::bounds. The returned ack's status and reason are used (command id
// and kind are filled in by the link). emergency_stop must be executed and accepted.
// get_config is answered by the link with configYaml(), get_schema with schemaYaml() of its
// page (an error is the rejection's reason).
class CommandHandler {
 public:
  virtual ~CommandHandler() = default;
  virtual Ack handle(const Command& command, const Sender& sender) = 0;
  virtual std::string configYaml() = 0;
  // A handler without a configuration schema (test rigs) refuses get_schema.
  virtual Result<std::string> schemaYaml(std::uint16_t /*page*/) {
    return Result<std::string>::failure("get_schema: this agent has no configuration schema");
  }
};

struct AgentLinkConfig {
  std::string listen_host = "0.0.0.0";
  std::uint16_t listen_port = kDefaultPort;  // 0 picks a free port (tests)
  // A ground station not heard from (valid datagram) for this long gets no more telemetry.
  double ground_station_timeout_s = 3.0;
  // linkAlive() is false when no ground station was heard from for this long.
  double link_timeout_s = 3.0;
  std::size_t max_ground_stations = 16;
  std::size_t ack_cache_size = 512;  // remembered (sender, command id) -> ack
  CommandBounds bounds;
  VerifierConfig verifier;
  std::optional<std::uint16_t> sender_id;   // random if unset
  std::optional<std::uint64_t> session_id;  // this run's session; random if unset (tests)
  // Notices (answers to datagrams dropped for authentication reasons): at most one per
  // second per source address and notice_rate_max_hz in all.
  double notice_rate_max_hz = 10.0;
  std::optional<std::string> validate() const;
};

// The vehicle side. Thread-safety: the send*() and query functions may be called from any
// thread while another thread runs the io_context (an internal mutex guards state and
// sends); the CommandHandler is called from the io_context's thread without the mutex held.
class AgentLink {
 public:
  AgentLink(boost::asio::io_context& io, AgentLinkConfig config, const Key& key,
            CommandHandler& handler, Clock& clock = systemClock());
  ~AgentLink();
  AgentLink(const AgentLink&) = delete;
  AgentLink& operator=(const AgentLink&) = delete;

  // Binds the socket and starts receiving. Empty on success, else the error.
  std::optional<std::string> open();
  void close();
  std::uint16_t localPort() const;

  // Processes whatever is pending on the io_context (tests; the agent runs it instead).
  std::size_t poll();

  // This run's session id: ground stations sign their datagrams bound to it.
  std::uint64_t sessionId() const { return session_id_; }

  // Telemetry to every live ground station.
  void sendState(const StateMessage& state);
  // Call at 1 Hz. The link fills in the role and the session id; the heartbeat is also kept
  // to answer hellos (unbound ground-station heartbeats) at once.
  void sendHeartbeat(const Heartbeat& heartbeat);
  // The counters to every live ground station, call at about 1 Hz; returns what was sent.
  LinkStats sendLinkStats(std::uint64_t time_us);
  void sendEvent(const Event& event);
  // The vehicle's autopilot (only a vehicle with one: PROTOCOL.md, "Autopilot status").
  void sendAutopilotStatus(const AutopilotStatus& status);
  void sendThumbnail(const Thumbnail& thumbnail);
  // A later status of a command (in_progress -> done, or rejected): stored for repeats of
  // its id and sent to its sender.
  void updateAck(const Sender& sender, const Ack& ack);

  // Any authenticated ground-station datagram within link_timeout_s.
  bool linkAlive(SteadyTime now) const;
  bool linkAlive() const { return linkAlive(clock_.steadyNow()); }
  std::size_t groundStationCount(SteadyTime now) const;
  LinkCounters counters() const;

  // Test hooks: a filter in the send path (not owned; nullptr for none).
  void setSendFilter(DatagramFilter* filter);

 private:
  struct GroundStation {
    Endpoint endpoint;
    SteadyTime last_heard;
    std::uint16_t tx_sequence = 0;
    // Heard bound to this run's session: gets telemetry and keeps the link alive. A station
    // that only said hello is numbered in the same sequence but gets its answer alone.
    bool bound = false;
  };
  void startReceive();
  void onDatagram(std::size_t bytes);
  void sendMessageLocked(const Message& message, GroundStation& to);
  void broadcastLocked(const Message& message, SteadyTime now);
  void rememberAckLocked(std::uint16_t sender_id, const Ack& ack);
  // The text blob of get_config (content kConfig) or get_schema (kSchema).
  void sendText(std::uint16_t sender_id, std::uint32_t command_id, ContentType content,
                const std::string& text);
  void emitLocked(std::size_t bytes, const Endpoint& to);
  void dropLocked(const Verified& v, std::size_t bytes);
  void sendOnceLocked(const Message& message, const Endpoint& to);
  GroundStation& registerLocked(std::uint16_t sender_id, SteadyTime now, bool bound);
  // Bound ground stations heard from within window_s.
  std::size_t liveLocked(SteadyTime now, double window_s) const;

  boost::asio::io_context& io_;
  AgentLinkConfig config_;
  CommandHandler& handler_;
  Clock& clock_;
  boost::asio::ip::udp::socket socket_;
  mutable std::mutex mutex_;
  Signer signer_;
  Verifier verifier_;
  DatagramFilter* filter_ = nullptr;
  std::array<std::uint8_t, 2048> rx_buffer_{};
  Endpoint rx_from_;
  std::array<std::uint8_t, kMaxDatagramBytes> tx_buffer_{};
  std::map<std::uint16_t, GroundStation> ground_stations_;
  std::map<std::pair<std::uint16_t, std::uint32_t>, Ack> ack_cache_;
  std::deque<std::pair<std::uint16_t, std::uint32_t>> ack_order_;
  std::uint16_t next_transfer_id_ = 1;
  LinkCounters counters_;
  SteadyTime started_;
  std::uint64_t session_id_;
  Heartbeat heartbeat_;                         // the latest agent heartbeat, for hello replies
  std::uint16_t once_sequence_ = 0;             // datagrams to endpoints that are no ground station
  std::map<Endpoint, SteadyTime> notice_last_;  // per source address
  std::deque<SteadyTime> notice_times_;         // the last second's notices
};

struct GroundLinkConfig {
  std::string agent_host = "127.0.0.1";
  std::uint16_t agent_port = kDefaultPort;
  double heartbeat_period_s = 0.2;  // 5 Hz: robust to datagram loss (PROTOCOL.md)
  double retry_interval_s = 0.2;    // resend an unacknowledged command after this
  int max_attempts = 12;            // sends per command before giving up
  // A command acked in_progress is repeated (same id) this often until its done or
  // rejected arrives (the agent sends that update once; a repeat returns the latest status),
  // for at most progress_timeout_s.
  double progress_poll_s = 1.0;
  double progress_timeout_s = 120.0;
  double agent_timeout_s = 3.0;  // agentAlive() window
  double loss_window_s = 5.0;    // stats().loss_percent is over this last stretch
  VerifierConfig verifier;
  std::optional<std::uint16_t> sender_id;  // random if unset
  std::optional<std::string> validate() const;
};

// What a ground station knows about the agent it talks to (GroundLink::diagnose()).
enum class AgentLinkStatus {
  kConnecting,     // opened less than agent_timeout_s ago, nothing heard yet
  kConnected,      // authenticated datagrams from the agent within agent_timeout_s
  kNoAgent,        // the agent's host says nothing listens on that port (ICMP refused)
  kNoAnswer,       // nothing at all for agent_timeout_s: no agent, or the network drops it
  kKeyRejected,    // the agent answers, but its datagrams fail this key's tag
  kStampRejected,  // the agent refuses this station's stamps (replayed or future): clocks
  kLost,           // was connected, silent for agent_timeout_s
};
const char* toString(AgentLinkStatus status);
struct AgentDiagnosis {
  AgentLinkStatus status = AgentLinkStatus::kConnecting;
  std::string text;  // one line for an operator, naming the address
};

struct GroundLinkStats {
  double state_rate_hz = 0;       // state messages per second over the last second
  double loss_percent = 0;        // from gaps in the agent's sequence numbers, last loss_window_s
  double total_loss_percent = 0;  // the same over the whole connection
  std::uint64_t states_received = 0;
  std::uint64_t sequence_gaps = 0;  // datagrams missing between accepted ones
  double last_rtt_ms = -1;          // from the last ack (time since the last send of that command)
  double mean_rtt_ms = -1;
  double since_agent_heartbeat_s = -1;  // -1: no heartbeat yet
  std::optional<Heartbeat> agent_heartbeat;
  std::optional<LinkStats> agent_link_stats;  // the agent's counters (1 Hz)
  std::optional<std::uint64_t> session_id;    // the agent run this station is bound to
};

// A ground station. Callbacks run inside poll()/the io_context's thread.
class GroundLink {
 public:
  // Called once per command: the first ack, or nullopt after max_attempts without one.
  using AckCallback = std::function<void(const std::optional<Ack>&)>;

  GroundLink(boost::asio::io_context& io, GroundLinkConfig config, const Key& key,
             Clock& clock = systemClock());
  ~GroundLink();
  GroundLink(const GroundLink&) = delete;
  GroundLink& operator=(const GroundLink&) = delete;

  // Resolves the agent address, binds an ephemeral port, sends the first heartbeat.
  std::optional<std::string> open();
  void close();

  // Sends now and retries from tick(); returns the command id. get_config and get_schema
  // stay pending until their ack and their text have both arrived.
  std::uint32_t sendCommand(const CommandBody& body, AckCallback on_ack = {});
  bool pending(std::uint32_t command_id) const { return pending_.count(command_id) != 0; }
  std::size_t pendingCount() const { return pending_.size(); }

  // Heartbeat when due, retries when due, gives up on commands, expires fragments.
  void tick();
  // io_context poll() followed by tick().
  std::size_t poll();

  void onState(std::function<void(const StateMessage&)> fn) { on_state_ = std::move(fn); }
  void onEvent(std::function<void(const Event&)> fn) { on_event_ = std::move(fn); }
  void onAutopilotStatus(std::function<void(const AutopilotStatus&)> fn) {
    on_autopilot_ = std::move(fn);
  }
  void onThumbnail(std::function<void(const Thumbnail&)> fn) { on_thumbnail_ = std::move(fn); }
  void onConfig(std::function<void(const ConfigText&)> fn) { on_config_ = std::move(fn); }
  // The schema text of a get_schema (ConfigText::yaml holds it).
  void onSchema(std::function<void(const ConfigText&)> fn) { on_schema_ = std::move(fn); }
  // Every ack received, including repeats and later status updates (in_progress -> done).
  void onAnyAck(std::function<void(const Ack&)> fn) { on_any_ack_ = std::move(fn); }
  // Every datagram as received (before verification), with its source and what the
  // verifier made of it (DropReason::kNone: accepted): for session recording.
  using DatagramFn =
      std::function<void(std::span<const std::uint8_t>, const Endpoint&, DropReason)>;
  void onDatagram(DatagramFn fn) { on_datagram_ = std::move(fn); }

  const std::optional<StateMessage>& latestState() const { return latest_state_; }
  // The agent's latest autopilot status; none from an agent without an autopilot.
  const std::optional<AutopilotStatus>& latestAutopilot() const { return latest_autopilot_; }
  bool agentAlive() const;
  // Connected, or why not, within agent_timeout_s of open() (see AgentLinkStatus).
  AgentDiagnosis diagnose() const;
  GroundLinkStats stats() const;
  const LinkCounters& counters() const { return counters_; }
  const ReassemblyStats& reassemblyStats() const { return reassembler_.stats(); }
  std::uint16_t senderId() const { return signer_.senderId(); }

  void setSendFilter(DatagramFilter* filter) { filter_ = filter; }

 private:
  struct Pending {
    Command command;
    AckCallback on_ack;
    int attempts = 0;  // counted also while no session is known (then nothing is sent)
    SteadyTime last_sent;
    std::optional<Ack> ack;  // get_config, get_schema: ack arrived, text not yet
    bool config_received = false;
  };
  struct InProgress {
    Command command;
    SteadyTime since, last_sent;
  };
  void startReceive();
  void onDatagram(std::size_t bytes);
  // Sends bound to the agent's session when one is known; commands only then.
  void send(const Message& message);
  void sendHeartbeat(SteadyTime now);
  void finish(std::uint32_t id, const std::optional<Ack>& ack);
  void adoptSession(std::uint64_t session, SteadyTime now);

  boost::asio::io_context& io_;
  GroundLinkConfig config_;
  Clock& clock_;
  boost::asio::ip::udp::socket socket_;
  Endpoint agent_;
  Signer signer_;
  Verifier verifier_;
  Reassembler reassembler_;
  DatagramFilter* filter_ = nullptr;
  std::array<std::uint8_t, 2048> rx_buffer_{};
  Endpoint rx_from_;
  std::array<std::uint8_t, kMaxDatagramBytes> tx_buffer_{};
  std::uint32_t next_command_id_;
  std::map<std::uint32_t, Pending> pending_;
  std::map<std::uint32_t, InProgress> in_progress_;  // acked in_progress, final ack not seen
  std::optional<StateMessage> latest_state_;
  std::function<void(const StateMessage&)> on_state_;
  std::function<void(const Event&)> on_event_;
  std::function<void(const AutopilotStatus&)> on_autopilot_;
  std::optional<AutopilotStatus> latest_autopilot_;
  std::function<void(const Thumbnail&)> on_thumbnail_;
  std::function<void(const ConfigText&)> on_config_;
  std::function<void(const ConfigText&)> on_schema_;
  std::function<void(const Ack&)> on_any_ack_;
  DatagramFn on_datagram_;
  SteadyTime started_;
  std::optional<SteadyTime> last_heartbeat_sent_;
  std::optional<SteadyTime> last_agent_heartbeat_;
  std::optional<SteadyTime> last_agent_datagram_;
  std::optional<Heartbeat> agent_heartbeat_;
  std::deque<SteadyTime> state_times_;  // last second, for the rate
  std::optional<std::uint16_t> last_agent_sequence_;
  std::uint16_t agent_sender_id_ = 0;
  std::uint64_t agent_datagrams_ = 0;
  std::uint64_t states_received_ = 0;
  std::uint64_t sequence_gaps_ = 0;
  // Per accepted agent datagram of the last loss_window_s: its time and the gap before it.
  std::deque<std::pair<SteadyTime, std::uint16_t>> loss_window_;
  double last_rtt_ms_ = -1, rtt_sum_ms_ = 0;
  std::uint64_t rtt_count_ = 0;
  LinkCounters counters_;
  std::optional<std::uint64_t> session_;
  std::uint64_t agent_stamp_floor_ = 0;  // newest stamp accepted from the agent, any sender id
  std::optional<LinkStats> agent_link_stats_;
  std::optional<SteadyTime> opened_, refused_at_, bad_tag_at_, stamp_refused_at_;
  DropReason stamp_refusal_ = DropReason::kNone;
};

}  // namespace pingpose::protocol
