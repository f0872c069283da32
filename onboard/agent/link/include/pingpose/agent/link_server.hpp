#pragma once
// The agent's side of the ground-station link (protocol/PROTOCOL.md): telemetry at the camera
// rate, heartbeats, events and camera thumbnails out; authenticated commands in, executed on
// the flight manager and acknowledged. The network runs on its own thread; the agent loop
// never waits for it.
#include <boost/asio/io_context.hpp>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "pingpose/agent/agent.hpp"
#include "pingpose/agent/config.hpp"
#include "pingpose/agent/telemetry.hpp"
#include "pingpose/common/result.hpp"
#include "pingpose/protocol/link.hpp"

namespace pingpose::agent {

// The link's timeouts run on the agent's clock, so a lockstep run measures link silence in
// simulated time like every other timeout; signing stamps stay on the wall clock.
class AgentTimeClock final : public protocol::Clock {
 public:
  explicit AgentTimeClock(const agent::Clock& clock) : agent_clock_(clock) {}
  protocol::SteadyTime steadyNow() const override {
    return protocol::SteadyTime(std::chrono::microseconds(agent_clock_.nowUs()));
  }
  std::uint64_t stamp10us() const override;

 private:
  const agent::Clock& agent_clock_;
};

class LinkServer final : public protocol::CommandHandler {
 public:
  // Opens the socket (and the key file, created 0600 if missing) and starts the network
  // thread. agent, clock and telemetry (whose thumbnail settings set_thumbnails changes)
  // must outlive the server.
  static Result<std::unique_ptr<LinkServer>> start(const AgentConfig& config, Agent* agent,
                                                   const Clock* clock, TelemetryBuilder* telemetry);
  // For tests: the link itself (loss filters, counters).
  protocol::AgentLink& link() { return *link_; }
  ~LinkServer() override;

  // Call after every agent tick (the agent loop's thread) with its telemetry: sends it,
  // finishes take-off and land acks, sends the link counters with each heartbeat and sums
  // up dropped datagrams in a rate-limited event (stderr too).
  void afterTick(const TickRecord& record, const TelemetryOutput& telemetry);
  // The link counters afterTick() sent with this tick's heartbeat, if it sent any (for the
  // onboard log). Agent loop's thread.
  const std::optional<protocol::LinkStats>& sentLinkStats() const { return sent_link_stats_; }
  // A ground station was heard from recently.
  bool linkAlive() const { return link_->linkAlive(); }
  std::uint16_t port() const { return link_->localPort(); }
  protocol::LinkCounters counters() const { return link_->counters(); }

  // Called on the network thread for every command executed (not for repeats), with its ack.
  void setCommandObserver(std::function<void(const protocol::Command&, const protocol::Ack&)> f) {
    command_observer_ = std::move(f);
  }

  // protocol::CommandHandler (network thread).
  protocol::Ack handle(const protocol::Command& command, const protocol::Sender& sender) override;
  std::string configYaml() override;
  // A page of configSchemaPages(loadConfigSchema()), read once; the error names
  // default.yaml, or the page outside the range.
  Result<std::string> schemaYaml(std::uint16_t page) override;

 private:
  LinkServer(const AgentConfig& config, Agent* agent, const Clock* clock,
             TelemetryBuilder* telemetry);
  protocol::Ack execute(const protocol::Command& command, const protocol::Sender& sender);
  // A take-off or land the flight manager started: acked in_progress now, and its final ack
  // (done_text when the state reaches `until`) queued for afterTick(). Command lock held.
  protocol::Ack awaitFinal(const CommandResult& started, const protocol::Command& command,
                           const protocol::Sender& sender, const char* progress, FlightState during,
                           FlightState until, const char* done_text);

  AgentConfig config_;  // as loaded; the live gains and colours are the agent's
  Agent* agent_;
  TelemetryBuilder* telemetry_;
  AgentTimeClock clock_;
  boost::asio::io_context io_;
  std::unique_ptr<protocol::AgentLink> link_;
  std::thread thread_;
  std::function<void(const protocol::Command&, const protocol::Ack&)> command_observer_;

  std::mutex mutex_;  // guards the fields below (network thread vs agent loop)
  // A take-off or land acked in_progress: the first transition out of `during` numbered
  // `after` or later decides its final ack (done when it goes to `until`).
  struct PendingDone {
    protocol::Sender sender;
    protocol::Ack ack;
    FlightState during, until;
    std::uint64_t after = 0;
  };
  std::vector<PendingDone> pending_done_;
  std::uint64_t transitions_seen_ = 0;                  // agent thread only
  std::optional<protocol::LinkStats> sent_link_stats_;  // agent thread only
  // Drop summaries: counters at the last summary, and when it was (agent time).
  protocol::LinkCounters summarised_;
  std::uint64_t last_summary_us_ = 0;
  // Final acks are sent a few times, 0.1 s apart: unlike commands they are not retried by
  // the ground station, and one lost datagram would leave it waiting.
  struct Resend {
    protocol::Sender sender;
    protocol::Ack ack;
    int left = 0;
    std::uint64_t next_us = 0;
  };
  std::vector<Resend> resends_;
};

}  // namespace pingpose::agent
