#include "pingpose/agent/mavlink_vehicle.hpp"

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

constexpr double kGravity = 9.80665;
using namespace mavlink;                       // the MAV_* constants, named as in common.xml
constexpr float kForceDisarmMagic = 21196.0f;  // MAV_CMD_COMPONENT_ARM_DISARM param2
// SET_ATTITUDE_TARGET: fly the attitude, the thrust and the yaw rate.
constexpr std::uint8_t kAttitudeIgnoreRollPitchRate =
    ATTITUDE_TARGET_TYPEMASK_BODY_ROLL_RATE_IGNORE |
    ATTITUDE_TARGET_TYPEMASK_BODY_PITCH_RATE_IGNORE;
// SET_POSITION_TARGET_LOCAL_NED: position and yaw only.
constexpr std::uint16_t kPositionAndYawOnly =
    POSITION_TARGET_TYPEMASK_VX_IGNORE | POSITION_TARGET_TYPEMASK_VY_IGNORE |
    POSITION_TARGET_TYPEMASK_VZ_IGNORE | POSITION_TARGET_TYPEMASK_AX_IGNORE |
    POSITION_TARGET_TYPEMASK_AY_IGNORE | POSITION_TARGET_TYPEMASK_AZ_IGNORE |
    POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE;
// Message ids whose intervals the link asks for, and at what rate (Hz).
constexpr std::array<std::pair<std::uint32_t, double>, 5> kStreams = {{
    {mavlink::AttitudeQuaternion::kId, 50.0},  // ArduPilot answers UNSUPPORTED: ATTITUDE then
    {mavlink::HighresImu::kId, 50.0},
    {mavlink::ExtendedSysState::kId, 5.0},
    {mavlink::SysStatus::kId, 1.0},
    {mavlink::LocalPositionNed::kId, 30.0},
}};
// A set-point yaw this far from the measured one is pulled back (no wind-up on a blocked
// vehicle).
constexpr double kYawLeadMax_rad = 0.5;
// An IMU sample older than this is not reported (the pose-gap failsafe then plans open-loop).
constexpr std::uint64_t kImuStale_us = 100000;
constexpr std::uint64_t kWarningRecent_us = 3000000;
constexpr std::uint64_t kAckGrace_us = 300000;
constexpr std::uint64_t kDisarmRetry_us = 500000;
constexpr double kDisarmPatience_s = 6.0;

const char* resultName(std::uint8_t r) {
  switch (r) {
    case MAV_RESULT_ACCEPTED:
      return "ACCEPTED";
    case MAV_RESULT_TEMPORARILY_REJECTED:
      return "TEMPORARILY_REJECTED";
    case MAV_RESULT_DENIED:
      return "DENIED";
    case MAV_RESULT_UNSUPPORTED:
      return "UNSUPPORTED";
    case MAV_RESULT_FAILED:
      return "FAILED";
    case MAV_RESULT_IN_PROGRESS:
      return "IN_PROGRESS";
    case MAV_RESULT_CANCELLED:
      return "CANCELLED";
    default:
      return "result ?";
  }
}

double yawOfNed(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

}  // namespace

const char* toString(EngagePhase phase) {
  switch (phase) {
    case EngagePhase::kIdle:
      return "idle";
    case EngagePhase::kStreaming:
      return "streaming set-points";
    case EngagePhase::kModeRequested:
      return "control mode requested";
    case EngagePhase::kArmRequested:
      return "arming";
    case EngagePhase::kEngaged:
      return "engaged";
    case EngagePhase::kDisarming:
      return "disarming";
  }
  return "?";
}

MavlinkVehicle::MavlinkVehicle(const MavlinkOptions& options, double mass_kg,
                               std::unique_ptr<MavlinkTransport> transport,
                               std::function<std::uint64_t()> unix_time_us)
    : options_(options),
      weight_n_(mass_kg * kGravity),
      transport_(std::move(transport)),
      unix_time_us_(unix_time_us ? std::move(unix_time_us) : std::function(unixTimeUs)),
      encoder_(static_cast<std::uint8_t>(options.system_id),
               static_cast<std::uint8_t>(options.component_id)) {
  if (!options_.signing_key.empty()) {
    const auto key = mavlink::parseSigningKeyHex(options_.signing_key);
    // validate() has checked the key.
    encoder_.setSigning(key, static_cast<std::uint8_t>(options_.signing_link_id));
    parser_.setSigning(key, true);
  }
  out_.reserve(512);
}

Result<std::unique_ptr<MavlinkVehicle>> MavlinkVehicle::open(const MavlinkOptions& options,
                                                             double mass_kg) {
  using R = Result<std::unique_ptr<MavlinkVehicle>>;
  std::string error;
  const auto url = parseMavlinkUrl(options.url, &error);
  if (!url) return R::failure("vehicle.mavlink.url: " + error);
  auto transport = openMavlinkTransport(*url);
  if (!transport) return R::failure(transport.error());
  return R(std::make_unique<MavlinkVehicle>(options, mass_kg, std::move(transport).value()));
}

