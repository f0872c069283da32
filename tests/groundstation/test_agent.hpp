#pragma once
// A small agent for the ground-station tests: a real protocol::AgentLink on loopback, run on
// its own thread, with a handler that keeps a flight state (idle -> armed -> taking off ->
// hovering -> landing -> landed) and rejects what a flight manager would.
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>

#include <atomic>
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
      case protocol::CommandKind::kSetGains:
        ++gains_set_;
        last_gains_ = std::get<protocol::SetGainsCmd>(command.body);
        return protocol::Ack::accepted();
      case protocol::CommandKind::kEmergencyStop:
        state_ = FS::kIdle;
        return protocol::Ack::accepted("motors off");
      default:
        return protocol::Ack::accepted();
    }
  }
  std::string configYaml() override {
    return "control:\n  roll: {kp: 0.75, ki: 0.25, kd: 0.55, integral_limit: 0.1}\n"
           "  pitch: {kp: 0.75, ki: 0.25, kd: 0.55, integral_limit: 0.1}\n"
           "  yaw: {kp: 2.0, ki: 0.3, kd: 0.0, integral_limit: 0.3}\n"
           "  thrust: {kp: 6.0, ki: 3.0, kd: 3.5, integral_limit: 2.0}\n"
           "  max_tilt_rad: 0.35\n  max_yaw_rate_rad_s: 1.0\n";
  }
  protocol::FlightState state() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return state_;
  }
  int gainsSet() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return gains_set_;
  }
  protocol::SetGainsCmd lastGains() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_gains_;
  }

 private:
  mutable std::mutex mutex_;
  protocol::FlightState state_ = protocol::FlightState::kIdle;
  int gains_set_ = 0;
  protocol::SetGainsCmd last_gains_;
};

class TestAgent {
 public:
  explicit TestAgent(const protocol::Key& key)
      : work_(boost::asio::make_work_guard(io_)), link_(io_, config(), key, handler_) {
    if (auto e = link_.open()) throw std::runtime_error(*e);
    thread_ = std::thread([this] { io_.run(); });
  }
  ~TestAgent() {
    work_.reset();
    io_.stop();
    thread_.join();
  }
  std::uint16_t port() const { return link_.localPort(); }
  protocol::AgentLink& link() { return link_; }
  TestHandler& handler() { return handler_; }

 private:
  static protocol::AgentLinkConfig config() {
    protocol::AgentLinkConfig c;
    c.listen_host = "127.0.0.1";
    c.listen_port = 0;
    return c;
  }
  boost::asio::io_context io_;
  boost::asio::executor_work_guard<boost::asio::io_context::executor_type> work_;
  TestHandler handler_;
  protocol::AgentLink link_;
  std::thread thread_;
};

}  // namespace pingpose::gs::test
