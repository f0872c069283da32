#pragma once
// Flight states, commands and failsafes around the PositionController. A pure class: the
// caller supplies the time, the pose estimate and whether the ground-station link is alive
// each tick, and sends the returned VehicleCommand to the vehicle. Commands (arm, take_off,
// ...) may be called between ticks; they take effect at once and act on the last tick's
// pose. Nothing here throws, allocates per tick, or reads a clock.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "pingpose/common/flight_state.hpp"
#include "pingpose/common/state_estimate.hpp"
#include "pingpose/common/vehicle.hpp"
#include "pingpose/control/position_controller.hpp"

namespace pingpose {

// What the returned command does.
enum class ControlMode {
  kMotorsOff,        // motors_on = false
  kMotorsIdle,       // armed on the ground: motors spinning at idle thrust, level
  kPositionControl,  // the four PIDs on the pose estimate
  kCoast,            // pose missing briefly: last command, then level at the hover trim
  kLevelDescent,     // pose-loss failsafe: level attitude, open-loop descent
};
const char* toString(ControlMode mode);

enum class FailsafeReason { kNone, kPoseLoss, kLinkLoss };

// Outcome of a command: why it was refused, or what happened.
struct CommandResult {
  bool accepted = false;
  std::string reason;
};

// Predicts whether the camera keeps the pattern in view, for set-points the flight manager is
// asked to fly (the agent implements it with the visibility envelope). Empty: fine; else the
// reason, for the operator. Poses are the set-point's: world frame W, metres, radians.
class SetpointGuard {
 public:
  virtual ~SetpointGuard() = default;
  // The set-point slewing from `from` to `to` (the flight manager's slew law).
  virtual std::optional<std::string> checkMove(const Eigen::Vector3d& from, double from_yaw,
                                               const Eigen::Vector3d& to, double to_yaw) const = 0;
  // A vertical landing at (x, y, yaw) from z_from down to z_floor.
  virtual std::optional<std::string> checkLanding(double x, double y, double yaw, double z_from,
                                                  double z_floor) const = 0;
  // A vertical take-off at (x, y, yaw) from z_floor up to z_to.
  virtual std::optional<std::string> checkClimb(double x, double y, double yaw, double z_floor,
                                                double z_to) const = 0;
};

struct FlightManagerConfig {
  // Pose quality and loss.
  double min_confidence = 0.5;
  double pose_timeout_s = 0.5;  // no good pose this long while flying -> failsafe
  double pose_coast_s = 0.1;    // hold the last command this long, then level at trim
  double pose_recover_s = 0.2;  // good pose this long in pose failsafe -> controlled landing
  // Ground-station link.
  double link_timeout_s = 2.0;  // silent this long while flying -> hold
  double link_hold_s = 5.0;     // then land
  // Setpoint motion (the setpoint is slewed towards the commanded target).
  double takeoff_rate_m_s = 0.4;
  double landing_rate_m_s = 0.3;
  double setpoint_speed_xy_m_s = 0.5;
  double setpoint_yaw_rate_rad_s = 0.8;
  // Yaw towards the pattern: from the hover on, the set-point's heading keeps facing the point
  // setFacePoint() gave (the pattern), wherever the set-point moves; the yaw of set_setpoint is
  // ignored. A take-off climbs at the heading it started with.
  // Widens where the pattern stays in view (docs/envelope.md has the figures).
  bool yaw_towards_pattern = false;
  double takeoff_tolerance_m = 0.05;  // take-off done when within this of the height
  // Taking off longer than this without reaching the height: land (airborne) or motors off
  // (still on the ground), with the reason. Never thrust on the floor indefinitely.
  double takeoff_timeout_s = 15.0;
  // Above the take-off height by more than this counts as airborne (failsafe outcomes).
  double airborne_height_m = 0.1;
  double min_takeoff_height_m = 0.2;  // take_off and set_setpoint height bounds, world Z, m
  double max_height_m = 2.5;
  double idle_thrust_n = 0.5;  // armed on the ground
  // Landing: the setpoint descends to landing_push_below_m under the take-off height;
  // touchdown when the estimated height is within touchdown_height_margin_m of the take-off
  // height and |estimated vertical speed| < touchdown_speed_m_s for touchdown_time_s.
  double landing_push_below_m = 0.1;
  double touchdown_height_margin_m = 0.04;
  double touchdown_speed_m_s = 0.1;
  double touchdown_time_s = 0.3;
  // Filter off: low-pass of the state estimate's differenced position (state_estimator.hpp).
  double velocity_filter_hz = 5.0;
  // Pose-loss failsafe: without a pose only time is known, so the descent is planned once:
  // level attitude and a constant thrust below the learned hover trim (the vertical part of
  // the thrust commanded under position control, low-passed with trim_filter_tau_s) by
  // mass * a, with a chosen so that the vehicle reaches the floor (take-off
  // height) at failsafe_touchdown_speed_m_s from the height and vertical speed last seen
  // (a >= failsafe_min_descent_accel_m_s2). Drag only makes it slower. The motors are cut
  // after failsafe_time_margin * (planned descent time) + 1 s, at most
  // failsafe_max_descent_s: cutting late is harmless (below the weight it rests on the
  // floor), cutting early is a fall.
  double failsafe_touchdown_speed_m_s = 0.7;
  // With inertial vertical speed: descend at this rate, thrust = trim + mass * gain * error.
  // The same law levels a pose gap past pose_coast_s: towards still, or this rate landing.
  double failsafe_descent_speed_m_s = 0.35;
  double failsafe_descent_gain_1_s = 3.0;
  double trim_filter_tau_s = 2.0;
  double failsafe_min_descent_accel_m_s2 = 0.05;
  double failsafe_time_margin = 2.0;
  double failsafe_max_descent_s = 15.0;
  // Tick timing: the first tick, and any gap longer than max_dt_s, uses nominal_dt_s.
  double nominal_dt_s = 1.0 / 60.0;
  double max_dt_s = 0.2;