std::uint64_t MavlinkVehicle::unixNow() const {
  return unix_time_us_();
}

AutopilotKind MavlinkVehicle::kind() const {
  if (status_.kind != AutopilotKind::kAuto) return status_.kind;
  return options_.autopilot == AutopilotKind::kAuto ? AutopilotKind::kPx4 : options_.autopilot;
}

std::uint8_t MavlinkVehicle::targetSystem() const {
  if (options_.target_system) return static_cast<std::uint8_t>(options_.target_system);
  return status_.system_id;
}

std::uint32_t MavlinkVehicle::bootMs(std::uint64_t time_us) const {
  return static_cast<std::uint32_t>(time_us / 1000);
}

template <class Msg>
void MavlinkVehicle::write(const Msg& msg) {
  out_.clear();
  encoder_.encode(msg, unixNow(), &out_);
  transport_->send(out_);
  ++stats_.messages_out;
}

void MavlinkVehicle::event(int severity, std::string text) {
  events_.push_back({severity, std::move(text)});
}

void MavlinkVehicle::poll(std::uint64_t time_us) {
  now_us_ = time_us;
  const std::uint64_t unix_us = unixNow();
  transport_->poll([&](std::span<const std::uint8_t> bytes) {
    parser_.feed(bytes, unix_us, [&](const mavlink::Packet& p) { onPacket(p, time_us); });
    if (transport_->datagrams()) parser_.discardPending();
  });
  checkLink(time_us);
  refreshDerived();
}

void MavlinkVehicle::onPacket(const mavlink::Packet& p, std::uint64_t time_us) {
  ++stats_.messages_in;
  if (auto hb = mavlink::decode<mavlink::Heartbeat>(p)) {
    onHeartbeat(p, *hb, time_us);
    return;
  }
  // Everything else only from the autopilot the heartbeats come from.
  if (!status_.ever_connected || p.system_id != status_.system_id) return;
  if (auto ack = mavlink::decode<mavlink::CommandAck>(p)) {
    onCommandAck(*ack, time_us);
  } else if (auto aq = mavlink::decode<mavlink::AttitudeQuaternion>(p)) {
    q_ned_frd_ = quatFromMavlink({aq->q1, aq->q2, aq->q3, aq->q4});
    have_attitude_ = true;
    have_quaternion_ = true;
  } else if (auto att = mavlink::decode<mavlink::Attitude>(p)) {
    // ArduPilot streams ATTITUDE, PX4 ATTITUDE_QUATERNION; the quaternion wins when both come.
    if (!have_quaternion_) {
      q_ned_frd_ = Eigen::Quaterniond(fromRollPitchYaw(att->roll, att->pitch, att->yaw));
      have_attitude_ = q_ned_frd_.coeffs().allFinite();
    }
  } else if (auto imu = mavlink::decode<mavlink::HighresImu>(p)) {
    noteSpecificForce(Eigen::Vector3d(imu->xacc, imu->yacc, imu->zacc), time_us);
    have_highres_imu_ = true;
  } else if (auto simu = mavlink::decode<mavlink::ScaledImu>(p)) {
    // milli-g; HIGHRES_IMU (m/s^2, more resolution) wins when both come.
    if (!have_highres_imu_)
      noteSpecificForce(Eigen::Vector3d(simu->xacc, simu->yacc, simu->zacc) * (kGravity * 1e-3),
                        time_us);
  } else if (auto lp = mavlink::decode<mavlink::LocalPositionNed>(p)) {
    const Eigen::Vector3d pos(lp->x, lp->y, lp->z);
    if (pos.allFinite()) {
      position_ned_m_ = pos;
      have_position_ = true;
    }
  } else if (auto st = mavlink::decode<mavlink::Statustext>(p)) {
    const std::string text = statusText(*st);
    if (st->severity <= MAV_SEVERITY_WARNING) {
      last_warning_ = text;
      last_warning_us_ = time_us;
    }
    event(st->severity, "autopilot: " + text);
  } else if (auto sys = mavlink::decode<mavlink::SysStatus>(p)) {
    status_.battery_v = sys->voltage_battery == 0xFFFF
                            ? std::numeric_limits<double>::quiet_NaN()
                            : static_cast<double>(sys->voltage_battery) * 1e-3;
    status_.battery_remaining_pct = sys->battery_remaining;
  } else if (auto ext = mavlink::decode<mavlink::ExtendedSysState>(p)) {
    status_.landed_state = ext->landed_state;
  } else if (auto ts = mavlink::decode<mavlink::Timesync>(p)) {
    const std::int64_t now_ns = static_cast<std::int64_t>(time_us) * 1000;
    if (ts->tc1 == 0) {
      // A request: answer with our clock.
      mavlink::Timesync reply;
      reply.tc1 = now_ns;
      reply.ts1 = ts->ts1;
      reply.target_system = p.system_id;
      reply.target_component = p.component_id;
      write(reply);
    } else if (ts->ts1 > 0 && ts->ts1 <= now_ns) {
      const double rtt_us = static_cast<double>(now_ns - ts->ts1) * 1e-3;
      const double offset_us =
          static_cast<double>(ts->tc1) * 1e-3 - static_cast<double>(ts->ts1 + now_ns) * 0.5e-3;
      // The first answer sets the offset; later ones move it slowly, and only those with a
      // round trip near the best seen (a delayed answer carries half its delay as error).
      if (!status_.have_timesync) {
        status_.clock_offset_us = offset_us;
        status_.timesync_rtt_us = rtt_us;
        status_.have_timesync = true;
      } else if (rtt_us < 2.0 * status_.timesync_rtt_us + 1000.0) {
        status_.clock_offset_us += 0.2 * (offset_us - status_.clock_offset_us);
        status_.timesync_rtt_us += 0.2 * (rtt_us - status_.timesync_rtt_us);
      }
    }
  }
}

