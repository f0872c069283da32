#include "pingpose/protocol/json.hpp"

#include "pingpose/common/json.hpp"

namespace pingpose::protocol {

std::string stateToJson(const StateMessage& s) {
  JsonWriter w;
  w.beginObject();
  w.key("type").value("state");
  w.key("time_us").value(static_cast<unsigned long long>(s.time_us));
  w.key("state").value(toString(s.flight_state));
  w.key("pose_valid").value(s.pose_valid);
  w.key("confidence").value(s.confidence);
  w.key("position").numberArray(s.position_m.begin(), s.position_m.end());
  w.key("rpy").numberArray(s.rpy_rad.begin(), s.rpy_rad.end());
  w.key("velocity").numberArray(s.velocity_m_s.begin(), s.velocity_m_s.end());
  w.key("markers_valid").value(s.markers_valid);
  w.key("markers_px").beginArray();
  for (const auto& m : s.markers_px) w.numberArray(m.begin(), m.end());
  w.endArray();
  w.key("setpoint").beginObject();
  w.key("position").numberArray(s.setpoint_position_m.begin(), s.setpoint_position_m.end());
  w.key("yaw").value(s.setpoint_yaw_rad);
  w.endObject();
  w.key("pid").beginObject();
  for (int a = 0; a < kAxisCount; ++a) {
    const auto& p = s.pid[static_cast<std::size_t>(a)];
    w.key(toString(static_cast<Axis>(a))).beginObject();
    w.key("p").value(p.p).key("i").value(p.i).key("d").value(p.d).key("output").value(p.output);
    w.endObject();
  }
  w.endObject();
  w.key("command").beginObject();
  w.key("roll").value(s.command.roll_rad);
  w.key("pitch").value(s.command.pitch_rad);
  w.key("yaw_rate").value(s.command.yaw_rate_rad_s);
  w.key("thrust").value(s.command.thrust_n);
  w.key("motors_on").value(s.command.motors_on);
  w.endObject();
  w.key("timing_us").beginObject();
  w.key("detect").value(s.timing.detect_us);
  w.key("pose").value(s.timing.pose_us);
  w.key("control").value(s.timing.control_us);
  w.key("total").value(s.timing.total_us);
  w.endObject();
  w.key("truth");
  if (s.truth) {
    w.beginObject();
    w.key("position").numberArray(s.truth->position_m.begin(), s.truth->position_m.end());
    w.key("rpy").numberArray(s.truth->rpy_rad.begin(), s.truth->rpy_rad.end());
    w.endObject();
  } else {
    w.null();
  }
  w.endObject();
  return w.str();
}

std::string ackToJson(const Ack& a) {
  JsonWriter w;
  w.beginObject();
  w.key("type").value("ack");
  w.key("command_id").value(static_cast<unsigned long long>(a.command_id));
  w.key("command").value(toString(a.kind));
  w.key("status").value(toString(a.status));
  w.key("reason").value(a.reason);
  w.endObject();
  return w.str();
}

}  // namespace pingpose::protocol