  // Empty when valid, else a message naming the key (flight.*).
  std::optional<std::string> validate() const;
};

struct FlightOutput {
  VehicleCommand command;
  ControlMode mode = ControlMode::kMotorsOff;
  FlightState state = FlightState::kIdle;
  FailsafeReason failsafe = FailsafeReason::kNone;
  PositionSetpoint setpoint;  // the slewed setpoint the controller tracks
};

class FlightManager {
 public:
  // Both configs must validate().
  explicit FlightManager(const FlightManagerConfig& config = {},
                         const PositionControllerConfig& control = {});

  // Idle or landed -> armed. Refused in the latched states (emergency_stopped, crashed).
  CommandResult arm();
  // Idle, armed or landed -> idle. Refused while flying (land, or emergency_stop) and in the
  // latched states (reset).
  CommandResult disarm();
  // Armed -> taking off to world height height_m above the current x, y, keeping the yaw.
  // Needs a good pose on the last tick.
  CommandResult takeOff(double height_m);
  // Taking off, hovering or link-loss hold -> landing straight down from the setpoint.
  CommandResult land();
  // Taking off, hovering or landing -> hovering at the current setpoint.
  CommandResult hold();
  // New target while taking off or hovering; the setpoint slews there. World frame, m, rad.
  CommandResult setSetpoint(double x_m, double y_m, double z_m, double yaw_rad);
  // Any state -> emergency_stopped with the motors off at once; latched until reset().
  CommandResult emergencyStop();
  // The vehicle reports a crash: crashed with the motors off, latched until reset(). The
  // reason is kept as long as its transition is in the log.
  void vehicleCrashed(const std::string& reason);
  // The vehicle stopped taking the agent's commands by itself (the pilot took over with the
  // RC, the autopilot refused to arm or left the control mode): any state but idle and the
  // latched ones -> idle with the reason; the output is motors-off, which the vehicle link
  // must not turn into a disarm it was not asked for (vehicle_link rules).
  void vehicleDisengaged(const std::string& reason);
  // The vehicle asks for a landing (its autopilot link is lost in flight): taking off,
  // hovering or link-loss hold -> landing with the reason; else nothing.
  void vehicleRequestsLanding(const std::string& reason);
  // What the vehicle refuses now, checked by arm() and takeOff(): arm_refusal (e.g. "the
  // autopilot link is lost"), takeoff_refusal (e.g. "waiting for the autopilot to enter
  // OFFBOARD"); empty: allowed. Set when they change (the simulator never sets them).
  void setVehicleRefusals(std::string arm_refusal, std::string takeoff_refusal) {
    vehicle_arm_refusal_ = std::move(arm_refusal);
    vehicle_takeoff_refusal_ = std::move(takeoff_refusal);
  }
  // Emergency_stopped, crashed, idle or landed -> idle. Refused while armed or flying.
  CommandResult reset();
  // Consulted by takeOff, setSetpoint and land (not owned; nullptr: no check).
  void setGuard(const SetpointGuard* guard) { guard_ = guard; }
  // The world point (x, y) that yaw_towards_pattern faces.
  void setFacePoint(const Eigen::Vector2d& point_world_m) { face_point_world_m_ = point_world_m; }
  // The heading the set-point at p should have: facing the face point in yaw_towards_pattern
  // mode, else yaw_rad.
  double headingFor(const Eigen::Vector3d& p, double yaw_rad) const;