void MavlinkVehicle::noteSpecificForce(const Eigen::Vector3d& f_frd, std::uint64_t time_us) {
  if (!f_frd.allFinite()) return;
  specific_force_frd_ = f_frd;
  imu_time_us_ = time_us;
  have_imu_ = true;
}

void MavlinkVehicle::onHeartbeat(const mavlink::Packet& p, const mavlink::Heartbeat& hb,
                                 std::uint64_t time_us) {
  // Only an autopilot's heartbeat: not ground stations, other companions or ourselves.
  if (hb.autopilot == MAV_AUTOPILOT_INVALID || hb.type == MAV_TYPE_GCS ||
      hb.type == MAV_TYPE_ONBOARD_CONTROLLER)
    return;
  if (options_.target_system && p.system_id != options_.target_system) return;
  if (status_.ever_connected && p.system_id != status_.system_id) return;
  if (options_.target_component && p.component_id != options_.target_component) return;

  transport_->acceptSenderAsPeer();  // a valid autopilot heartbeat: reply there
  AutopilotKind seen = AutopilotKind::kAuto;
  if (hb.autopilot == MAV_AUTOPILOT_PX4) seen = AutopilotKind::kPx4;
  if (hb.autopilot == MAV_AUTOPILOT_ARDUPILOTMEGA) seen = AutopilotKind::kArduPilot;
  if (!status_.ever_connected) {
    status_.system_id = p.system_id;
    status_.component_id = p.component_id;
    std::string what = seen == AutopilotKind::kPx4 ? "PX4"
                       : seen == AutopilotKind::kArduPilot
                           ? "ArduPilot"
                           : "autopilot type " + std::to_string(hb.autopilot);
    event(6, "autopilot found: " + what + ", system " + std::to_string(p.system_id) + " on " +
                 transport_->describe());
    if (hb.autopilot == MAV_AUTOPILOT_GENERIC || seen == AutopilotKind::kAuto)
      event(MAV_SEVERITY_WARNING, "autopilot type " + std::to_string(hb.autopilot) +
                                      " is neither PX4 nor ArduPilot: its modes are not known");
  }
  status_.kind = seen;
  if (!status_.connected && status_.ever_connected)
    event(5, "autopilot link back (heartbeat from system " + std::to_string(p.system_id) + ")");
  status_.connected = true;
  status_.ever_connected = true;
  lost_reported_ = false;
  status_.last_heartbeat_us = time_us;
  status_.system_status = hb.system_status;

  // A heartbeat sent before an ACCEPTED ack may arrive just after it on a reordering
  // network: within the grace the ack's state stands.
  if (time_us < acked_us_ + kAckGrace_us &&
      (status_.phase == EngagePhase::kArmRequested || status_.phase == EngagePhase::kEngaged) &&
      (!inControlMode(kind(), options_.control, hb.custom_mode) ||
       !(hb.base_mode & MAV_MODE_FLAG_SAFETY_ARMED)))
    return;
  const bool was_armed = status_.armed;
  const std::uint32_t old_mode = status_.custom_mode;
  status_.armed = (hb.base_mode & MAV_MODE_FLAG_SAFETY_ARMED) != 0;
  status_.custom_mode = (hb.base_mode & MAV_MODE_FLAG_CUSTOM_MODE_ENABLED) ? hb.custom_mode : 0;
  status_.mode = modeName(kind(), status_.custom_mode);
  if (old_mode != status_.custom_mode || !sent_first_periodic_)
    event(6, "autopilot mode " + status_.mode);
  if (was_armed != status_.armed)
    event(5, status_.armed ? "autopilot armed" : "autopilot disarmed");

  const bool in_mode = inControlMode(kind(), options_.control, status_.custom_mode);
  switch (status_.phase) {
    case EngagePhase::kModeRequested:
      if (in_mode) {
        if (status_.armed) {
          enterPhase(EngagePhase::kEngaged, time_us);
        } else {
          requestArm(time_us);
        }
      }
      break;
    case EngagePhase::kArmRequested:
      if (!in_mode) {
        disengage("the autopilot left " + modeName(kind(), controlMode(kind(), options_.control)) +
                  " for " + status_.mode + " while arming; not switching back");
      } else if (status_.armed) {
        enterPhase(EngagePhase::kEngaged, time_us);
      }
      break;
    case EngagePhase::kEngaged:
      if (!in_mode && !land_handed_over_) {
        disengage("pilot took over: the autopilot left " +
                  modeName(kind(), controlMode(kind(), options_.control)) + " for " + status_.mode +
                  "; the agent stopped commanding and does not switch back");
      } else if (!status_.armed) {
        disengage("the autopilot disarmed the vehicle" + recentAutopilotReason(time_us));
      }
      break;
    case EngagePhase::kDisarming:
      if (!status_.armed) enterPhase(EngagePhase::kIdle, time_us);
      break;
    default:
      break;
  }
}

