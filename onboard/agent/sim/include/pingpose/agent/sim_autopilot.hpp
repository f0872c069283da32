#pragma once
// The built-in quadrotor (SimWorld) behind a MAVLink 2 endpoint, as a PX4 or ArduCopter
// flight controller presents itself to a companion computer, over a real UDP socket. Its own
// attitude loop is the simulator's; it keeps the autopilots' documented mode rules
// (docs/closed-loop.md):
// - PX4: OFFBOARD only after more than 1 s of set-points at more than 2 Hz; in OFFBOARD a
//   set-point gap longer than COM_OF_LOSS_T (1 s) switches to AUTO.LAND; a disarm in the air
//   only when forced (param2 21196); auto-disarm 2 s after landing (COM_DISARM_LAND).
// - ArduCopter: attitude targets obeyed only in GUIDED_NOGPS / GUIDED; none for GUID_TIMEOUT
//   (3 s): level with zero climb; thrust is thrust (GUID_OPTIONS bit 3).
// - Position control (ODOMETRY in, SET_POSITION_TARGET_LOCAL_NED): the last vision pose is
//   its position estimate, flown by its own position controller; refused (PX4) without a
//   vision pose in the last 0.5 s.
// Lockstep: pump() after each agent tick takes what the agent sent and answers, so a run is
// repeatable (loopback UDP delivers before send returns).
#include <deque>
#include <memory>
#include <optional>
#include <string>

#include "pingpose/agent/mavlink_options.hpp"
#include "pingpose/agent/mavlink_transport.hpp"
#include "pingpose/agent/sim_world.hpp"
#include "pingpose/control/position_controller.hpp"
#include "pingpose/mavlink/codec.hpp"
#include "pingpose/mavlink/messages.hpp"

namespace pingpose::agent {

struct SimAutopilotOptions {
  AutopilotKind kind = AutopilotKind::kPx4;
  int system_id = 1, component_id = 1;
  double hover_thrust = 0.5;      // normalised thrust that holds the weight
  double heading_offset_rad = 0;  // its NED north from W's +X, about the vertical
  std::string signing_key;        // hex; empty: unsigned
  std::string refuse_arm_reason;  // non-empty: arming is DENIED with this STATUSTEXT
};

class SimAutopilot {
 public:
  // Sends to the agent's MAVLink port on this host (udp-listen there).
  static Result<std::unique_ptr<SimAutopilot>> open(SimWorld* world, const SimAutopilotOptions& o,
                                                    std::uint16_t agent_port);
  SimAutopilot(SimWorld* world, const SimAutopilotOptions& o,
               std::unique_ptr<MavlinkTransport> transport);

  // Takes the agent's messages and sends telemetry for the simulator's current state.
  void pump();

  // Test hooks: the pilot flips the RC mode switch; arming refusal; silence (link loss).
  void pilotSelectsMode(std::uint32_t custom_mode);
  void setRefuseArm(std::string reason) { options_.refuse_arm_reason = std::move(reason); }
  void setMuted(bool muted) { muted_ = muted; }
  // The next n COMMAND_LONGs are lost on the way (neither acted on nor answered).
  void loseNextCommands(int n) { lose_commands_ = n; }

  std::uint32_t customMode() const { return custom_mode_; }
  bool armed() const { return armed_; }
  std::string modeName() const;
  std::uint64_t setpointsReceived() const { return setpoints_in_; }
  std::uint64_t visionReceived() const { return vision_in_; }
  const mavlink::ParserStats& parserStats() const { return parser_.stats(); }

 private:
  void onPacket(const mavlink::Packet& p, double t);
  void onCommand(const mavlink::Packet& p, const mavlink::CommandLong& c, double t);
  void ack(const mavlink::Packet& p, std::uint16_t command, std::uint8_t result);
  void statusText(std::uint8_t severity, const std::string& text);
  bool acceptMode(std::uint32_t mode, double t, std::string* why) const;
  void noteSetpoint(double t);
  void fly(double t);
  void sendTelemetry(double t);
  void setMode(std::uint32_t mode);
  bool inOffboardLike() const;
  bool positionMode() const;
  template <class Msg>
  void write(const Msg& m);
  // W <-> the autopilot's NED (turned by heading_offset_rad).
  Eigen::Matrix3d R_ned_world() const;

  SimWorld* world_;
  SimAutopilotOptions options_;
  std::unique_ptr<MavlinkTransport> transport_;
  mavlink::Parser parser_;
  mavlink::Encoder encoder_;
  std::vector<std::uint8_t> out_;
  PositionController position_;
  double weight_n_;

  std::uint32_t custom_mode_;
  bool armed_ = false;
  bool muted_ = false;
  int lose_commands_ = 0;
  // Set-point stream: when it started (without a gap over 0.5 s) and the last one.
  double stream_start_s_ = -1, last_setpoint_s_ = -1;
  std::uint64_t setpoints_in_ = 0, vision_in_ = 0;
  enum class Target { kNone, kAttitude, kPosition } target_ = Target::kNone;
  Eigen::Quaterniond q_target_ned_ = Eigen::Quaterniond::Identity();
  double yaw_rate_target_ned_ = 0, thrust_target_ = 0;
  PositionSetpoint position_target_;
  // Vision pose (position control): W, from the agent's ODOMETRY.
  Eigen::Isometry3d vision_T_world_body_ = Eigen::Isometry3d::Identity();
  double last_vision_s_ = -1;
  double landed_since_s_ = -1;
  double last_control_s_ = -1;
  double last_heartbeat_s_ = -10, last_slow_s_ = -10, last_ext_s_ = -10;
  double battery_v_ = 12.6;
};

}  // namespace pingpose::agent