  // One tick at time_s (seconds, any origin, increasing). link_alive: a message from the
  // ground station arrived since the last tick (or the link is otherwise known alive).
  FlightOutput update(double time_s, const StateEstimate& pose, bool link_alive);

  FlightState state() const { return state_; }
  FailsafeReason failsafeReason() const { return failsafe_; }
  const PositionSetpoint& setpoint() const { return setpoint_; }
  const PositionSetpoint& target() const { return target_; }
  // Every state change, numbered from 0; the last kTransitionLog are kept, so a reader that
  // remembers how many it has seen gets each one, even several between two ticks.
  struct Transition {
    FlightState from = FlightState::kIdle, to = FlightState::kIdle;
    const char* reason = "";
    // The command that made the change (its protocol name, e.g. "hold"); nullptr for changes
    // the flight manager made itself (failsafes, take-off done, touchdown).
    const char* command = nullptr;
  };
  static constexpr std::uint64_t kTransitionLog = 16;
  std::uint64_t transitionCount() const { return transition_count_; }
  // Transition k, or nullptr once it has left the log (or is not there yet).
  const Transition* transitionAt(std::uint64_t k) const {
    if (k >= transition_count_ || transition_count_ - k > kTransitionLog) return nullptr;
    return &transitions_[k % kTransitionLog];
  }
  const char* lastTransitionReason() const {
    return transition_count_ ? transitions_[(transition_count_ - 1) % kTransitionLog].reason
                             : "start";
  }
  const FlightOutput& lastOutput() const { return output_; }
  const PositionController& controller() const { return controller_; }
  // For live gain changes.
  PositionController& controller() { return controller_; }
  const FlightManagerConfig& config() const { return config_; }
  // The state estimate's velocity at the last good pose (W, m/s); zero before any.
  Eigen::Vector3d velocityEstimate_world_m_s() const {
    return velocity_est_world_m_s_.value_or(Eigen::Vector3d::Zero());
  }

