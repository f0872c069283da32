#pragma once
// The agent's vehicle over MAVLink 2: a PX4 or ArduPilot flight controller (docs/mavlink.md
// has the state machine, docs/hardware.md the bring-up). Single-threaded: the agent's tick
// calls poll(), observe() and send(); nothing here blocks on the device.
//
// Rules it keeps:
// - Set-points stream for vehicle.mavlink.stream_before_mode_s before the control mode is
//   requested (PX4 refuses OFFBOARD otherwise), then the vehicle is armed; take-off is
//   refused until the autopilot reports both.
// - The mode is never requested by the link on its own: only when the flight manager asks
//   for motors (arm). After the autopilot leaves the control mode (the pilot's RC switch, an
//   autopilot failsafe) the link stops commanding and tells the flight manager (idle, "pilot
//   took over"); it asks again only on the next arm.
// - Motors off from the flight manager is a disarm only while the link has the vehicle
//   engaged; a forced disarm (MAV_CMD_COMPONENT_ARM_DISARM param2 21196) only for the
//   latched states (emergency stop, crash).
// - Autopilot heartbeat silent for heartbeat_timeout_s: an event, arming refused, and in the
//   air a landing (set-points keep streaming, for when the link comes back; the autopilot's
//   own offboard-loss failsafe acts if they do not reach it).
#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pingpose/agent/interfaces.hpp"
#include "pingpose/agent/mavlink_options.hpp"
#include "pingpose/agent/mavlink_transport.hpp"
#include "pingpose/mavlink/codec.hpp"
#include "pingpose/mavlink/messages.hpp"

namespace pingpose::agent {

// Where the link is in handing the vehicle to the agent.
enum class EngagePhase : std::uint8_t {
  kIdle,           // not commanding (only heartbeats and time sync)
  kStreaming,      // set-points streaming, the control mode not yet requested
  kModeRequested,  // DO_SET_MODE sent, waiting for the HEARTBEAT to show the mode
  kArmRequested,   // ARM sent, waiting for the HEARTBEAT to show armed
  kEngaged,        // armed in the control mode: the agent flies
  kDisarming,      // DISARM sent
};
const char* toString(EngagePhase phase);

// What the autopilot last reported, for telemetry and the ground station.
struct AutopilotStatus {
  bool connected = false;  // a heartbeat within heartbeat_timeout_s
  bool ever_connected = false;
  AutopilotKind kind = AutopilotKind::kAuto;  // from the heartbeat (kAuto: none seen)
  std::uint8_t system_id = 0, component_id = 0;
  std::uint32_t custom_mode = 0;
  std::string mode;  // modeName()
  bool armed = false;
  std::uint8_t system_status = 0;  // MAV_STATE
  double battery_v = std::numeric_limits<double>::quiet_NaN();
  int battery_remaining_pct = -1;  // -1: unknown
  std::uint8_t landed_state = 0;   // MAV_LANDED_STATE (0: undefined)
  EngagePhase phase = EngagePhase::kIdle;
  // Autopilot clock minus the agent's, microseconds, and the round trip it was measured
  // over (TIMESYNC); have_timesync false before the first answer.
  bool have_timesync = false;
  double clock_offset_us = 0, timesync_rtt_us = 0;
  std::uint64_t last_heartbeat_us = 0;  // agent clock
};

struct MavlinkLinkStats {
  std::uint64_t messages_in = 0, messages_out = 0;
  std::uint64_t setpoints_out = 0, vision_out = 0;
  std::uint64_t commands_sent = 0, command_retries = 0, commands_failed = 0;
};

class MavlinkVehicle final : public VehicleLink {
 public:
  // mass_kg: the controller's (thrust normalisation). unix_time_us: the clock that stamps
  // signatures (wall clock by default; the signing rules need UTC, not the agent's clock).
  MavlinkVehicle(const MavlinkOptions& options, double mass_kg,
                 std::unique_ptr<MavlinkTransport> transport,
                 std::function<std::uint64_t()> unix_time_us = {});
  // Opens the transport of options.url; the error names the key and the device.
  static Result<std::unique_ptr<MavlinkVehicle>> open(const MavlinkOptions& options,
                                                      double mass_kg);

  void poll(std::uint64_t time_us) override;
  void observe(const VehicleTickInput& input, std::uint64_t time_us) override;
  void send(const VehicleCommand& command, std::uint64_t time_us) override;
  std::string describe() const override;
  std::optional<Eigen::Vector3d> accelerationWorld_m_s2() const override;
  const std::string& armRefusal() const override { return arm_refusal_; }
  const std::string& takeoffRefusal() const override { return takeoff_refusal_; }
  std::optional<VehicleNotice> takeNotice() override;
  void takeEvents(std::vector<VehicleEvent>* out) override;
  const AutopilotReport* autopilotReport() const override { return &report_; }

  const AutopilotStatus& status() const { return status_; }
  // The autopilot's own pose estimate (LOCAL_POSITION_NED and ATTITUDE_QUATERNION): body FRD
  // in its local NED frame; nullopt before both arrived.
  std::optional<Eigen::Isometry3d> reportedPoseNed() const;
  const MavlinkLinkStats& stats() const { return stats_; }
  const mavlink::ParserStats& parserStats() const { return parser_.stats(); }
  const MavlinkTransport& transport() const { return *transport_; }

