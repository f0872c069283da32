#pragma once
// Loopback fixtures for the link tests: a small but real vehicle state machine as the
// agent's CommandHandler, capture/drop filters, and bounded pumping of the io_context.
#include <boost/asio/io_context.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>

#include "pingpose/protocol/link.hpp"

namespace pingpose::protocol::test {

// Runs io handlers until pred() holds or 2 s of real time pass (waiting for loopback
// datagrams; never a fixed sleep).
inline bool pumpUntil(boost::asio::io_context& io, const std::function<bool()>& pred,
                      std::chrono::milliseconds limit = std::chrono::milliseconds(2000)) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  if (io.stopped()) io.restart();
  while (!pred()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    io.run_one_for(std::chrono::milliseconds(10));
  }
  return true;
}

// Runs every handler that is ready now (loopback delivery is synchronous on send).
inline void drain(boost::asio::io_context& io) {
  if (io.stopped()) io.restart();
  for (int i = 0; i < 1000 && io.poll() > 0; ++i) {
  }
}

// A vehicle that flies a 1-D height profile: enough state machine to exercise the
// protocol's command semantics for real (acceptance depends on state, take-off completes).
class MiniVehicle final : public CommandHandler {
 public:
  AgentLink* link = nullptr;
  bool reject_estop = false;
  std::string config_yaml = "controller:\n  rate_hz: 60\n";
  FlightState state = FlightState::kIdle;
  double z_m = 0, target_z_m = 0;
  std::map<CommandKind, int> executed;

  Ack handle(const Command& c, const Sender& sender) override {
    ++executed[c.kind()];
    switch (c.kind()) {
      case CommandKind::kArm:
        if (state != FlightState::kIdle && state != FlightState::kLanded)
          return Ack::rejected(std::string("arm: vehicle is ") + toString(state));
        state = FlightState::kArmed;
        return Ack::accepted();
      case CommandKind::kDisarm:
        if (state != FlightState::kArmed && state != FlightState::kLanded)
          return Ack::rejected("disarm: vehicle is flying");
        state = FlightState::kIdle;
        return Ack::done();
      case CommandKind::kTakeOff:
        if (state != FlightState::kArmed) return Ack::rejected("take_off: not armed");
        state = FlightState::kTakingOff;
        target_z_m = std::get<TakeOffCmd>(c.body).height_m;
        pending_ = {sender, c.id, c.kind()};
        return Ack::inProgress("climbing");
      case CommandKind::kLand:
        if (state != FlightState::kHovering && state != FlightState::kTakingOff)
          return Ack::rejected("land: not flying");
        state = FlightState::kLanding;
        target_z_m = 0;
        pending_ = {sender, c.id, c.kind()};
        return Ack::inProgress("descending");
      case CommandKind::kHold:
      case CommandKind::kSetSetpoint:
        if (state != FlightState::kHovering) return Ack::rejected("not hovering");
        if (auto* s = std::get_if<SetSetpointCmd>(&c.body)) target_z_m = s->z_m;
        return Ack::accepted();
      case CommandKind::kEmergencyStop:
        state = FlightState::kFailsafe;
        return reject_estop ? Ack::rejected("refusing for the test") : Ack::accepted();
      default:
        return Ack::accepted();
    }
  }
  std::string configYaml() override { return config_yaml; }

  // 0.5 m/s towards the target; completions are pushed as "done" acks.
  void step(double dt_s) {
    const double dz = std::clamp(target_z_m - z_m, -0.5 * dt_s, 0.5 * dt_s);
    if (state == FlightState::kTakingOff || state == FlightState::kLanding ||
        state == FlightState::kHovering)
      z_m += dz;
    if (state == FlightState::kTakingOff && std::abs(z_m - target_z_m) < 1e-3) {
      state = FlightState::kHovering;
      complete();
    } else if (state == FlightState::kLanding && z_m <= 1e-3) {
      state = FlightState::kLanded;
      complete();
    }
  }

  StateMessage telemetry(std::uint64_t time_us) const {
    StateMessage s;
    s.time_us = time_us;
    s.flight_state = state;
    s.pose_valid = true;
    s.position_m = {1.6, 0.0, z_m};
    s.setpoint_position_m = {1.6, 0.0, target_z_m};
    s.setpoint_yaw_rad = M_PI;
    s.command.motors_on = state != FlightState::kIdle && state != FlightState::kFailsafe;
    return s;
  }

 private:
  void complete() {
    if (link && pending_.id) {
      Ack done = Ack::done();
      done.command_id = pending_.id;
      done.kind = pending_.kind;
      link->updateAck(pending_.sender, done);
    }
    pending_ = {};
  }
  struct PendingCommand {
    Sender sender;
    std::uint32_t id = 0;
    CommandKind kind = CommandKind::kArm;
  } pending_;
};

// Records every datagram sent and passes it on.
class CaptureFilter final : public DatagramFilter {
 public:
  std::vector<std::vector<std::uint8_t>> sent;
  void send(std::span<const std::uint8_t> d, const Endpoint& to, const EmitFn& emit) override {
    sent.emplace_back(d.begin(), d.end());
    emit(d, to);
  }
};

// Drops the first `count` datagrams of one message type.
class DropTypeFilter final : public DatagramFilter {
 public:
  DropTypeFilter(MessageType type, int count) : type_(type), count_(count) {}
  void send(std::span<const std::uint8_t> d, const Endpoint& to, const EmitFn& emit) override {
    if (count_ > 0 && d.size() > 2 && d[2] == static_cast<std::uint8_t>(type_)) {
      --count_;
      return;
    }
    emit(d, to);
  }

 private:
  MessageType type_;
  int count_;
};

}  // namespace pingpose::protocol::test