 private:
  // Enters next and logs the change, made by command (nullptr: by the flight manager itself);
  // returns reason (for the command's acknowledgement).
  const char* transition(FlightState next, const char* reason, const char* command = nullptr);
  // A reason made at run time, kept in the slot of the transition about to be logged; for
  // that transition's reason.
  const char* keepReason(const std::string& reason);
  // update()'s steps, in this order. Advances the clock to time_s and returns the step to
  // integrate over; none (the tick changes nothing) when time_s is not finite or not after
  // the last tick.
  std::optional<double> advanceTime(double time_s);
  // Pose quality, and the last good pose with its time and velocity.
  void notePose(const StateEstimate& pose);
  // The failsafe transitions: entering on pose loss, link loss or a take-off timeout while
  // flying, and the ends of the link hold and of the pose-loss descent.
  void checkFailsafes();
  void checkFlightFailsafes(bool pose_lost, bool link_lost);
  void enterLinkFailsafe();
  void checkLinkHoldEnd(bool link_lost);
  void checkPoseFailsafeEnd();
  // The state's command and mode (update() fills in the state, failsafe and set-point), and
  // the transitions on what the tick's control shows: take-off height reached, touchdown.
  FlightOutput stateOutput(double dt_s, const StateEstimate& pose);
  void levelDescent(const StateEstimate& pose, FlightOutput* out) const;
  void positionControlled(double dt_s, const StateEstimate& pose, FlightOutput* out);
  void checkTouchdown(const Eigen::Vector3d& p, FlightOutput* out);
  void enterPoseFailsafe();
  void slewSetpoint(double dt_s);
  VehicleCommand positionControl(const StateEstimate& pose);
  // Level-flight thrust that drives the inertial vertical speed vz to target_vz (m/s).
  double verticalSpeedThrust_n(double target_vz, double vz) const;
  bool flying() const;
  bool latched() const { return isLatched(state_); }
  bool airborne() const {
    return last_T_world_body_.translation().z() > ground_z_m_ + config_.airborne_height_m;
  }
  void startLanding(const char* reason, const char* command = nullptr);

  FlightManagerConfig config_;
  const SetpointGuard* guard_ = nullptr;
  Eigen::Vector2d face_point_world_m_ = Eigen::Vector2d::Zero();
  PositionController controller_;
  FlightState state_ = FlightState::kIdle;
  FailsafeReason failsafe_ = FailsafeReason::kNone;
  std::array<Transition, kTransitionLog> transitions_{};
  // Reasons made at run time (crashes), one per log slot: alive as long as their transition.
  std::array<std::string, kTransitionLog> owned_reasons_{};
  std::uint64_t transition_count_ = 0;
  FlightOutput output_;
  PositionSetpoint setpoint_;
  PositionSetpoint target_;

  double time_s_ = 0;
  bool have_time_ = false;
  // Pose bookkeeping.
  bool pose_good_ = false;
  bool ever_good_pose_ = false;
  // After a reset: take-off waits until the pose has been good for pose_recover_s.
  bool fresh_pose_needed_ = false;
  double last_good_pose_time_s_ = 0;
  double good_since_s_ = 0;
  Eigen::Isometry3d last_T_world_body_ = Eigen::Isometry3d::Identity();
  std::optional<Eigen::Vector3d> velocity_est_world_m_s_;  // of the last good pose, if it had one
  double last_control_time_s_ = 0;
  bool have_control_time_ = false;
  // Link bookkeeping.
  double last_link_time_s_ = 0;
  // Take-off and landing.
  double ground_z_m_ = 0;
  double takeoff_start_s_ = 0;
  double touchdown_since_s_ = -1;
  // Failsafe.
  double failsafe_start_s_ = 0;
  double failsafe_thrust_n_ = 0;
  double trim_thrust_n_ = 0;  // learned hover thrust, N
  double failsafe_cut_s_ = 0;
  bool failsafe_inertial_ = false;
  // setVehicleRefusals().
  std::string vehicle_arm_refusal_;
  std::string vehicle_takeoff_refusal_;
};

// "from -> to (reason)", as events and logs show a state change.
std::string toString(const FlightManager::Transition& t);

}  // namespace pingpose
