#pragma once
// A small agent for the ground-station tests: a real protocol::AgentLink on loopback, run on
// its own thread, with a handler that keeps a flight state (idle -> armed -> taking off ->
// hovering -> landing -> landed; emergency_stopped latched until reset) and rejects what a
// flight manager would, and gains that set_gains changes (configuration version + 1).
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>

#include <atomic>
#include <map>
#include <mutex>
#include <string>
#include <thread>

#include "pingpose/protocol/link.hpp"

namespace pingpose::gs::test {

class TestHandler final : public protocol::CommandHandler {
 public:
  protocol::Ack handle(const protocol::Command& command, const protocol::Sender&) override {
    std::lock_guard<std::mutex> lock(mutex_);
    using FS = protocol::FlightState;
    if (auto it = rejections_.find(command.kind()); it != rejections_.end())
      return protocol::Ack::rejected(it->second);
    switch (command.kind()) {
      case protocol::CommandKind::kArm:
        if (state_ != FS::kIdle && state_ != FS::kLanded)
          return protocol::Ack::rejected("not idle");
        state_ = FS::kArmed;
        return protocol::Ack::accepted();
      case protocol::CommandKind::kTakeOff:
        if (state_ != FS::kArmed) return protocol::Ack::rejected("not armed");
        state_ = FS::kHovering;
        return protocol::Ack::inProgress("climbing");
      case protocol::CommandKind::kLand:
        if (state_ != FS::kHovering) return protocol::Ack::rejected("not flying");
        state_ = FS::kLanded;
        return protocol::Ack::inProgress("descending");
      case protocol::CommandKind::kSetGains: {
        ++gains_set_;
        last_gains_ = std::get<protocol::SetGainsCmd>(command.body);
        Gains& g = gains_[static_cast<int>(last_gains_.axis)];
        g = {last_gains_.kp, last_gains_.ki, last_gains_.kd, last_gains_.integral_limit};
        ++config_version_;  // as the agent: every configuration change counts
        return protocol::Ack::accepted();
      }
      case protocol::CommandKind::kEmergencyStop:
        state_ = FS::kEmergencyStopped;  // latched until reset, as the flight manager
        return protocol::Ack::accepted("motors off");
      case protocol::CommandKind::kReset:
        if (!acceptsReset(state_)) return protocol::Ack::rejected("reset: vehicle is flying");
        state_ = FS::kIdle;
        return protocol::Ack::accepted();
      default:
        return protocol::Ack::accepted();
    }
  }
  std::string configYaml() override {
    std::lock_guard<std::mutex> lock(mutex_);
    std::string out = "control:\n";
    for (int a = 0; a < protocol::kAxisCount; ++a) {
      const Gains& g = gains_[a];
      out += std::string("  ") + protocol::toString(static_cast<protocol::Axis>(a)) +
             ": {kp: " + std::to_string(g.kp) + ", ki: " + std::to_string(g.ki) +
             ", kd: " + std::to_string(g.kd) +
             ", integral_limit: " + std::to_string(g.integral_limit) + "}\n";
    }
    return out + "  max_tilt_rad: 0.35\n  max_yaw_rate_rad_s: 1.0\n" + extra_yaml_;
  }
  protocol::FlightState state() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return state_;
  }
  void setState(protocol::FlightState s) {
    std::lock_guard<std::mutex> lock(mutex_);
    state_ = s;
  }
  int gainsSet() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return gains_set_;
  }
  protocol::SetGainsCmd lastGains() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_gains_;
  }
  std::uint32_t configVersion() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return config_version_;
  }
  // Every command of that kind is rejected with reason (empty: handled as above again).
  void setRejection(protocol::CommandKind kind, std::string reason) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (reason.empty())
      rejections_.erase(kind);
    else
      rejections_[kind] = std::move(reason);
  }
  // Appended to the configuration (e.g. a resolved: section).
  void setExtraYaml(std::string yaml) {
    std::lock_guard<std::mutex> lock(mutex_);
    extra_yaml_ = std::move(yaml);
  }

 private:
  struct Gains {
    double kp, ki, kd, integral_limit;
  };
  mutable std::mutex mutex_;
  protocol::FlightState state_ = protocol::FlightState::kIdle;
  int gains_set_ = 0;
  protocol::SetGainsCmd last_gains_;
  Gains gains_[protocol::kAxisCount] = {
      {0.75, 0.25, 0.55, 0.1}, {0.75, 0.25, 0.55, 0.1}, {2.0, 0.3, 0.0, 0.3}, {6.0, 3.0, 3.5, 2.0}};
  std::uint32_t config_version_ = 0;
  std::string extra_yaml_;
  std::map<protocol::CommandKind, std::string> rejections_;
};

class TestAgent {
 public:
  // port 0: a free one.
  explicit TestAgent(const protocol::Key& key, std::uint16_t port = 0)
      : work_(boost::asio::make_work_guard(io_)), link_(io_, config(port), key, handler_) {
    if (auto e = link_.open()) throw std::runtime_error(*e);
    heartbeat();  // kept by the link to answer hellos with the handler's state and version
    thread_ = std::thread([this] { io_.run(); });
  }
  ~TestAgent() {
    work_.reset();
    io_.stop();
    thread_.join();
  }
  std::uint16_t port() const { return link_.localPort(); }
  // The agent's heartbeat (the real agent sends it at 1 Hz): flight state and configuration
  // version; the link adds the session id.
  void heartbeat() {
    protocol::Heartbeat hb;
    hb.role = protocol::Role::kAgent;
    hb.flight_state = handler_.state();
    hb.config_version = handler_.configVersion();
    hb.simulating = simulating_;
    link_.sendHeartbeat(hb);
  }
  // Whether the heartbeats say the agent flies the simulator (sent with the next one).
  void setSimulating(bool on) { simulating_ = on; }
  protocol::AgentLink& link() { return link_; }
  TestHandler& handler() { return handler_; }

 private:
  static protocol::AgentLinkConfig config(std::uint16_t port) {
    protocol::AgentLinkConfig c;
    c.listen_host = "127.0.0.1";
    c.listen_port = port;
    return c;
  }
  boost::asio::io_context io_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> work_;
  TestHandler handler_;
  bool simulating_ = false;
  protocol::AgentLink link_;
  std::thread thread_;
};

}  // namespace pingpose::gs::test
