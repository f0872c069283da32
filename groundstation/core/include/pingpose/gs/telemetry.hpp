#pragma once
// What a telemetry source hands the ground station: the link's messages plus the link's own
// status and command progress, as one variant. A live link (LinkClient) and, later, a
// recorded session played back produce the same items, so GroundSession cannot tell them
// apart.
#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "pingpose/protocol/link.hpp"
#include "pingpose/protocol/messages.hpp"

namespace pingpose::gs {

// Link health as the ground station sees it (GroundLinkStats plus the link's own state).
struct LinkStatus {
  enum class State { kDisconnected, kConnecting, kConnected, kLost };
  State state = State::kDisconnected;
  std::string detail;             // e.g. the error that stopped the link
  double state_rate_hz = 0;       // state messages per second (last second)
  double loss_percent = 0;        // from gaps in the agent's sequence numbers, last 5 s
  double rtt_ms = -1;             // last command round trip; -1: none yet
  double since_heartbeat_s = -1;  // -1: no agent heartbeat yet
  bool simulating = false;        // the agent flies the simulator (from its heartbeat)
  std::uint64_t states_received = 0;
  // GroundLink::diagnose(): connected, or why not, as one line naming the address.
  protocol::AgentLinkStatus diagnosis = protocol::AgentLinkStatus::kConnecting;
  std::string diagnosis_text;
  // From the agent's heartbeat: its run (new on every start), its configuration version (+1
  // on every gains, colour or thumbnail change) and its flight state.
  std::optional<std::uint64_t> session_id;
  std::optional<std::uint32_t> config_version;
  std::optional<protocol::FlightState> agent_flight_state;
  // The agent's datagram counters (1 Hz): received, accepted, dropped by reason.
  std::optional<protocol::LinkStats> agent_link_stats;
};
const char* toString(LinkStatus::State state);

// Progress of one command sent by this ground station. ticket is the ground station's own
// number (known before the link assigns the command id).
struct CommandUpdate {
  enum class Phase { kSent, kAck, kTimedOut };
  std::uint64_t ticket = 0;
  std::uint32_t command_id = 0;
  protocol::CommandKind kind = protocol::CommandKind::kArm;
  Phase phase = Phase::kSent;
  protocol::Ack ack;        // phase == kAck
  std::string description;  // phase == kSent: e.g. "take_off 0.80 m"
};

// The agent's configuration schema, the answer to get_schema (PROTOCOL.md 4.2).
struct SchemaText {
  std::uint32_t command_id = 0;
  std::string yaml;
};

using TelemetryItem =
    std::variant<protocol::StateMessage, protocol::Event, protocol::Thumbnail, protocol::ConfigText,
                 CommandUpdate, LinkStatus, protocol::AutopilotStatus, SchemaText>;

// A producer of telemetry items. drain() is called from the GUI thread and never blocks
// on the network: it only moves what has arrived.
class TelemetrySource {
 public:
  virtual ~TelemetrySource() = default;
  // Appends everything that arrived since the last call, in arrival order.
  virtual void drain(std::vector<TelemetryItem>& out) = 0;
  // True for a source that accepts commands (a live link).
  virtual bool live() const = 0;
};

// Mutex-guarded multi-producer queue of items, bounded: beyond max_states queued state
// messages the oldest states are dropped (the GUI stalled; state is superseded anyway),
// everything else is kept.
class ItemQueue {
 public:
  explicit ItemQueue(std::size_t max_states = 4096) : max_states_(max_states) {}
  void push(TelemetryItem item);
  // Moves all queued items to the end of out.
  void drainInto(std::vector<TelemetryItem>& out);
  std::uint64_t droppedStates() const;
  std::size_t size() const;

 private:
  mutable std::mutex mutex_;
  std::vector<TelemetryItem> items_;
  std::size_t max_states_;
  std::size_t queued_states_ = 0;
  std::uint64_t dropped_states_ = 0;
};

}  // namespace pingpose::gs
