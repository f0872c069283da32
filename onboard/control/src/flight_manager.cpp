#include "pingpose/control/flight_manager.hpp"
#include "pingpose/control/control_fields.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "pingpose/common/range_check.hpp"
#include "pingpose/common/transforms.hpp"

namespace pingpose {

namespace {

CommandResult accept(std::string reason) {
  return {true, std::move(reason)};
}
CommandResult refuse(std::string reason) {
  return {false, std::move(reason)};
}

// The link's refusal text (rangeError), with the configuration keys the limits come from.
std::optional<std::string> outside(const char* cmd, const char* name, double v, double lo,
                                   double hi, const char* keys) {
  auto e = rangeError(cmd, name, v, lo, hi);
  if (e) *e += std::string(" (") + keys + ")";
  return e;
}

const char* latchedRefusal(FlightState s) {
  return s == FlightState::kCrashed ? "the vehicle crashed: send reset first"
                                    : "emergency-stopped: send reset first";
}

double yawOf(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d& R = T.linear();
  return std::atan2(R(1, 0), R(0, 0));
}

VehicleCommand level(double thrust_n) {
  VehicleCommand c;
  c.thrust_n = thrust_n;
  c.motors_on = true;
  return c;
}

}  // namespace

const char* toString(ControlMode m) {
  switch (m) {
    case ControlMode::kMotorsOff:
      return "motors_off";
    case ControlMode::kMotorsIdle:
      return "motors_idle";
    case ControlMode::kPositionControl:
      return "position_control";
    case ControlMode::kCoast:
      return "coast";
    case ControlMode::kLevelDescent:
      return "level_descent";
  }
  return "?";
}

std::optional<std::string> FlightManagerConfig::validate() const {
  if (auto e = checkRanges(*this)) return e;
  if (!(pose_coast_s <= pose_timeout_s))
    return std::string("pose_coast_s: must be <= pose_timeout_s");
  if (!(max_height_m > min_takeoff_height_m))
    return std::string("max_height_m: must exceed min_takeoff_height_m");
  if (!(max_dt_s >= nominal_dt_s)) return std::string("max_dt_s: must be >= nominal_dt_s");
  return std::nullopt;
}

FlightManager::FlightManager(const FlightManagerConfig& config,
                             const PositionControllerConfig& control)
    : config_(config), controller_(control) {
  assert(!config_.validate());
}

bool FlightManager::flying() const {
  return state_ == FlightState::kTakingOff || state_ == FlightState::kHovering ||
         state_ == FlightState::kLanding || state_ == FlightState::kFailsafe;
}

const char* FlightManager::transition(FlightState next, const char* reason, const char* command) {
  if (next != FlightState::kFailsafe) failsafe_ = FailsafeReason::kNone;
  transitions_[transition_count_ % kTransitionLog] = Transition{state_, next, reason, command};
  ++transition_count_;
  state_ = next;
  touchdown_since_s_ = -1;
  return reason;
}

std::string toString(const FlightManager::Transition& t) {
  return std::string(toString(t.from)) + " -> " + toString(t.to) + " (" + t.reason + ")";
}

CommandResult FlightManager::arm() {
  if (latched()) return refuse(std::string("arm refused: ") + latchedRefusal(state_));
  if (state_ != FlightState::kIdle && state_ != FlightState::kLanded)
    return refuse("arm refused: only from idle or landed");
  if (!vehicle_arm_refusal_.empty()) return refuse("arm refused: " + vehicle_arm_refusal_);
  return accept(transition(FlightState::kArmed, "armed by command", "arm"));
}

CommandResult FlightManager::disarm() {
  if (latched()) return refuse(std::string("disarm refused: ") + latchedRefusal(state_));
  if (flying()) return refuse("disarm refused while flying: land or emergency_stop");
  return accept(transition(FlightState::kIdle, "disarmed by command", "disarm"));
}

double FlightManager::headingFor(const Eigen::Vector3d& p, double yaw_rad) const {
  if (!config_.yaw_towards_pattern) return yaw_rad;
  return std::atan2(face_point_world_m_.y() - p.y(), face_point_world_m_.x() - p.x());
}

CommandResult FlightManager::reset() {
  if (!acceptsReset(state_))
    return refuse(std::string("reset refused: only with the motors off (the state is ") +
                  toString(state_) + ")");
  controller_.reset();
  have_control_time_ = false;
  // The vehicle may be put back elsewhere (the simulator's start pose): poses from before the
  // reset count for nothing, so a take-off waits for fresh ones.
  pose_good_ = false;
  ever_good_pose_ = false;
  velocity_est_world_m_s_.reset();
  fresh_pose_needed_ = true;
  return accept(transition(FlightState::kIdle, "reset by command", "reset"));
}

const char* FlightManager::keepReason(const std::string& reason) {
  std::string& kept = owned_reasons_[transition_count_ % kTransitionLog];  // the next one's slot
  kept = reason;
  return kept.c_str();
}

void FlightManager::vehicleCrashed(const std::string& reason) {
  if (state_ == FlightState::kCrashed) return;
  transition(FlightState::kCrashed, keepReason(reason));
  output_.command = VehicleCommand{};
  output_.mode = ControlMode::kMotorsOff;
  output_.state = state_;
}

void FlightManager::vehicleDisengaged(const std::string& reason) {
  if (state_ == FlightState::kIdle || latched()) return;
  transition(FlightState::kIdle, keepReason(reason));
  controller_.reset();
  have_control_time_ = false;
  output_.command = VehicleCommand{};
  output_.mode = ControlMode::kMotorsOff;
  output_.state = state_;
}

void FlightManager::vehicleRequestsLanding(const std::string& reason) {
  const bool holding = state_ == FlightState::kFailsafe && failsafe_ == FailsafeReason::kLinkLoss;
  if (state_ != FlightState::kTakingOff && state_ != FlightState::kHovering && !holding) return;
  startLanding(keepReason(reason));
}

CommandResult FlightManager::takeOff(double height_m) {
  if (latched()) return refuse(std::string("take_off refused: ") + latchedRefusal(state_));
  if (state_ != FlightState::kArmed) return refuse("take_off refused: only when armed");
  if (auto e = outside("take_off", "height_m", height_m, config_.min_takeoff_height_m,
                       config_.max_height_m, "flight.min_takeoff_height_m, flight.max_height_m"))
    return refuse(*e);
  if (!pose_good_) return refuse("take_off refused: no good pose");
  if (!vehicle_takeoff_refusal_.empty())
    return refuse("take_off refused: " + vehicle_takeoff_refusal_);
  if (fresh_pose_needed_ && time_s_ - good_since_s_ < config_.pose_recover_s)
    return refuse(
        "take_off refused: no steady pose since the reset yet (good for less than "
        "flight.pose_recover_s)");
  const Eigen::Vector3d p = last_T_world_body_.translation();
  if (height_m <= p.z() + config_.takeoff_tolerance_m)
    return refuse("take_off refused: height not above the vehicle");
  if (guard_) {
    // The climb is straight up at the vehicle's heading.
    if (auto why = guard_->checkClimb(p.x(), p.y(), yawOf(last_T_world_body_), p.z(), height_m))
      return refuse("take_off refused: " + *why);
  }
  ground_z_m_ = p.z();
  takeoff_start_s_ = time_s_;
  setpoint_.position_world_m = p;
  setpoint_.yaw_rad = yawOf(last_T_world_body_);
  target_ = setpoint_;
  target_.position_world_m.z() = height_m;
  controller_.reset();
  trim_thrust_n_ = controller_.config().hoverThrust_n();
  have_control_time_ = false;
  return accept(transition(FlightState::kTakingOff, "take-off by command", "take_off"));
}

CommandResult FlightManager::land() {
  if (state_ == FlightState::kLanding) return accept("already landing");
  const bool link_hold = state_ == FlightState::kFailsafe && failsafe_ == FailsafeReason::kLinkLoss;
  if (state_ != FlightState::kTakingOff && state_ != FlightState::kHovering && !link_hold)
    return refuse("land refused: not in a position-controlled flight");
  if (guard_) {
    // The set-point may still be slewing: the landing starts from where it is now.
    const Eigen::Vector3d& sp = setpoint_.position_world_m;
    if (auto why = guard_->checkLanding(sp.x(), sp.y(), headingFor(sp, setpoint_.yaw_rad), sp.z(),
                                        ground_z_m_))
      return refuse("land refused: " + *why);
  }
  startLanding("landing by command", "land");
  return accept("landing by command");
}

void FlightManager::startLanding(const char* reason, const char* command) {
  target_ = setpoint_;
  target_.position_world_m.z() = ground_z_m_ - config_.landing_push_below_m;
  transition(FlightState::kLanding, reason, command);
}

CommandResult FlightManager::hold() {
  if (state_ != FlightState::kTakingOff && state_ != FlightState::kHovering &&
      state_ != FlightState::kLanding)
    return refuse("hold refused: only while taking off, hovering or landing");
  // A hover on the floor would hold thrust there with no take-off timeout left to end it.
  if (state_ == FlightState::kTakingOff && !airborne())
    return refuse("hold refused: still on the ground (land or emergency_stop)");
  target_ = setpoint_;
  return accept(transition(FlightState::kHovering, "hold by command", "hold"));
}

CommandResult FlightManager::setSetpoint(double x_m, double y_m, double z_m, double yaw_rad) {
  if (state_ != FlightState::kTakingOff && state_ != FlightState::kHovering)
    return refuse("set_setpoint refused: only while taking off or hovering");
  if (!(std::isfinite(x_m) && std::isfinite(y_m) && std::isfinite(z_m) && std::isfinite(yaw_rad)))
    return refuse("set_setpoint refused: not finite");
  if (auto e = outside("set_setpoint", "z_m", z_m, config_.min_takeoff_height_m,
                       config_.max_height_m, "flight.min_takeoff_height_m, flight.max_height_m"))
    return refuse(*e);
  const Eigen::Vector3d to(x_m, y_m, z_m);
  const double to_yaw = wrapAngle(headingFor(to, yaw_rad));
  if (guard_) {
    if (auto why = guard_->checkMove(setpoint_.position_world_m, setpoint_.yaw_rad, to, to_yaw))
      return refuse("set_setpoint refused: " + *why);
  }
  target_.position_world_m = to;
  target_.yaw_rad = to_yaw;
  return accept("setpoint set");
}

CommandResult FlightManager::emergencyStop() {
  const char* reason = state_ == FlightState::kEmergencyStopped
                           ? "emergency stop: motors off (already stopped)"
                           : transition(FlightState::kEmergencyStopped,
                                        "emergency stop: motors off until reset", "emergency_stop");
  output_.command = VehicleCommand{};
  output_.mode = ControlMode::kMotorsOff;
  output_.state = state_;
  return accept(reason);
}

void FlightManager::enterPoseFailsafe() {
  failsafe_start_s_ = time_s_;
  const double vz = velocity_est_world_m_s_ ? velocity_est_world_m_s_->z() : 0.0;
  const double since_pose = time_s_ - last_good_pose_time_s_;
  const double height =
      std::max(0.01, last_T_world_body_.translation().z() + vz * since_pose - ground_z_m_);
  // Impact speed^2 = vz^2 + 2 a h, whichever way the vehicle was moving.
  const double v_t = config_.failsafe_touchdown_speed_m_s;
  const double a =
      std::max(config_.failsafe_min_descent_accel_m_s2, (v_t * v_t - vz * vz) / (2.0 * height));
  const double descent_s = (vz + std::sqrt(vz * vz + 2.0 * a * height)) / a;
  failsafe_thrust_n_ = trim_thrust_n_ - controller_.config().mass_kg * a;
  failsafe_cut_s_ = time_s_ + std::min(config_.failsafe_max_descent_s,
                                       config_.failsafe_time_margin * descent_s + 1.0);
  if (failsafe_inertial_) {
    // Closed loop on the inertial vertical speed: the descent time follows from the rate.
    const double inertial_s = height / config_.failsafe_descent_speed_m_s;
    failsafe_cut_s_ = time_s_ + std::min(config_.failsafe_max_descent_s,
                                         config_.failsafe_time_margin * inertial_s + 1.0);
  }
  failsafe_ = FailsafeReason::kPoseLoss;
  transition(FlightState::kFailsafe, "failsafe: pose lost while flying, level descent");
}

double FlightManager::verticalSpeedThrust_n(double target_vz, double vz) const {
  const PositionControllerConfig& cc = controller_.config();
  return std::clamp(
      trim_thrust_n_ + cc.mass_kg * config_.failsafe_descent_gain_1_s * (target_vz - vz),
      cc.thrust_min_n, cc.thrust_max_n);
}

void FlightManager::slewSetpoint(double dt) {
  Eigen::Vector3d& sp = setpoint_.position_world_m;
  // On the straight line to the target, as fast as the slowest axis's limit allows: a climb
  // or descent slows the horizontal part of the move to its pace, so the vehicle tilts less.
  const Eigen::Vector3d d = target_.position_world_m - sp;
  double step = 1.0;
  const double len_xy = d.head<2>().norm();
  const double max_xy = config_.setpoint_speed_xy_m_s * dt;
  if (len_xy > max_xy) step = max_xy / len_xy;
  const double max_z = (d.z() > 0 ? config_.takeoff_rate_m_s : config_.landing_rate_m_s) * dt;
  if (std::abs(d.z()) * step > max_z) step = max_z / std::abs(d.z());
  sp += step * d;
  // Facing the pattern from the hover on: a take-off climbs at the heading it started with.
  if (config_.yaw_towards_pattern && state_ != FlightState::kTakingOff)
    target_.yaw_rad = headingFor(sp, target_.yaw_rad);
  const double max_yaw = config_.setpoint_yaw_rate_rad_s * dt;
  setpoint_.yaw_rad =
      wrapAngle(setpoint_.yaw_rad +
                std::clamp(wrapAngle(target_.yaw_rad - setpoint_.yaw_rad), -max_yaw, max_yaw));
}

VehicleCommand FlightManager::positionControl(const StateEstimate& pose) {
  if (!pose_good_) {
    // Keep the last command through a dropout of a frame or two; beyond that, level out so
    // a stale tilt does not carry the vehicle away before the failsafe decides. With an
    // inertial vertical speed, hold it (still, or the failsafe's descent rate when landing)
    // rather than the trim thrust, which keeps whatever vertical speed the last pose left
    // behind (docs/closed-loop.md, Failsafes: the pose gaps of the pattern-loss landings).
    if (time_s_ - last_good_pose_time_s_ <= config_.pose_coast_s) return output_.command;
    if (pose.inertial_vertical_velocity_m_s &&
        std::isfinite(*pose.inertial_vertical_velocity_m_s)) {
      const double target_vz =
          state_ == FlightState::kLanding ? -config_.failsafe_descent_speed_m_s : 0.0;
      return level(verticalSpeedThrust_n(target_vz, *pose.inertial_vertical_velocity_m_s));
    }
    return level(trim_thrust_n_);
  }
  double dt_ctrl = config_.nominal_dt_s;
  if (have_control_time_) {
    dt_ctrl = time_s_ - last_control_time_s_;
    if (dt_ctrl > config_.max_dt_s || !(dt_ctrl > 0)) {
      controller_.resetDerivatives();
      dt_ctrl = config_.nominal_dt_s;
    }
  }
  last_control_time_s_ = time_s_;
  have_control_time_ = true;
  const VehicleCommand cmd =
      controller_.update(pose.T_world_body, setpoint_, dt_ctrl, pose.velocity_world_m_s);
  // Learn the hover trim from what actually holds the vehicle up (vertical thrust part).
  if (state_ != FlightState::kTakingOff ||
      pose.T_world_body.translation().z() > ground_z_m_ + 0.1) {
    const Eigen::Vector3d rpy = rollPitchYaw(pose.T_world_body.linear());
    const double vertical = cmd.thrust_n * std::cos(rpy.x()) * std::cos(rpy.y());
    trim_thrust_n_ +=
        (1.0 - std::exp(-dt_ctrl / config_.trim_filter_tau_s)) * (vertical - trim_thrust_n_);
  }
  return cmd;
}

FlightOutput FlightManager::update(double time_s, const StateEstimate& pose, bool link_alive) {
  const std::optional<double> dt = advanceTime(time_s);
  if (!dt) return output_;
  failsafe_inertial_ = pose.inertial_vertical_velocity_m_s.has_value();
  notePose(pose);
  if (link_alive) last_link_time_s_ = time_s_;
  checkFailsafes();
  FlightOutput out = stateOutput(*dt, pose);
  out.state = state_;
  out.failsafe = failsafe_;
  out.setpoint = setpoint_;
  output_ = out;
  return out;
}

std::optional<double> FlightManager::advanceTime(double time_s) {
  if (!std::isfinite(time_s)) return std::nullopt;
  double dt = config_.nominal_dt_s;
  if (have_time_) {
    dt = time_s - time_s_;
    if (!(dt > 0)) return std::nullopt;  // time must advance
    dt = std::min(dt, config_.max_dt_s);
  } else {
    last_link_time_s_ = time_s;  // the link's silence counts from the first tick
  }
  time_s_ = time_s;
  have_time_ = true;
  return dt;
}

void FlightManager::notePose(const StateEstimate& pose) {
  const bool good = pose.valid && pose.confidence >= config_.min_confidence &&
                    pose.T_world_body.matrix().allFinite() &&
                    (!pose.velocity_world_m_s || pose.velocity_world_m_s->allFinite());
  if (good) {
    if (!pose_good_) good_since_s_ = time_s_;
    // The stage's velocity, held through pose gaps for the touchdown check and failsafes.
    velocity_est_world_m_s_ = pose.velocity_world_m_s;
    last_T_world_body_ = pose.T_world_body;
    last_good_pose_time_s_ = time_s_;
    ever_good_pose_ = true;
  }
  pose_good_ = good;
  if (good && time_s_ - good_since_s_ >= config_.pose_recover_s) fresh_pose_needed_ = false;
}

void FlightManager::checkFailsafes() {
  const bool pose_lost =
      !ever_good_pose_ || time_s_ - last_good_pose_time_s_ > config_.pose_timeout_s;
  const bool link_lost = time_s_ - last_link_time_s_ > config_.link_timeout_s;
  if (state_ == FlightState::kTakingOff || state_ == FlightState::kHovering ||
      state_ == FlightState::kLanding ||
      (state_ == FlightState::kFailsafe && failsafe_ == FailsafeReason::kLinkLoss)) {
    checkFlightFailsafes(pose_lost, link_lost);
  } else if (state_ == FlightState::kFailsafe && failsafe_ == FailsafeReason::kPoseLoss) {
    checkPoseFailsafeEnd();
  }
}

void FlightManager::checkFlightFailsafes(bool pose_lost, bool link_lost) {
  if (pose_lost) {
    enterPoseFailsafe();
  } else if (link_lost && (state_ == FlightState::kTakingOff || state_ == FlightState::kHovering)) {
    enterLinkFailsafe();
  } else if (state_ == FlightState::kFailsafe) {
    checkLinkHoldEnd(link_lost);
  } else if (state_ == FlightState::kTakingOff &&
             time_s_ - takeoff_start_s_ > config_.takeoff_timeout_s) {
    if (airborne())
      startLanding("take-off timeout: height not reached in flight.takeoff_timeout_s, landing");
    else
      transition(FlightState::kLanded,
                 "take-off timeout: still on the ground after flight.takeoff_timeout_s, "
                 "motors off");
  }
}

void FlightManager::enterLinkFailsafe() {
  if (!airborne()) {
    // Nothing to hold on the floor: the failsafe ends where it starts, motors off.
    transition(FlightState::kLanded, "failsafe: link silent on the ground, motors off");
    return;
  }
  target_ = setpoint_;
  failsafe_ = FailsafeReason::kLinkLoss;
  failsafe_start_s_ = time_s_;
  transition(FlightState::kFailsafe, "failsafe: link silent, holding position");
}

void FlightManager::checkLinkHoldEnd(bool link_lost) {
  if (!link_lost) {
    if (airborne())
      transition(FlightState::kHovering, "link restored: hovering");
    else
      startLanding("link restored on the ground: landing");
  } else if (time_s_ - failsafe_start_s_ > config_.link_hold_s) {
    startLanding("failsafe: link silent after the hold time, landing");
  }
}

void FlightManager::checkPoseFailsafeEnd() {
  if (pose_good_ && time_s_ - good_since_s_ >= config_.pose_recover_s) {
    // Land under position control from where the vehicle is, above the held x, y.
    setpoint_.position_world_m.z() = last_T_world_body_.translation().z();
    target_ = setpoint_;
    target_.position_world_m.z() = ground_z_m_ - config_.landing_push_below_m;
    controller_.resetDerivatives();
    have_control_time_ = false;
    transition(FlightState::kLanding, "pose back in failsafe: position-controlled landing");
  } else if (time_s_ >= failsafe_cut_s_) {
    transition(FlightState::kLanded, "failsafe descent time over: motors cut");
  }
}

FlightOutput FlightManager::stateOutput(double dt, const StateEstimate& pose) {
  FlightOutput out;
  switch (state_) {
    case FlightState::kIdle:
    case FlightState::kLanded:
    case FlightState::kEmergencyStopped:
    case FlightState::kCrashed:
      out.mode = ControlMode::kMotorsOff;
      break;
    case FlightState::kArmed:
      out.mode = ControlMode::kMotorsIdle;
      out.command = level(config_.idle_thrust_n);
      break;
    case FlightState::kFailsafe:
      if (failsafe_ == FailsafeReason::kPoseLoss) {
        levelDescent(pose, &out);
        break;
      }
      [[fallthrough]];  // the link-loss hold is position-controlled
    case FlightState::kTakingOff:
    case FlightState::kHovering:
    case FlightState::kLanding:
      positionControlled(dt, pose, &out);
      break;
  }
  return out;
}

void FlightManager::levelDescent(const StateEstimate& pose, FlightOutput* out) const {
  out->mode = ControlMode::kLevelDescent;
  double thrust = failsafe_thrust_n_;
  if (pose.inertial_vertical_velocity_m_s && std::isfinite(*pose.inertial_vertical_velocity_m_s))
    thrust = verticalSpeedThrust_n(-config_.failsafe_descent_speed_m_s,
                                   *pose.inertial_vertical_velocity_m_s);
  out->command = level(thrust);
}

void FlightManager::positionControlled(double dt, const StateEstimate& pose, FlightOutput* out) {
  slewSetpoint(dt);
  out->mode = pose_good_ ? ControlMode::kPositionControl : ControlMode::kCoast;
  out->command = positionControl(pose);
  if (!pose_good_) return;
  const Eigen::Vector3d p = pose.T_world_body.translation();
  if (state_ == FlightState::kTakingOff &&
      std::abs(setpoint_.position_world_m.z() - target_.position_world_m.z()) < 1e-9 &&
      std::abs(p.z() - target_.position_world_m.z()) < config_.takeoff_tolerance_m) {
    transition(FlightState::kHovering, "take-off height reached");
  } else if (state_ == FlightState::kLanding) {
    checkTouchdown(p, out);
  }
}

void FlightManager::checkTouchdown(const Eigen::Vector3d& p, FlightOutput* out) {
  const bool low = p.z() < ground_z_m_ + config_.touchdown_height_margin_m &&
                   setpoint_.position_world_m.z() < ground_z_m_ + config_.touchdown_height_margin_m;
  const bool still = velocity_est_world_m_s_ &&
                     std::abs(velocity_est_world_m_s_->z()) < config_.touchdown_speed_m_s;
  if (!(low && still)) {
    touchdown_since_s_ = -1;
    return;
  }
  if (touchdown_since_s_ < 0) touchdown_since_s_ = time_s_;
  if (time_s_ - touchdown_since_s_ >= config_.touchdown_time_s) {
    transition(FlightState::kLanded, "touchdown: motors off");
    out->mode = ControlMode::kMotorsOff;
    out->command = VehicleCommand{};
  }
}

}  // namespace pingpose