void MavlinkVehicle::onCommandAck(const mavlink::CommandAck& ack, std::uint64_t time_us) {
  if (commands_.empty() || !commands_.front().in_flight ||
      commands_.front().msg.command != ack.command)
    return;
  PendingCommand& c = commands_.front();
  if (ack.result == MAV_RESULT_IN_PROGRESS) {
    c.sent_us = time_us;  // still working: wait another timeout, no resend
    return;
  }
  PendingCommand done = std::move(c);
  commands_.pop_front();
  if (ack.result == MAV_RESULT_ACCEPTED) {
    if (done.done) done.done(true, {});
    return;
  }
  ++stats_.commands_failed;
  const std::string why = std::string(resultName(ack.result)) + recentAutopilotReason(time_us);
  event(MAV_SEVERITY_WARNING, "autopilot refused " + done.what + ": " + why);
  if (done.done) done.done(false, why);
}

std::string MavlinkVehicle::recentAutopilotReason(std::uint64_t time_us) const {
  if (last_warning_.empty() || time_us > last_warning_us_ + kWarningRecent_us) return {};
  return " (autopilot: " + last_warning_ + ")";
}

void MavlinkVehicle::checkLink(std::uint64_t time_us) {
  if (!status_.ever_connected) return;
  const double silent_s =
      static_cast<double>(time_us - std::min(time_us, status_.last_heartbeat_us)) * 1e-6;
  if (silent_s <= options_.heartbeat_timeout_s || lost_reported_) return;
  status_.connected = false;
  lost_reported_ = true;
  event(3, "autopilot link lost: no heartbeat for " +
               std::to_string(options_.heartbeat_timeout_s).substr(0, 4) + " s");
  switch (status_.phase) {
    case EngagePhase::kEngaged:
      notices_.push_back({VehicleNotice::Kind::kLand,
                          "autopilot link lost in flight: landing (set-points keep streaming; "
                          "the autopilot's offboard-loss failsafe acts if they stop reaching it)"});
      break;
    case EngagePhase::kStreaming:
    case EngagePhase::kModeRequested:
    case EngagePhase::kArmRequested:
      disengage("autopilot link lost before the vehicle was armed");
      break;
    default:
      break;
  }
}

void MavlinkVehicle::queueCommand(std::uint16_t command, std::array<float, 7> params,
                                  std::string what,
                                  std::function<void(bool, const std::string&)> done, bool urgent) {
  PendingCommand c;
  c.msg.command = command;
  c.msg.target_system = targetSystem();
  c.msg.target_component = static_cast<std::uint8_t>(options_.target_component);
  c.msg.param1 = params[0];
  c.msg.param2 = params[1];
  c.msg.param3 = params[2];
  c.msg.param4 = params[3];
  c.msg.param5 = params[4];
  c.msg.param6 = params[5];
  c.msg.param7 = params[6];
  c.what = std::move(what);
  c.done = std::move(done);
  if (urgent) {
    // Before anything not yet sent; one already in flight keeps its place (its ack is due).
    auto at = commands_.begin();
    if (at != commands_.end() && at->in_flight) ++at;
    commands_.insert(at, std::move(c));
  } else {
    commands_.push_back(std::move(c));
  }
  serviceCommands(now_us_);
}

void MavlinkVehicle::serviceCommands(std::uint64_t time_us) {
  while (!commands_.empty()) {
    PendingCommand& c = commands_.front();
    if (c.in_flight) {
      const double waited_s = static_cast<double>(time_us - std::min(time_us, c.sent_us)) * 1e-6;
      if (waited_s < options_.command_timeout_s) return;
      if (c.attempts > options_.command_retries) {
        PendingCommand failed = std::move(c);
        commands_.pop_front();
        ++stats_.commands_failed;
        const std::string why =
            "no COMMAND_ACK after " + std::to_string(failed.attempts) + " tries";
        event(MAV_SEVERITY_WARNING, "autopilot did not answer " + failed.what + ": " + why);
        if (failed.done) failed.done(false, why);
        continue;
      }
      ++stats_.command_retries;
    }
    // The confirmation field counts retransmissions (MAVLink command protocol).
    c.msg.confirmation = static_cast<std::uint8_t>(std::min(c.attempts, 255));
    c.msg.target_system = targetSystem();
    write(c.msg);
    ++stats_.commands_sent;
    ++c.attempts;
    c.sent_us = time_us;
    c.in_flight = true;
    return;
  }
}

