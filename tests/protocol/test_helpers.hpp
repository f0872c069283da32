#pragma once
// Shared fixtures of the protocol tests: a fixed key, sample messages.
#include <cmath>

#include "pingpose/protocol/auth.hpp"
#include "pingpose/protocol/messages.hpp"

namespace pingpose::protocol::test {

// 00 01 02 ... 1f: the key of PROTOCOL.md's examples.
inline Key exampleKey() {
  Key k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(i);
  return k;
}

// A hovering vehicle near the paper's setpoint (1.6, 0, 0.8), facing the pattern.
inline StateMessage sampleState(bool truth) {
  StateMessage s;
  s.time_us = 12345678;
  s.flight_state = FlightState::kHovering;
  s.pose_valid = true;
  s.markers_valid = true;
  s.confidence = 0.93;
  s.position_m = {1.6012, -0.0034, 0.7991};
  s.rpy_rad = {0.0123, -0.0456, 3.1};
  s.velocity_m_s = {0.021, -0.005, 0.0};
  s.markers_px = {{{301.25, 120.5}, {330.0625, 200.0}, {299.5, 280.75}, {420.125, 330.0}}};
  s.setpoint_position_m = {1.6, 0.0, 0.8};
  s.setpoint_yaw_rad = M_PI;
  s.pid[0] = {0.012, 0.001, -0.003, 0.01};
  s.pid[1] = {-0.02, 0.002, 0.004, -0.014};
  s.pid[2] = {0.05, 0.0, 0.0, 0.05};
  s.pid[3] = {0.1, 0.25, -0.05, 0.3};
  s.command = {0.01, -0.014, 0.05, 6.38, true};
  s.timing = {850, 42, 7, 1250};
  if (truth) s.truth = StateMessage::Truth{{1.6, 0.0, 0.8}, {0.0, 0.0, 3.1}};
  return s;
}

// A PX4 flying in offboard mode, handed over to the agent.
inline AutopilotStatus sampleAutopilot() {
  AutopilotStatus a;
  a.time_us = 12400000;
  a.connected = true;
  a.armed = true;
  a.system_status = AutopilotSystemStatus::kActive;
  a.landed_state = LandedState::kInAir;
  a.custom_mode = 393216;  // PX4: main mode 6 (offboard) << 16
  a.battery_voltage_v = 16.2;
  a.battery_remaining_pct = 87;
  a.autopilot = "PX4";
  a.mode = "OFFBOARD";
  a.phase = "engaged";
  a.link = "udp-listen:0.0.0.0:14540";
  return a;
}

}  // namespace pingpose::protocol::test