 private:
  struct PendingCommand {
    mavlink::CommandLong msg;
    std::string what;  // "arm", "set mode OFFBOARD"
    int attempts = 0;
    std::uint64_t sent_us = 0;
    bool in_flight = false;
    std::function<void(bool ok, const std::string& why)> done;
  };

  void onPacket(const mavlink::Packet& p, std::uint64_t time_us);
  void onHeartbeat(const mavlink::Packet& p, const mavlink::Heartbeat& hb, std::uint64_t time_us);
  void onCommandAck(const mavlink::CommandAck& ack, std::uint64_t time_us);
  void checkLink(std::uint64_t time_us);
  // The refusals and the report, from status_: after poll() and send().
  void refreshDerived();
  std::string computeArmRefusal() const;
  std::string computeTakeoffRefusal() const;
  void noteSpecificForce(const Eigen::Vector3d& f_frd, std::uint64_t time_us);
  void serviceCommands(std::uint64_t time_us);
  void queueCommand(std::uint16_t command, std::array<float, 7> params, std::string what,
                    std::function<void(bool, const std::string&)> done, bool urgent = false);
  void advancePhase(const VehicleCommand& command, std::uint64_t time_us);
  void streamSetpoint(const VehicleCommand& command, std::uint64_t time_us);
  void sendVision();
  void sendPeriodic(std::uint64_t time_us);
  void enterPhase(EngagePhase phase, std::uint64_t time_us);
  void requestArm(std::uint64_t time_us);
  void requestDisarm();
  void noteModeAccepted(std::uint32_t mode);
  void disengage(const std::string& reason);
  void event(int severity, std::string text);
  // The autopilot's latest warning (STATUSTEXT, severity warning or worse) from the last few
  // seconds, as " (autopilot: ...)", for refusal reasons; empty if none.
  std::string recentAutopilotReason(std::uint64_t time_us) const;
  AutopilotKind kind() const;
  std::uint8_t targetSystem() const;
  std::uint32_t bootMs(std::uint64_t time_us) const;
  template <class Msg>
  void write(const Msg& msg);
  std::uint64_t unixNow() const;

  MavlinkOptions options_;
  double weight_n_;
  std::unique_ptr<MavlinkTransport> transport_;
  std::function<std::uint64_t()> unix_time_us_;
  mavlink::Parser parser_;
  mavlink::Encoder encoder_;
  std::vector<std::uint8_t> out_;
  AutopilotStatus status_;
  MavlinkLinkStats stats_;
  // What the refusals' and the report's texts are made of, to rebuild them only on a change.
  struct DerivedKey {
    bool ever_connected, connected;
    AutopilotKind kind;
    bool armed;
    EngagePhase phase;
    std::uint32_t custom_mode;
    bool operator==(const DerivedKey&) const = default;
  };
  DerivedKey derived_key_{};
  bool have_derived_ = false;
  std::string arm_refusal_, takeoff_refusal_;
  AutopilotReport report_;

  std::deque<PendingCommand> commands_;
  std::deque<VehicleNotice> notices_;
  std::vector<VehicleEvent> events_;
  std::uint64_t phase_since_us_ = 0;
  std::uint64_t last_heartbeat_out_us_ = 0, last_timesync_out_us_ = 0;
  bool sent_first_periodic_ = false;
  bool lost_reported_ = false;
  std::string last_warning_;
  std::uint64_t last_warning_us_ = 0;
  std::uint64_t now_us_ = 0;
  std::uint64_t acked_us_ = 0;
  std::uint64_t disarm_retry_at_us_ = 0;  // a refused disarm is asked again then (0: not)  // last
                                          // ACCEPTED mode or arm (heartbeat grace)

  // From the autopilot.
  Eigen::Quaterniond q_ned_frd_ = Eigen::Quaterniond::Identity();
  bool have_attitude_ = false;
  bool have_quaternion_ = false;   // ATTITUDE_QUATERNION seen (ATTITUDE then ignored)
  bool have_highres_imu_ = false;  // HIGHRES_IMU seen (SCALED_IMU then ignored)
  Eigen::Vector3d position_ned_m_ = Eigen::Vector3d::Zero();
  bool have_position_ = false;
  Eigen::Vector3d specific_force_frd_ = Eigen::Vector3d::Zero();
  std::uint64_t imu_time_us_ = 0;
  bool have_imu_ = false;
  // The agent's heading minus the autopilot's (W yaw of the same body), from the last pose.
  double yaw_offset_rad_ = 0;
  // Attitude control: the yaw set-point in the autopilot's frame, integrated from the
  // commanded rate and kept near its measured yaw.
  double yaw_setpoint_ned_rad_ = 0;
  std::uint64_t last_setpoint_us_ = 0;
  // From observe(): this tick's flight output and estimate.
  StateEstimate estimate_{};
  FlightOutput flight_{};
  bool have_tick_ = false;
  bool vision_pending_ = false;
  std::uint64_t tick_time_us_ = 0;
  bool land_handed_over_ = false;  // position control: the autopilot lands by MAV_CMD_NAV_LAND
};

}  // namespace pingpose::agent