void MavlinkVehicle::requestArm(std::uint64_t time_us) {
  enterPhase(EngagePhase::kArmRequested, time_us);
  queueCommand(MAV_CMD_COMPONENT_ARM_DISARM, {1, 0, 0, 0, 0, 0, 0}, "arm",
               [this](bool ok, const std::string& why) {
                 if (status_.phase != EngagePhase::kArmRequested) return;
                 if (!ok) {
                   disengage("the autopilot refused to arm: " + why);
                   return;
                 }
                 status_.armed = true;  // as the next heartbeat will say
                 acked_us_ = now_us_;
                 enterPhase(EngagePhase::kEngaged, now_us_);
               });
}

void MavlinkVehicle::noteModeAccepted(std::uint32_t mode) {
  status_.custom_mode = mode;
  status_.mode = modeName(kind(), mode);
  acked_us_ = now_us_;
  if (status_.armed)
    enterPhase(EngagePhase::kEngaged, now_us_);
  else
    requestArm(now_us_);
}

void MavlinkVehicle::enterPhase(EngagePhase phase, std::uint64_t time_us) {
  if (phase == status_.phase) return;
  status_.phase = phase;
  phase_since_us_ = time_us;
  if (phase == EngagePhase::kEngaged)
    event(5, "autopilot engaged: armed in " + status_.mode + ", the agent flies");
  if (phase == EngagePhase::kIdle) land_handed_over_ = false;
}

void MavlinkVehicle::disengage(const std::string& reason) {
  // Commands still queued belong to the hand-over that failed.
  while (!commands_.empty() && !commands_.back().in_flight) commands_.pop_back();
  enterPhase(EngagePhase::kIdle, now_us_);
  event(MAV_SEVERITY_WARNING, reason);
  notices_.push_back({VehicleNotice::Kind::kDisengaged, reason});
}

void MavlinkVehicle::observe(const VehicleTickInput& input, std::uint64_t time_us) {
  now_us_ = time_us;
  have_tick_ = input.estimate && input.flight;
  if (!have_tick_) return;
  estimate_ = *input.estimate;
  flight_ = *input.flight;
  if (estimate_.valid && have_attitude_) {
    const double yaw_w = rollPitchYaw(estimate_.T_world_body.rotation()).z();
    yaw_offset_rad_ = wrapAngle(yaw_w - nedYawToWorld(yawOfNed(q_ned_frd_)));
  }
  tick_time_us_ = input.tick_time_us;
  vision_pending_ = input.new_pose;
}

void MavlinkVehicle::send(const VehicleCommand& command, std::uint64_t time_us) {
  now_us_ = time_us;
  sendPeriodic(time_us);
  serviceCommands(time_us);
  if (!status_.ever_connected) {
    refreshDerived();
    return;
  }
  advancePhase(command, time_us);
  if (options_.control == MavlinkControl::kPosition && vision_pending_) sendVision();
  vision_pending_ = false;
  switch (status_.phase) {
    case EngagePhase::kStreaming:
    case EngagePhase::kModeRequested:
    case EngagePhase::kArmRequested:
    case EngagePhase::kEngaged:
      streamSetpoint(command, time_us);
      break;
    case EngagePhase::kDisarming:
      // Zero thrust until the disarm is through (a forced one too: the motors must not keep
      // the last thrust while it is on its way).
      streamSetpoint(VehicleCommand{}, time_us);
      break;
    default:
      break;
  }
  refreshDerived();
}

void MavlinkVehicle::sendPeriodic(std::uint64_t time_us) {
  if (!sent_first_periodic_ || time_us >= last_heartbeat_out_us_ + 1000000) {
    mavlink::Heartbeat hb;
    hb.type = MAV_TYPE_ONBOARD_CONTROLLER;
    hb.autopilot = MAV_AUTOPILOT_INVALID;
    hb.system_status = MAV_STATE_ACTIVE;
    write(hb);
    last_heartbeat_out_us_ = time_us;
  }
  if (status_.connected && (!sent_first_periodic_ || time_us >= last_timesync_out_us_ + 1000000)) {
    mavlink::Timesync ts;
    ts.tc1 = 0;
    ts.ts1 = static_cast<std::int64_t>(time_us) * 1000;
    ts.target_system = targetSystem();
    ts.target_component = static_cast<std::uint8_t>(options_.target_component);
    write(ts);
    last_timesync_out_us_ = time_us;
    if (!sent_first_periodic_) {
      // The streams the link reads, at the rates it needs (autopilots stream some by default).
      for (const auto& [id, rate] : kStreams)
        queueCommand(MAV_CMD_SET_MESSAGE_INTERVAL,
                     {static_cast<float>(id), static_cast<float>(1e6 / rate), 0, 0, 0, 0, 0},
                     "set message interval " + std::to_string(id), {});
    }
    sent_first_periodic_ = true;
  }
}

