#include "pingpose/session/synthetic.hpp"

#include <cmath>
#include <cstring>
#include <optional>
#include <random>

#include "pingpose/protocol/auth.hpp"
#include "pingpose/protocol/fragment.hpp"

namespace pingpose::session {

namespace pp = pingpose::protocol;

std::optional<std::string> SyntheticSessionConfig::validate() const {
  if (!(duration_s >= 1 && duration_s <= 36000))
    return "synthetic.duration_s must be in [1, 36000]";
  if (!(state_rate_hz > 0 && state_rate_hz <= 1000))
    return "synthetic.state_rate_hz must be in (0, 1000]";
  if (!(thumbnail_rate_hz >= 0 && thumbnail_rate_hz <= state_rate_hz))
    return "synthetic.thumbnail_rate_hz must be in [0, state_rate_hz]";
  if (thumbnail_bytes < 4 || thumbnail_bytes > 500000)
    return "synthetic.thumbnail_bytes must be in [4, 500000]";
  return std::nullopt;
}

namespace {

struct Emitter {
  SessionWriter& writer;
  const SyntheticSessionConfig& config;
  SyntheticSessionCounts& counts;
  pp::Signer signer{pp::Key{}, 0x1234};
  std::uint64_t stamp_base = 0;
  SourceAddress from = SourceAddress::ipv4({127, 0, 0, 1}, pp::kDefaultPort);
  std::uint16_t next_transfer = 1;
  bool ok = true;

