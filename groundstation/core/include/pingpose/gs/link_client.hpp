#pragma once
// The live telemetry source: a protocol::GroundLink driven by its own io_context on its own
// std::thread. Everything that arrives (state, events, thumbnails, config, acks, link
// status) is queued as TelemetryItems for drain() on the GUI thread, which therefore never
// blocks on the network. Commands are handed to the link thread and answered through
// CommandUpdate items.
#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "pingpose/gs/telemetry.hpp"
#include "pingpose/protocol/link.hpp"
#include "pingpose/session/writer.hpp"

namespace pingpose::gs {

struct LinkClientConfig {
  std::string agent_host = "127.0.0.1";
  std::uint16_t agent_port = protocol::kDefaultPort;
  std::string key_path;  // empty: protocol::defaultKeyPath()
  // No datagram from the agent for this long: the link counts as lost.
  double agent_timeout_s = 1.5;
  double status_period_s = 0.2;  // LinkStatus items this often
  double tick_period_s = 0.02;   // GroundLink::tick() (heartbeats, retries) this often
  std::optional<std::string> validate() const;
};

class LinkClient final : public TelemetrySource {
 public:
  explicit LinkClient(LinkClientConfig config);
  ~LinkClient() override;
  LinkClient(const LinkClient&) = delete;
  LinkClient& operator=(const LinkClient&) = delete;

  // Loads (or creates, mode 0600) the key file, opens the link and starts the thread.
  // Empty on success, else the error (config, key file or socket).
  std::optional<std::string> start();
  // Stops the thread and closes the link; queued items stay drainable. Idempotent.
  void stop();
  bool running() const { return running_; }

  // Thread-safe. Queues the command for the link thread (which sends and retries it) and
  // returns its ticket, or 0 when the link is not running.
  std::uint64_t sendCommand(const protocol::CommandBody& body);

  // Thread-safe. While a writer is set, the link thread records into it every datagram the
  // link receives (raw, with its source and the verifier's verdict), every command it sends
  // (with the id the link gave it), a gain change for each set_gains, and commands that went
  // unanswered. nullptr stops recording; the caller closes the writer.
  void setRecorder(std::shared_ptr<session::SessionWriter> writer);
  std::shared_ptr<session::SessionWriter> recorder() const;

  void drain(std::vector<TelemetryItem>& out) override { queue_.drainInto(out); }
  bool live() const override { return true; }
  const LinkClientConfig& config() const { return config_; }

 private:
  void scheduleTick();
  void publishStatus();

  LinkClientConfig config_;
  ItemQueue queue_;
  std::unique_ptr<boost::asio::io_context> io_;
  std::unique_ptr<protocol::GroundLink> link_;
  std::unique_ptr<boost::asio::steady_timer> timer_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> next_ticket_{1};
  mutable std::mutex recorder_mutex_;
  std::shared_ptr<session::SessionWriter> recorder_;
  // Link thread only.
  std::map<std::uint32_t, std::uint64_t> ticket_of_command_;
  std::chrono::steady_clock::time_point last_status_{};
  bool ever_connected_ = false;
};

}  // namespace pingpose::gs