void MavlinkVehicle::advancePhase(const VehicleCommand& command, std::uint64_t time_us) {
  const FlightState fs = have_tick_ ? flight_.state : FlightState::kIdle;
  const bool emergency = isLatched(fs);
  // A latched stop disarms at once, whatever the phase and whether or not the link thinks it
  // has the vehicle (the autopilot may have been armed by the link a moment ago).
  if (emergency && status_.phase != EngagePhase::kIdle &&
      status_.phase != EngagePhase::kDisarming) {
    enterPhase(EngagePhase::kDisarming, time_us);
    queueCommand(MAV_CMD_COMPONENT_ARM_DISARM, {0, kForceDisarmMagic, 0, 0, 0, 0, 0},
                 "forced disarm", {}, true);
    return;
  }
  const bool want = command.motors_on && !emergency;
  switch (status_.phase) {
    case EngagePhase::kIdle:
      if (want && status_.connected) {
        yaw_setpoint_ned_rad_ = have_attitude_ ? yawOfNed(q_ned_frd_) : 0.0;
        last_setpoint_us_ = time_us;
        enterPhase(EngagePhase::kStreaming, time_us);
      }
      break;
    case EngagePhase::kStreaming:
      if (!want) {
        enterPhase(EngagePhase::kIdle, time_us);
      } else if (static_cast<double>(time_us - phase_since_us_) * 1e-6 >=
                 options_.stream_before_mode_s) {
        const std::uint32_t mode = controlMode(kind(), options_.control);
        if (inControlMode(kind(), options_.control, status_.custom_mode)) {
          // Already in the mode (the pilot selected it): arm only.
          enterPhase(EngagePhase::kModeRequested, time_us);
          if (status_.armed) {
            enterPhase(EngagePhase::kEngaged, time_us);
          } else {
            requestArm(time_us);
          }
          break;
        }
        enterPhase(EngagePhase::kModeRequested, time_us);
        const SetModeParams p = setModeParams(kind(), mode);
        const std::string name = modeName(kind(), mode);
        queueCommand(MAV_CMD_DO_SET_MODE,
                     {MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, p.main, p.sub, 0, 0, 0, 0},
                     "set mode " + name, [this, name, mode](bool ok, const std::string& why) {
                       if (status_.phase != EngagePhase::kModeRequested) return;
                       if (!ok) {
                         disengage("the autopilot refused " + name + ": " + why);
                         return;
                       }
                       // ACCEPTED: the autopilot is in the mode now (its next heartbeat
                       // says so); arm without waiting up to a second for it.
                       noteModeAccepted(mode);
                     });
      }
      break;
    case EngagePhase::kModeRequested:
    case EngagePhase::kArmRequested:
      if (!want) {
        // Called off before the hand-over finished: undo an arm that may have happened.
        if (status_.armed || status_.phase == EngagePhase::kArmRequested) {
          enterPhase(EngagePhase::kDisarming, time_us);
          queueCommand(MAV_CMD_COMPONENT_ARM_DISARM, {0, 0, 0, 0, 0, 0, 0}, "disarm", {}, true);
        } else {
          enterPhase(EngagePhase::kIdle, time_us);
        }
      }
      break;
    case EngagePhase::kEngaged:
      if (!want) {
        enterPhase(EngagePhase::kDisarming, time_us);
        requestDisarm();
      } else if (options_.control == MavlinkControl::kPosition &&
                 flight_.mode == ControlMode::kLevelDescent && !land_handed_over_) {
        // Without a pose the autopilot lands better on its own sensors than an open-loop
        // descent can be expressed as a position set-point.
        land_handed_over_ = true;
        queueCommand(MAV_CMD_NAV_LAND, {0, 0, 0, NAN, NAN, NAN, NAN}, "land", {}, true);
        event(MAV_SEVERITY_WARNING, "pose lost: the autopilot lands on its own (MAV_CMD_NAV_LAND)");
      }
      break;
    case EngagePhase::kDisarming:
      if (!status_.armed && commands_.empty()) {
        enterPhase(EngagePhase::kIdle, time_us);
      } else if (disarm_retry_at_us_ && time_us >= disarm_retry_at_us_) {
        disarm_retry_at_us_ = 0;
        if (static_cast<double>(time_us - phase_since_us_) * 1e-6 < kDisarmPatience_s) {
          requestDisarm();
        } else {
          event(MAV_SEVERITY_WARNING,
                "the autopilot did not disarm after the touchdown; it disarms on its own when "
                "its land detector agrees (PX4 COM_DISARM_LAND), or disarm it by RC");
          enterPhase(EngagePhase::kIdle, time_us);
        }
      }
      break;
  }
}

void MavlinkVehicle::requestDisarm() {
  // After a touchdown the autopilot's land detector may not agree yet ("not landed"): the
  // zero-thrust set-points keep streaming and the disarm is asked again.
  queueCommand(MAV_CMD_COMPONENT_ARM_DISARM, {0, 0, 0, 0, 0, 0, 0}, "disarm",
               [this](bool ok, const std::string&) {
                 if (!ok && status_.phase == EngagePhase::kDisarming)
                   disarm_retry_at_us_ = now_us_ + kDisarmRetry_us;
               });
}

