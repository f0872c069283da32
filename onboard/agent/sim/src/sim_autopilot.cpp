#include "pingpose/agent/sim_autopilot.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "pingpose/agent/autopilot_modes.hpp"
#include "pingpose/agent/mavlink_convert.hpp"
#include "pingpose/common/ned.hpp"
#include "pingpose/common/transforms.hpp"
#include "pingpose/mavlink/enums.hpp"

namespace pingpose::agent {
namespace {

using namespace mavlink;                     // the MAV_* constants, named as in common.xml
constexpr double kStreamGap_s = 0.5;         // a longer gap restarts the stream's age
constexpr double kOffboardNeeds_s = 1.0;     // PX4: more than this of set-points
constexpr double kOffboardLoss_s = 1.0;      // PX4 COM_OF_LOSS_T
constexpr double kGuidedTimeout_s = 3.0;     // ArduCopter GUID_TIMEOUT
constexpr double kVisionFresh_s = 0.5;       // PX4: a position estimate from vision
constexpr double kDisarmAfterLanding_s = 2;  // PX4 COM_DISARM_LAND
constexpr double kYawGain_1_s = 2.0;         // attitude target yaw -> yaw rate

}  // namespace

Result<std::unique_ptr<SimAutopilot>> SimAutopilot::open(SimWorld* world,
                                                         const SimAutopilotOptions& o,
                                                         std::uint16_t agent_port) {
  using R = Result<std::unique_ptr<SimAutopilot>>;
  MavlinkUrl url;
  url.kind = MavlinkUrl::Kind::kUdp;
  url.address = {"127.0.0.1", agent_port};
  auto t = openMavlinkTransport(url);
  if (!t) return R::failure("simulated autopilot: " + t.error());
  return R(std::make_unique<SimAutopilot>(world, o, std::move(t).value()));
}

SimAutopilot::SimAutopilot(SimWorld* world, const SimAutopilotOptions& o,
                           std::unique_ptr<MavlinkTransport> transport)
    : world_(world),
      options_(o),
      transport_(std::move(transport)),
      encoder_(static_cast<std::uint8_t>(o.system_id), static_cast<std::uint8_t>(o.component_id)),
      weight_n_(world->vehicle().params().mass_kg * world->vehicle().params().gravity_m_s2),
      custom_mode_(o.kind == AutopilotKind::kArduPilot ? copter::kStabilize
                                                       : px4::customMode(px4::kMainPosctl)) {
  if (!o.signing_key.empty()) {
    const auto key = mavlink::parseSigningKeyHex(o.signing_key);
    encoder_.setSigning(key, 0);
    parser_.setSigning(key, true);
  }
}

std::string SimAutopilot::modeName() const {
  return agent::modeName(options_.kind, custom_mode_);
}

template <class Msg>
void SimAutopilot::write(const Msg& m) {
  if (muted_) return;
  out_.clear();
  encoder_.encode(m, unixTimeUs(), &out_);
  transport_->send(out_);
}

Eigen::Matrix3d SimAutopilot::R_ned_world() const {
  return worldFromNedWithNorthAt(options_.heading_offset_rad).transpose();
}

void SimAutopilot::statusText(std::uint8_t severity, const std::string& text) {
  write(makeStatustext(severity, text));
}

void SimAutopilot::ack(const mavlink::Packet& p, std::uint16_t command, std::uint8_t result) {
  mavlink::CommandAck a;
  a.command = command;
  a.result = result;
  a.target_system = p.system_id;
  a.target_component = p.component_id;
  write(a);
}

bool SimAutopilot::inOffboardLike() const {
  if (options_.kind == AutopilotKind::kArduPilot)
    return custom_mode_ == copter::kGuidedNoGps || custom_mode_ == copter::kGuided;
  return px4::mainMode(custom_mode_) == px4::kMainOffboard;
}

bool SimAutopilot::positionMode() const {
  return target_ == Target::kPosition;
}

void SimAutopilot::setMode(std::uint32_t mode) {
  if (mode == custom_mode_) return;
  custom_mode_ = mode;
  statusText(MAV_SEVERITY_INFO, "mode " + modeName());
}

void SimAutopilot::pilotSelectsMode(std::uint32_t custom_mode) {
  setMode(custom_mode);
}

bool SimAutopilot::acceptMode(std::uint32_t mode, double t, std::string* why) const {
  if (options_.kind == AutopilotKind::kPx4 && px4::mainMode(mode) == px4::kMainOffboard) {
    const bool streaming = last_setpoint_s_ >= 0 && t - last_setpoint_s_ < kStreamGap_s &&
                           t - stream_start_s_ > kOffboardNeeds_s;
    if (!streaming) {
      *why = "Switching to Offboard rejected: no offboard signal";
      return false;
    }
    if (target_ == Target::kPosition &&
        !(last_vision_s_ >= 0 && t - last_vision_s_ < kVisionFresh_s)) {
      *why = "Switching to Offboard rejected: no local position estimate";
      return false;
    }
  }
  return true;
}

void SimAutopilot::noteSetpoint(double t) {
  if (last_setpoint_s_ < 0 || t - last_setpoint_s_ > kStreamGap_s) stream_start_s_ = t;
  last_setpoint_s_ = t;
  ++setpoints_in_;
}

void SimAutopilot::onCommand(const mavlink::Packet& p, const mavlink::CommandLong& c, double t) {
  const bool on_ground = world_->vehicle().state().on_ground;
  switch (c.command) {
    case MAV_CMD_COMPONENT_ARM_DISARM:
      if (c.param1 > 0.5f) {
        if (!options_.refuse_arm_reason.empty()) {
          statusText(MAV_SEVERITY_CRITICAL, options_.refuse_arm_reason);
          ack(p, c.command, MAV_RESULT_DENIED);
          return;
        }
        if (!armed_) statusText(MAV_SEVERITY_INFO, "Armed by external command");
        armed_ = true;
        landed_since_s_ = -1;
        ack(p, c.command, MAV_RESULT_ACCEPTED);
      } else {
        const bool forced = std::abs(c.param2 - 21196.0f) < 0.5f;
        if (!on_ground && !forced) {
          statusText(MAV_SEVERITY_CRITICAL, "Disarming denied: not landed");
          ack(p, c.command, MAV_RESULT_DENIED);
          return;
        }
        if (armed_)
          statusText(MAV_SEVERITY_INFO,
                     forced ? "Disarmed by force" : "Disarmed by external command");
        armed_ = false;
        ack(p, c.command, MAV_RESULT_ACCEPTED);
      }
      return;
    case MAV_CMD_DO_SET_MODE: {
      const std::uint32_t mode = customModeFromParams(options_.kind, c.param2, c.param3);
      std::string why;
      if (!acceptMode(mode, t, &why)) {
        statusText(MAV_SEVERITY_CRITICAL, why);
        ack(p, c.command, MAV_RESULT_TEMPORARILY_REJECTED);
        return;
      }
      setMode(mode);
      ack(p, c.command, MAV_RESULT_ACCEPTED);
      return;
    }
    case MAV_CMD_NAV_LAND:
      setMode(options_.kind == AutopilotKind::kArduPilot
                  ? copter::kLand
                  : px4::customMode(px4::kMainAuto, px4::kSubAutoLand));
      ack(p, c.command, MAV_RESULT_ACCEPTED);
      return;
    case MAV_CMD_SET_MESSAGE_INTERVAL:
      ack(p, c.command, MAV_RESULT_ACCEPTED);  // it streams at fixed rates anyway
      return;
    default:
      ack(p, c.command, MAV_RESULT_UNSUPPORTED);
      return;
  }
}

void SimAutopilot::onPacket(const mavlink::Packet& p, double t) {
  if (auto c = mavlink::decode<mavlink::CommandLong>(p)) {
    if (lose_commands_ > 0) {
      --lose_commands_;
      return;
    }
    if (c->target_system == options_.system_id) onCommand(p, *c, t);
  } else if (auto a = mavlink::decode<mavlink::SetAttitudeTarget>(p)) {
    if (a->target_system != options_.system_id) return;
    noteSetpoint(t);
    target_ = Target::kAttitude;
    q_target_ned_ = quatFromMavlink(a->q);
    yaw_rate_target_ned_ = (a->type_mask & 0x04) ? 0.0 : a->body_yaw_rate;
    thrust_target_ = std::clamp<double>(a->thrust, 0.0, 1.0);
  } else if (auto s = mavlink::decode<mavlink::SetPositionTargetLocalNed>(p)) {
    if (s->target_system != options_.system_id) return;
    noteSetpoint(t);
    target_ = Target::kPosition;
    const Eigen::Vector3d p_ned(s->x, s->y, s->z);
    position_target_.position_world_m = R_ned_world().transpose() * p_ned;
    position_target_.yaw_rad = wrapAngle(nedYawToWorld(s->yaw) + options_.heading_offset_rad);
  } else if (auto o = mavlink::decode<mavlink::Odometry>(p)) {
    ++vision_in_;
    const Eigen::Matrix3d Rnw = R_ned_world();
    vision_T_world_body_.translation() = Rnw.transpose() * Eigen::Vector3d(o->x, o->y, o->z);
    vision_T_world_body_.linear() =
        Rnw.transpose() * quatFromMavlink(o->q).toRotationMatrix() * flipYZ();
    last_vision_s_ = t;
  } else if (auto ts = mavlink::decode<mavlink::Timesync>(p)) {
    if (ts->tc1 == 0) {
      mavlink::Timesync r;
      r.tc1 = static_cast<std::int64_t>(std::llround(t * 1e9));
      r.ts1 = ts->ts1;
      r.target_system = p.system_id;
      r.target_component = p.component_id;
      write(r);
    }
  }
}

void SimAutopilot::pump() {
  const double t = world_->time_s();
  const std::uint64_t now = unixTimeUs();
  transport_->poll([&](std::span<const std::uint8_t> bytes) {
    parser_.feed(bytes, now, [&](const mavlink::Packet& p) { onPacket(p, t); });
    if (transport_->datagrams()) parser_.discardPending();
  });
  fly(t);
  sendTelemetry(t);
}

void SimAutopilot::fly(double t) {
  const auto& s = world_->vehicle().state();
  // Offboard / guided loss rules.
  if (options_.kind == AutopilotKind::kPx4 && px4::mainMode(custom_mode_) == px4::kMainOffboard &&
      (last_setpoint_s_ < 0 || t - last_setpoint_s_ > kOffboardLoss_s)) {
    statusText(MAV_SEVERITY_WARNING, "Failsafe: offboard signal lost, landing");
    setMode(px4::customMode(px4::kMainAuto, px4::kSubAutoLand));
  }
  if (armed_ && s.on_ground && !inOffboardLike()) {
    if (landed_since_s_ < 0) landed_since_s_ = t;
    if (t - landed_since_s_ > kDisarmAfterLanding_s && options_.kind == AutopilotKind::kPx4) {
      armed_ = false;
      statusText(MAV_SEVERITY_INFO, "Disarmed by landing");
    }
  } else {
    landed_since_s_ = -1;
  }

  VehicleCommand cmd;
  const double dt = last_control_s_ < 0 ? world_->framePeriod_s() : t - last_control_s_;
  last_control_s_ = t;
  if (!armed_) {
    world_->setCommand(cmd);
    position_.reset();
    return;
  }
  cmd.motors_on = true;
  const bool guided_timeout = options_.kind == AutopilotKind::kArduPilot &&
                              (last_setpoint_s_ < 0 || t - last_setpoint_s_ > kGuidedTimeout_s);
  const double yaw_w = rollPitchYaw(s.q_world_body.toRotationMatrix()).z();
  if (inOffboardLike() && target_ == Target::kAttitude && !guided_timeout) {
    // The target attitude in W: its yaw-aligned roll and pitch are the low-level board's
    // command; its yaw is tracked by a rate (the board takes a yaw rate).
    const Eigen::Matrix3d R_target_w =
        Eigen::AngleAxisd(options_.heading_offset_rad, Eigen::Vector3d::UnitZ())
            .toRotationMatrix() *
        nedFrdToWorldBody(q_target_ned_.toRotationMatrix());
    const Eigen::Vector3d rpy = rollPitchYaw(R_target_w);
    cmd.roll_rad = rpy.x();
    cmd.pitch_rad = rpy.y();
    cmd.yaw_rate_rad_s =
        nedYawToWorld(yaw_rate_target_ned_) + kYawGain_1_s * wrapAngle(rpy.z() - yaw_w);
    cmd.thrust_n = thrust_target_ / options_.hover_thrust * weight_n_;
  } else if (inOffboardLike() && target_ == Target::kPosition && last_vision_s_ >= 0 &&
             t - last_vision_s_ < kVisionFresh_s) {
    // Its estimator: position and yaw from vision, velocity from its IMU (the truth here).
    Eigen::Isometry3d est = vision_T_world_body_;
    est.linear() = s.q_world_body.toRotationMatrix();
    const double yaw_err = wrapAngle(rollPitchYaw(vision_T_world_body_.rotation()).z() - yaw_w);
    est.linear() =
        Eigen::AngleAxisd(yaw_err, Eigen::Vector3d::UnitZ()).toRotationMatrix() * est.linear();
    cmd = position_.update(est, position_target_, std::max(dt, 1e-3),
                           std::optional<Eigen::Vector3d>(s.velocity_world_m_s));
  } else {
    // Level, descending at 0.5 m/s on its own sensors (AUTO.LAND, LAND, and the guided
    // timeout's zero climb), or holding the height (other modes: the pilot flies; here level).
    const bool landing = !inOffboardLike() || guided_timeout
                             ? (options_.kind == AutopilotKind::kArduPilot
                                    ? custom_mode_ == copter::kLand
                                    : px4::mainMode(custom_mode_) == px4::kMainAuto)
                             : false;
    const double vz_target = landing ? -0.5 : 0.0;
    const double tilt = std::max(0.3, std::cos(s.tilt_rad()));
    cmd.thrust_n = (weight_n_ + world_->vehicle().params().mass_kg * 3.0 *
                                    (vz_target - s.velocity_world_m_s.z())) /
                   tilt;
    cmd.thrust_n = std::max(0.0, cmd.thrust_n);
    if (s.on_ground && landing) cmd.thrust_n = 0.0;
  }
  world_->setCommand(cmd);
}

void SimAutopilot::sendTelemetry(double t) {
  const auto& s = world_->vehicle().state();
  const Eigen::Matrix3d Rnw = R_ned_world();
  const Eigen::Matrix3d R_ned_frd = Rnw * s.q_world_body.toRotationMatrix() * flipYZ();
  const std::uint32_t boot_ms = static_cast<std::uint32_t>(t * 1000.0);
  if (t - last_heartbeat_s_ >= 1.0) {
    last_heartbeat_s_ = t;
    mavlink::Heartbeat hb;
    hb.type = MAV_TYPE_QUADROTOR;
    hb.autopilot = options_.kind == AutopilotKind::kArduPilot ? MAV_AUTOPILOT_ARDUPILOTMEGA
                                                              : MAV_AUTOPILOT_PX4;
    hb.base_mode = MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (armed_ ? MAV_MODE_FLAG_SAFETY_ARMED : 0);
    hb.custom_mode = custom_mode_;
    hb.system_status = armed_ ? MAV_STATE_ACTIVE : MAV_STATE_STANDBY;
    write(hb);
  }
  mavlink::AttitudeQuaternion aq;
  aq.time_boot_ms = boot_ms;
  const Eigen::Quaterniond q(R_ned_frd);
  aq.q1 = static_cast<float>(q.w());
  aq.q2 = static_cast<float>(q.x());
  aq.q3 = static_cast<float>(q.y());
  aq.q4 = static_cast<float>(q.z());
  const Eigen::Vector3d rate_frd = flipYZ() * s.rate_body_rad_s;
  aq.rollspeed = static_cast<float>(rate_frd.x());
  aq.pitchspeed = static_cast<float>(rate_frd.y());
  aq.yawspeed = static_cast<float>(rate_frd.z());
  write(aq);
  mavlink::HighresImu imu;
  imu.time_usec = static_cast<std::uint64_t>(std::llround(t * 1e6));
  // The accelerometer's specific force, body FRD: the SimWorld's world acceleration (with its
  // noise and bias) minus gravity, turned into the body.
  const Eigen::Vector3d a_w = world_->imuAcceleration_world_m_s2();
  const Eigen::Vector3d f_w = a_w + Eigen::Vector3d(0, 0, world_->vehicle().params().gravity_m_s2);
  const Eigen::Vector3d f_frd = flipYZ() * (s.q_world_body.conjugate() * f_w);
  imu.xacc = static_cast<float>(f_frd.x());
  imu.yacc = static_cast<float>(f_frd.y());
  imu.zacc = static_cast<float>(f_frd.z());
  imu.xgyro = aq.rollspeed;
  imu.ygyro = aq.pitchspeed;
  imu.zgyro = aq.yawspeed;
  imu.fields_updated = 0x3F;
  write(imu);
  if (positionMode() || t - last_slow_s_ >= 0.1) {
    mavlink::LocalPositionNed lp;
    lp.time_boot_ms = boot_ms;
    const Eigen::Vector3d p = Rnw * s.position_world_m, v = Rnw * s.velocity_world_m_s;
    lp.x = static_cast<float>(p.x());
    lp.y = static_cast<float>(p.y());
    lp.z = static_cast<float>(p.z());
    lp.vx = static_cast<float>(v.x());
    lp.vy = static_cast<float>(v.y());
    lp.vz = static_cast<float>(v.z());
    write(lp);
  }
  if (t - last_ext_s_ >= 0.2) {
    last_ext_s_ = t;
    mavlink::ExtendedSysState e;
    e.landed_state = !armed_ || s.on_ground ? MAV_LANDED_STATE_ON_GROUND : MAV_LANDED_STATE_IN_AIR;
    write(e);
  }
  if (t - last_slow_s_ >= 1.0) {
    last_slow_s_ = t;
    mavlink::SysStatus st;
    battery_v_ = std::max(10.5, battery_v_ - (armed_ ? 0.002 : 0.0));
    st.voltage_battery = static_cast<std::uint16_t>(battery_v_ * 1000.0);
    st.current_battery = -1;
    st.battery_remaining =
        static_cast<std::int8_t>(std::clamp((battery_v_ - 10.5) / 2.1 * 100.0, 0.0, 100.0));
    write(st);
  }
}

}  // namespace pingpose::agent