  void message(std::uint64_t t_us, const pp::Message& m) {
    if (config.as_datagrams) {
      std::array<std::uint8_t, pp::kMaxDatagramBytes> buf;
      const std::size_t n = signer.seal(m, stamp_base + t_us / 10, buf);
      ok = ok && n > 0 && writer.writeDatagram(t_us, std::span(buf.data(), n), from);
    } else {
      ok = ok && writer.writeMessage(t_us, m);
    }
  }
  void blob(std::uint64_t t_us, pp::ContentType content, const std::vector<std::uint8_t>& b) {
    for (const auto& f : pp::splitBlob(content, next_transfer, b)) message(t_us, f);
    ++next_transfer;
  }
};

}  // namespace

Result<SyntheticSessionCounts> writeSyntheticSession(SessionWriter& writer,
                                                     const SyntheticSessionConfig& config) {
  using R = Result<SyntheticSessionCounts>;
  if (auto e = config.validate()) return R::failure(*e);
  SyntheticSessionCounts counts;
  Emitter out{writer, config, counts};
  out.stamp_base = pp::wallClockStamp10us();
  std::mt19937_64 rng(config.seed);
  std::normal_distribution<double> noise(0.0, 1.0);

  const double duration = config.duration_s;
  const std::array<double, 3> hover{1.6, 0.0, 0.8};
  const double hover_yaw = M_PI;
  const double t_arm = 0.05 * duration, t_takeoff = 0.10 * duration, t_hover = 0.20 * duration,
               t_land = 0.75 * duration, t_landed = 0.85 * duration;
  auto us = [](double t) { return static_cast<std::uint64_t>(std::llround(t * 1e6)); };

  Metadata meta{{"role", config.as_datagrams ? "ground_station" : "onboard"},
                {"agent_version", "0.1.0"},
                {"host", "synthetic"},
                {"camera_file", "resources/camera/default.yaml"},
                {"pattern_file", "resources/pattern/default.yaml"},
                {"synthetic_seed", std::to_string(config.seed)}};
  out.ok = out.ok && writer.writeMetadata(0, meta);
  ++counts.metadata;

  std::uint32_t next_id = 100;
  auto command = [&](double t, pp::CommandBody body, std::vector<pp::AckStatus> replies) {
    pp::Command c{next_id++, std::move(body)};
    out.ok = out.ok && writer.writeCommand(us(t), c);
    ++counts.commands;
    double dt = 0.012;
    for (auto status : replies) {
      pp::Ack a{c.id, c.kind(), status, status == pp::AckStatus::kDone ? "done" : ""};
      out.message(us(t + dt), a);
      ++counts.acks;
      dt += 0.5;
    }
    if (replies.empty()) {
      out.ok = out.ok && writer.writeCommandTimeout(us(t + 2.4), c.id);
      ++counts.timeouts;
    }
    return c.id;
  };
  auto event = [&](double t, pp::Severity s, std::string text) {
    out.message(us(t), pp::Event{us(t) + 5'000'000, s, std::move(text)});
    ++counts.events;
  };

  // Discrete happenings, written in time order with the states below.
  struct Happening {
    double t;
    int what;
  };
  std::vector<Happening> plan{{0.02 * duration, 0}, {t_arm, 1},           {t_takeoff, 2},
                              {t_hover, 3},         {0.30 * duration, 4}, {0.50 * duration, 5},
                              {0.60 * duration, 6}, {t_land, 7},          {t_landed, 8}};
  std::size_t next_plan = 0;
  auto runPlan = [&](double t) {
    while (next_plan < plan.size() && plan[next_plan].t <= t) {
      const double at = plan[next_plan].t;
      switch (plan[next_plan].what) {
        case 0: {
          const std::uint32_t id = command(at, pp::GetConfigCmd{}, {pp::AckStatus::kAccepted});
          const std::string yaml = "estimator:\n  max_speed_m_s: 3.0\ncontrol:\n  rate_hz: 60\n";
          if (config.as_datagrams) {
            out.blob(us(at + 0.013), pp::ContentType::kConfig, pp::encodeConfigBlob({id, yaml}));
          } else {
            out.ok = out.ok && writer.writeMetadata(us(at + 0.013), {{"config", yaml}});
            ++counts.metadata;
          }
          ++counts.config;
          break;
        }
        case 1:
          command(at, pp::ArmCmd{}, {pp::AckStatus::kAccepted});
          event(at + 0.02, pp::Severity::kInfo, "armed");
          break;
        case 2:
          command(at, pp::TakeOffCmd{0.8}, {pp::AckStatus::kInProgress, pp::AckStatus::kDone});
          event(at + 0.02, pp::Severity::kInfo, "taking off to 0.80 m");
          break;
        case 3:
          event(at, pp::Severity::kInfo, "hovering");
          break;
        case 4: {
          pp::SetGainsCmd g;
          g.axis = pp::Axis::kThrust;
          g.kp = 4.5;
          g.ki = 0.8;
          g.kd = 2.25;
          const std::uint32_t id = command(at, g, {pp::AckStatus::kAccepted});
          out.ok = out.ok && writer.writeGainChange(us(at), {id, g});
          ++counts.gains;
          break;
        }
        case 5:
          out.ok = out.ok && writer.writeNote(us(at), "gust from the door, \"strong\", x drifts");
          ++counts.notes;
          event(at + 0.1, pp::Severity::kWarning, "pose confidence low, 1 of 4 markers, held");
          break;
        case 6:
          command(at, pp::HoldCmd{}, {});
          break;
        case 7:
          command(at, pp::LandCmd{}, {pp::AckStatus::kInProgress, pp::AckStatus::kDone});
          event(at + 0.02, pp::Severity::kInfo, "landing");
          break;
        case 8:
          event(at, pp::Severity::kInfo, "landed, motors off");
          break;
      }
      ++next_plan;
    }
  };

  const double dt = 1.0 / config.state_rate_hz;
  const auto n_states = static_cast<std::uint64_t>(std::floor(duration * config.state_rate_hz));
  const double thumb_every =
      config.thumbnail_rate_hz > 0 ? config.state_rate_hz / config.thumbnail_rate_hz : 0;
  double next_thumb = 0;
  double next_heartbeat = 0;
  double next_autopilot = 0;
  std::optional<pp::AutopilotStatus> last_autopilot;
  std::vector<std::uint8_t> jpeg(config.thumbnail_bytes);
  for (std::uint64_t k = 0; k < n_states && out.ok; ++k) {
    const double t = static_cast<double>(k) * dt;
    runPlan(t);
    pp::StateMessage s;
    s.time_us = us(t) + 5'000'000;  // the agent started 5 s before the ground station
    double z = 0.0;
    if (t < t_arm) {
      s.flight_state = pp::FlightState::kIdle;
    } else if (t < t_takeoff) {
      s.flight_state = pp::FlightState::kArmed;
    } else if (t < t_hover) {
      s.flight_state = pp::FlightState::kTakingOff;
      z = hover[2] * (t - t_takeoff) / (t_hover - t_takeoff);
    } else if (t < t_land) {
      s.flight_state = pp::FlightState::kHovering;
      z = hover[2];
    } else if (t < t_landed) {
      s.flight_state = pp::FlightState::kLanding;
      z = hover[2] * (1.0 - (t - t_land) / (t_landed - t_land));
    } else {
      s.flight_state = pp::FlightState::kLanded;
    }
    const bool airborne = t >= t_takeoff && t < t_landed;
    const double wander = airborne ? 1.0 : 0.0;
    pp::StateMessage::Truth truth;
    truth.position_m = {
        hover[0] + 0.10 * std::sin(0.37 * t) * wander + (t >= t_landed ? 0.09 : 0),
        hover[1] + 0.08 * std::sin(0.23 * t + 1.0) * wander + (t >= t_landed ? -0.06 : 0),
        std::max(0.0, z + 0.03 * std::sin(0.9 * t) * wander)};
    truth.rpy_rad = {
        0.02 * std::sin(1.3 * t) * wander, 0.03 * std::sin(1.1 * t) * wander,
        std::remainder(hover_yaw + 0.06 * std::sin(0.5 * t) + (t >= t_landed ? 0.1 : 0), 2 * M_PI)};
    s.pose_valid = true;
    s.markers_valid = true;
    s.confidence = 0.9 + 0.05 * std::sin(t);
    for (int i = 0; i < 3; ++i) s.position_m[i] = truth.position_m[i] + 0.015 * noise(rng);
    for (int i = 0; i < 3; ++i) s.rpy_rad[i] = truth.rpy_rad[i] + 0.01 * noise(rng);
    s.rpy_rad[2] = std::remainder(s.rpy_rad[2], 2 * M_PI);
    s.velocity_m_s = {0.037 * std::cos(0.37 * t) * wander, 0.0184 * std::cos(0.23 * t + 1) * wander,
                      0};
    for (int m = 0; m < 4; ++m)
      s.markers_px[m] = {300.0 + 20 * m + noise(rng), 100.0 + 80 * m + noise(rng)};
    s.setpoint_position_m = {
        hover[0], hover[1],
        airborne || s.flight_state == pp::FlightState::kLanded ? hover[2] : 0.0};
    if (s.flight_state == pp::FlightState::kLanded) s.setpoint_position_m[2] = 0.0;
    s.setpoint_yaw_rad = hover_yaw;
    for (int a = 0; a < 4; ++a) s.pid[a] = {0.1 * noise(rng), 0.01 * a, 0.05 * noise(rng), 0.2};
    s.command = {
        s.pid[0].output, s.pid[1].output, 0.0, airborne ? 5.6 : 0.0,
        s.flight_state != pp::FlightState::kIdle && s.flight_state != pp::FlightState::kLanded};
    s.timing = {900 + 50 * noise(rng), 120, 15, 1100};
    if (config.with_truth) s.truth = truth;
    out.message(us(t), s);
    ++counts.states;

    if (config.with_autopilot) {
      // The hand-over of a PX4 in offboard mode: streaming before the arm, armed in
      // OFFBOARD until the landing ends, the battery draining while airborne.
      pp::AutopilotStatus a;
      a.time_us = s.time_us;
      a.connected = true;
      a.autopilot = "PX4";
      a.link = "udp-listen:127.0.0.1:14540";
      const bool engaged = t >= t_arm + 0.5 && t < t_landed;
      a.armed = engaged;
      a.mode = engaged ? "OFFBOARD" : "POSCTL";
      a.custom_mode = engaged ? 393216u : 196608u;
      a.phase = engaged ? "engaged" : t >= t_arm && t < t_landed ? "arming" : "idle";
      a.system_status =
          engaged ? pp::AutopilotSystemStatus::kActive : pp::AutopilotSystemStatus::kStandby;
      a.landed_state = !airborne                                       ? pp::LandedState::kOnGround
                       : s.flight_state == pp::FlightState::kTakingOff ? pp::LandedState::kTakeoff
                       : s.flight_state == pp::FlightState::kLanding   ? pp::LandedState::kLanding
                                                                       : pp::LandedState::kInAir;
      a.battery_voltage_v = std::round((16.4 - 0.6 * t / duration) * 100) / 100;
      a.battery_remaining_pct = std::round(95 - 20 * t / duration);
      const bool changed = !last_autopilot || last_autopilot->armed != a.armed ||
                           last_autopilot->mode != a.mode || last_autopilot->phase != a.phase ||
                           last_autopilot->landed_state != a.landed_state;
      if (changed || t >= next_autopilot) {
        out.message(us(t) + 150, a);
        ++counts.autopilot;
        next_autopilot = t + 1.0;
        if (changed && last_autopilot && last_autopilot->mode != a.mode) {
          event(t + 0.001, pp::Severity::kInfo, "vehicle: autopilot: mode " + a.mode);
        }
        last_autopilot = a;
      }
    }
    if (t >= next_heartbeat) {
      out.message(us(t) + 100, pp::Heartbeat{pp::Role::kAgent, s.flight_state, config.with_truth,
                                             static_cast<std::uint32_t>(s.time_us / 1000)});
      ++counts.heartbeats;
      next_heartbeat += 1.0;
    }
    if (thumb_every > 0 && static_cast<double>(k) >= next_thumb) {
      next_thumb += thumb_every;
      // SOI, random bytes, EOI (validate() guarantees at least 4 bytes).
      std::uint8_t* p = jpeg.data();
      const std::size_t nj = jpeg.size();
      for (std::size_t i = 0; i < nj; ++i) p[i] = static_cast<std::uint8_t>(rng());
      const std::uint8_t marks[4] = {0xFF, 0xD8, 0xFF, 0xD9};
      std::memcpy(p, marks, 2);
      std::memcpy(p + nj - 2, marks + 2, 2);
      pp::Thumbnail th{s.time_us, 160, 120, jpeg};
      if (config.as_datagrams)
        out.blob(us(t) + 200, pp::ContentType::kThumbnail, pp::encodeThumbnailBlob(th));
      else
        out.ok = out.ok && writer.writeThumbnail(us(t) + 200, th);
      ++counts.thumbnails;
    }
  }
  runPlan(duration);
  if (!out.ok)
    return R::failure("writing the synthetic session failed: " + writer.lastError().value_or("?"));
  return counts;
}

}  // namespace pingpose::session