void MavlinkVehicle::streamSetpoint(const VehicleCommand& command, std::uint64_t time_us) {
  const double dt_s = std::clamp(
      static_cast<double>(time_us - std::min(time_us, last_setpoint_us_)) * 1e-6, 0.0, 0.1);
  last_setpoint_us_ = time_us;
  if (options_.control == MavlinkControl::kAttitude) {
    // Roll and pitch are yaw-aligned (vehicle.hpp): their NED tilt is the half-turn
    // conjugate of W's, composed with the yaw set-point in the autopilot's own heading frame.
    yaw_setpoint_ned_rad_ += worldYawToNed(command.yaw_rate_rad_s) * dt_s;
    if (have_attitude_) {
      const double yaw_meas = yawOfNed(q_ned_frd_);
      const double lead = wrapAngle(yaw_setpoint_ned_rad_ - yaw_meas);
      yaw_setpoint_ned_rad_ = yaw_meas + std::clamp(lead, -kYawLeadMax_rad, kYawLeadMax_rad);
    }
    yaw_setpoint_ned_rad_ = wrapAngle(yaw_setpoint_ned_rad_);
    const Eigen::Matrix3d tilt_w = fromRollPitchYaw(command.roll_rad, command.pitch_rad, 0.0);
    const Eigen::Matrix3d R_ned_frd =
        Eigen::AngleAxisd(yaw_setpoint_ned_rad_, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
        worldBodyToNedFrd(tilt_w);
    mavlink::SetAttitudeTarget sp;
    sp.time_boot_ms = bootMs(time_us);
    sp.target_system = targetSystem();
    sp.target_component = static_cast<std::uint8_t>(options_.target_component);
    sp.type_mask = kAttitudeIgnoreRollPitchRate;
    sp.q = quatToMavlink(Eigen::Quaterniond(R_ned_frd));
    sp.body_yaw_rate = static_cast<float>(worldYawToNed(command.yaw_rate_rad_s));
    const double thrust =
        command.motors_on ? options_.hover_thrust * command.thrust_n / weight_n_ : 0.0;
    sp.thrust = static_cast<float>(std::clamp(thrust, 0.0, 1.0));
    write(sp);
  } else {
    // Position: the flight manager's slewed set-point in flight; on the ground the vehicle's
    // own position (a set-point elsewhere would fly there on the first OFFBOARD tick).
    const bool flying =
        flight_.state == FlightState::kTakingOff || flight_.state == FlightState::kHovering ||
        flight_.state == FlightState::kLanding || flight_.state == FlightState::kFailsafe;
    Eigen::Vector3d p_w = estimate_.T_world_body.translation();
    double yaw_w = rollPitchYaw(estimate_.T_world_body.rotation()).z();
    if (flying) {
      p_w = flight_.setpoint.position_world_m;
      yaw_w = flight_.setpoint.yaw_rad;
    }
    const Eigen::Vector3d p = worldToNed(p_w);
    mavlink::SetPositionTargetLocalNed sp;
    sp.time_boot_ms = bootMs(time_us);
    sp.target_system = targetSystem();
    sp.target_component = static_cast<std::uint8_t>(options_.target_component);
    sp.coordinate_frame = MAV_FRAME_LOCAL_NED;
    sp.type_mask = kPositionAndYawOnly;
    sp.x = static_cast<float>(p.x());
    sp.y = static_cast<float>(p.y());
    sp.z = static_cast<float>(p.z());
    sp.yaw = static_cast<float>(wrapAngle(worldYawToNed(yaw_w)));
    write(sp);
  }
  ++stats_.setpoints_out;
}

void MavlinkVehicle::sendVision() {
  if (!estimate_.valid) return;
  // The estimate is the pose at the tick's time (predicted over the camera latency), so it
  // is stamped with that time in the autopilot's clock.
  const double stamp_us =
      static_cast<double>(tick_time_us_) + status_.clock_offset_us + options_.vision_delay_s * 1e6;
  mavlink::Odometry o;
  o.time_usec = static_cast<std::uint64_t>(std::max(0.0, stamp_us));
  o.frame_id = MAV_FRAME_LOCAL_FRD;
  o.child_frame_id = MAV_FRAME_BODY_FRD;
  const Eigen::Vector3d p = worldToNed(estimate_.T_world_body.translation());
  o.x = static_cast<float>(p.x());
  o.y = static_cast<float>(p.y());
  o.z = static_cast<float>(p.z());
  o.q = quatToMavlink(Eigen::Quaterniond(worldBodyToNedFrd(estimate_.T_world_body.rotation())));
  // Velocity in the child (body FRD) frame, as ODOMETRY defines it.
  if (estimate_.velocity_world_m_s) {
    const Eigen::Vector3d v_body =
        estimate_.T_world_body.rotation().transpose() * *estimate_.velocity_world_m_s;
    const Eigen::Vector3d v_frd = worldToNed(v_body);
    o.vx = static_cast<float>(v_frd.x());
    o.vy = static_cast<float>(v_frd.y());
    o.vz = static_cast<float>(v_frd.z());
  } else {
    o.vx = o.vy = o.vz = NAN;
  }
  o.rollspeed = o.pitchspeed = o.yawspeed = NAN;
  // Upper triangle of the 6x6 (x, y, z, roll, pitch, yaw) covariance, row-major; NaN in the
  // first element means unknown (the estimator without its filter).
  o.pose_covariance.fill(0.0f);
  const Eigen::Vector3d& var = estimate_.position_var_m2;
  if (var.allFinite() && var.minCoeff() > 0) {
    o.pose_covariance[0] = static_cast<float>(var.x());
    o.pose_covariance[6] = static_cast<float>(var.y());
    o.pose_covariance[11] = static_cast<float>(var.z());
    o.pose_covariance[15] = o.pose_covariance[18] = 1e-3f;  // roll, pitch: the filter has none
    o.pose_covariance[20] = static_cast<float>(std::max(estimate_.yaw_var_rad2, 1e-6));
  } else {
    o.pose_covariance[0] = NAN;
  }
  o.velocity_covariance.fill(0.0f);
  o.velocity_covariance[0] = NAN;
  o.estimator_type = MAV_ESTIMATOR_TYPE_VISION;
  o.quality = static_cast<std::int8_t>(std::clamp(estimate_.confidence * 100.0, 0.0, 100.0));
  write(o);
  ++stats_.vision_out;
}

std::string MavlinkVehicle::describe() const {
  return std::string("MAVLink ") + toString(options_.control) + " control on " +
         transport_->describe();
}

std::optional<Eigen::Vector3d> MavlinkVehicle::accelerationWorld_m_s2() const {
  if (!have_imu_ || !have_attitude_ || now_us_ > imu_time_us_ + kImuStale_us) return std::nullopt;
  const Eigen::Vector3d a_ned = q_ned_frd_ * specific_force_frd_ + Eigen::Vector3d(0, 0, kGravity);
  // The autopilot's heading frame turned onto W's by the last pose's yaw difference.
  return Eigen::AngleAxisd(yaw_offset_rad_, Eigen::Vector3d::UnitZ()) * nedToWorld(a_ned);
}

std::string MavlinkVehicle::computeArmRefusal() const {
  if (!status_.ever_connected) return "no heartbeat from an autopilot on " + transport_->describe();
  if (!status_.connected) return "the autopilot link is lost (no heartbeat)";
  if (options_.autopilot != AutopilotKind::kAuto && status_.kind != options_.autopilot)
    return std::string("the autopilot is ") +
           (status_.kind == AutopilotKind::kAuto ? "of an unknown type" : toString(status_.kind)) +
           ", not vehicle.mavlink.autopilot " + toString(options_.autopilot);
  if (status_.kind == AutopilotKind::kAuto)
    return "the autopilot is neither PX4 nor ArduPilot (its modes are not known)";
  if (status_.armed && status_.phase == EngagePhase::kIdle)
    return "the autopilot is already armed by someone else (mode " + status_.mode + ")";
  return {};
}

std::string MavlinkVehicle::computeTakeoffRefusal() const {
  if (!status_.connected) return "the autopilot link is lost (no heartbeat)";
  if (status_.phase != EngagePhase::kEngaged)
    return std::string("waiting for the autopilot (") + toString(status_.phase) + ")";
  return {};
}

std::optional<Eigen::Isometry3d> MavlinkVehicle::reportedPoseNed() const {
  if (!have_attitude_ || !have_position_) return std::nullopt;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q_ned_frd_.toRotationMatrix();
  T.translation() = position_ned_m_;
  return T;
}

void MavlinkVehicle::refreshDerived() {
  // The numbers every time (no allocation); the texts only when what they say changed.
  report_.connected = status_.connected;
  report_.custom_mode = status_.custom_mode;
  report_.armed = status_.armed;
  report_.system_status = status_.system_status;
  report_.landed_state = status_.landed_state;
  report_.battery_v = status_.battery_v;
  report_.battery_remaining_pct = status_.battery_remaining_pct;
  const DerivedKey key{status_.ever_connected, status_.connected, status_.kind,
                       status_.armed,          status_.phase,     status_.custom_mode};
  if (have_derived_ && key == derived_key_) return;
  derived_key_ = key;
  have_derived_ = true;
  arm_refusal_ = computeArmRefusal();
  takeoff_refusal_ = computeTakeoffRefusal();
  report_.autopilot = !status_.ever_connected                     ? ""
                      : status_.kind == AutopilotKind::kPx4       ? "PX4"
                      : status_.kind == AutopilotKind::kArduPilot ? "ArduPilot"
                                                                  : "unknown";
  report_.mode = status_.ever_connected ? status_.mode : std::string();
  report_.link = transport_->describe();
  report_.phase = toString(status_.phase);
}

std::optional<VehicleNotice> MavlinkVehicle::takeNotice() {
  if (notices_.empty()) return std::nullopt;
  VehicleNotice n = std::move(notices_.front());
  notices_.pop_front();
  return n;
}

void MavlinkVehicle::takeEvents(std::vector<VehicleEvent>* out) {
  for (auto& e : events_) out->push_back(std::move(e));
  events_.clear();
}

}  // namespace pingpose::agent
