// MCAP export: JSON messages with a JSON Schema per channel; pose and camera in the shapes of
// foxglove.PoseInFrame and foxglove.CompressedImage, events as foxglove.Log.
#include <cmath>
#include <filesystem>

#include "json_out.hpp"
#include "mcap_writer.hpp"
#include "pingpose/session/export.hpp"

namespace pingpose::session {

namespace pp = pingpose::protocol;

namespace {

const char* kTimeSchema =
    R"({"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}}})";

std::string poseInFrameSchema() {
  return std::string(
             R"({"title":"foxglove.PoseInFrame","description":"A timestamped pose in a named frame","type":"object","properties":{"timestamp":)") +
         kTimeSchema +
         R"(,"frame_id":{"type":"string"},"pose":{"type":"object","properties":{"position":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}},"orientation":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}}}}})";
}

std::string compressedImageSchema() {
  return std::string(
             R"({"title":"foxglove.CompressedImage","description":"A compressed image","type":"object","properties":{"timestamp":)") +
         kTimeSchema +
         R"(,"frame_id":{"type":"string"},"data":{"type":"string","contentEncoding":"base64"},"format":{"type":"string"}}})";
}

std::string logSchema() {
  return std::string(
             R"({"title":"foxglove.Log","description":"A log message","type":"object","properties":{"timestamp":)") +
         kTimeSchema +
         R"(,"level":{"type":"integer","description":"1 debug, 2 info, 3 warning, 4 error, 5 fatal"},"message":{"type":"string"},"name":{"type":"string"},"file":{"type":"string"},"line":{"type":"integer","minimum":0}}})";
}

std::string vec3(const char* a, const char* b, const char* c, const char* unit) {
  return std::string(R"({"type":"object","description":")") + unit + R"(","properties":{")" + a +
         R"(":{"type":"number"},")" + b + R"(":{"type":"number"},")" + c +
         R"(":{"type":"number"}}})";
}

std::string stateSchema() {
  const std::string xyz_m = vec3("x", "y", "z", "world frame W, m");
  const std::string rpy = vec3("roll", "pitch", "yaw", "ZYX, body FLU, rad");
  const std::string pid =
      R"({"type":"object","description":"output units of the loop","properties":{"p":{"type":"number"},"i":{"type":"number"},"d":{"type":"number"},"output":{"type":"number"}}})";
  std::string markers =
      R"({"type":"object","description":"image pixels, u right and v down","properties":{)";
  for (const char* m : {"L", "M", "R", "S"}) {
    if (m[0] != 'L') markers += ',';
    markers += std::string("\"") + m +
               R"(":{"type":"object","properties":{"u":{"type":"number"},"v":{"type":"number"}}})";
  }
  markers += "}}";
  return std::string(
             R"({"title":"pingpose.State","description":"The agent state message, see protocol/PROTOCOL.md","type":"object","properties":{"timestamp":)") +
         kTimeSchema +
         R"(,"agent_time_s":{"type":"number"},"flight_state":{"type":"string","enum":["idle","armed","taking_off","hovering","landing","landed","failsafe"]},"pose_valid":{"type":"boolean"},"markers_valid":{"type":"boolean"},"confidence":{"type":"number"},"position_m":)" +
         xyz_m + R"(,"rpy_rad":)" + rpy + R"(,"velocity_m_s":)" +
         vec3("x", "y", "z", "world frame W, m/s") + R"(,"markers_px":)" + markers +
         R"(,"setpoint":{"type":"object","properties":{"position_m":)" + xyz_m +
         R"(,"yaw_rad":{"type":"number"}}},"pid":{"type":"object","properties":{"roll":)" + pid +
         R"(,"pitch":)" + pid + R"(,"yaw":)" + pid + R"(,"thrust":)" + pid +
         R"(}},"command":{"type":"object","properties":{"roll_rad":{"type":"number"},"pitch_rad":{"type":"number"},"yaw_rate_rad_s":{"type":"number"},"thrust_n":{"type":"number"},"motors_on":{"type":"boolean"}}},"timing_us":{"type":"object","properties":{"detect":{"type":"number"},"pose":{"type":"number"},"control":{"type":"number"},"total":{"type":"number"}}},"truth":{"type":["object","null"],"properties":{"position_m":)" +
         xyz_m + R"(,"rpy_rad":)" + rpy + "}}}}";
}

std::string simpleSchema(const char* title, const char* properties) {
  return std::string(R"({"title":")") + title + R"(","type":"object","properties":{"timestamp":)" +
         kTimeSchema + "," + properties + "}}";
}

void stamp(JsonObject& o, std::uint64_t ns) {
  o.begin("timestamp").uint("sec", ns / 1000000000ull).uint("nsec", ns % 1000000000ull).end();
}

// ZYX roll/pitch/yaw to a unit quaternion (x, y, z, w).
std::array<double, 4> quaternion(const std::array<double, 3>& rpy) {
  const double cr = std::cos(rpy[0] / 2), sr = std::sin(rpy[0] / 2);
  const double cp = std::cos(rpy[1] / 2), sp = std::sin(rpy[1] / 2);
  const double cy = std::cos(rpy[2] / 2), sy = std::sin(rpy[2] / 2);
  return {sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy,
          cr * cp * cy + sr * sp * sy};
}

void pose(std::string& out, std::uint64_t ns, const std::array<double, 3>& p,
          const std::array<double, 3>& rpy) {
  JsonObject o(out);
  stamp(o, ns);
  o.str("frame_id", "world");
  const auto q = quaternion(rpy);
  o.begin("pose");
  o.begin("position").num("x", p[0]).num("y", p[1]).num("z", p[2]).end();
  o.begin("orientation").num("x", q[0]).num("y", q[1]).num("z", q[2]).num("w", q[3]).end();
  o.end();
  o.close();
}

void xyz(JsonObject& o, const char* k, const std::array<double, 3>& v) {
  o.begin(k).num("x", v[0]).num("y", v[1]).num("z", v[2]).end();
}
void rpyObj(JsonObject& o, const char* k, const std::array<double, 3>& v) {
  o.begin(k).num("roll", v[0]).num("pitch", v[1]).num("yaw", v[2]).end();
}

void stateJson(std::string& out, std::uint64_t ns, const pp::StateMessage& s) {
  JsonObject o(out);
  stamp(o, ns);
  o.num("agent_time_s", static_cast<double>(s.time_us) * 1e-6);
  o.str("flight_state", pp::toString(s.flight_state));
  o.boolean("pose_valid", s.pose_valid).boolean("markers_valid", s.markers_valid);
  o.num("confidence", s.confidence);
  xyz(o, "position_m", s.position_m);
  rpyObj(o, "rpy_rad", s.rpy_rad);
  xyz(o, "velocity_m_s", s.velocity_m_s);
  o.begin("markers_px");
  const char* names[] = {"L", "M", "R", "S"};
  for (int m = 0; m < 4; ++m)
    o.begin(names[m]).num("u", s.markers_px[m][0]).num("v", s.markers_px[m][1]).end();
  o.end();
  o.begin("setpoint");
  xyz(o, "position_m", s.setpoint_position_m);
  o.num("yaw_rad", s.setpoint_yaw_rad).end();
  o.begin("pid");
  for (int a = 0; a < pp::kAxisCount; ++a) {
    const auto& p = s.pid[a];
    o.begin(pp::toString(static_cast<pp::Axis>(a)))
        .num("p", p.p)
        .num("i", p.i)
        .num("d", p.d)
        .num("output", p.output)
        .end();
  }
  o.end();
  o.begin("command")
      .num("roll_rad", s.command.roll_rad)
      .num("pitch_rad", s.command.pitch_rad)
      .num("yaw_rate_rad_s", s.command.yaw_rate_rad_s)
      .num("thrust_n", s.command.thrust_n)
      .boolean("motors_on", s.command.motors_on)
      .end();
  o.begin("timing_us")
      .num("detect", s.timing.detect_us)
      .num("pose", s.timing.pose_us)
      .num("control", s.timing.control_us)
      .num("total", s.timing.total_us)
      .end();
  if (s.truth) {
    o.begin("truth");
    xyz(o, "position_m", s.truth->position_m);
    rpyObj(o, "rpy_rad", s.truth->rpy_rad);
    o.end();
  } else {
    o.key("truth");
    out += "null";
  }
  o.close();
}

void commandJson(std::string& out, std::uint64_t ns, const pp::Command& c) {
  JsonObject o(out);
  stamp(o, ns);
  o.uint("command_id", c.id).str("kind", pp::toString(c.kind()));
  o.begin("args");
  std::visit(
      [&](const auto& b) {
        using T = std::decay_t<decltype(b)>;
        if constexpr (std::is_same_v<T, pp::TakeOffCmd>) {
          o.num("height_m", b.height_m);
        } else if constexpr (std::is_same_v<T, pp::SetSetpointCmd>) {
          o.num("x_m", b.x_m).num("y_m", b.y_m).num("z_m", b.z_m).num("yaw_rad", b.yaw_rad);
        } else if constexpr (std::is_same_v<T, pp::SetGainsCmd>) {
          o.str("axis", pp::toString(b.axis)).num("kp", b.kp).num("ki", b.ki).num("kd", b.kd);
          o.boolean("limits_given", b.limits_given);
          if (b.limits_given)
            o.num("output_min", b.output_min)
                .num("output_max", b.output_max)
                .num("integral_limit", b.integral_limit);
        } else if constexpr (std::is_same_v<T, pp::SetThumbnailsCmd>) {
          o.num("rate_hz", b.rate_hz).uint("width_px", b.width_px).uint("height_px", b.height_px);
        } else if constexpr (std::is_same_v<T, pp::SetColourThresholdsCmd>) {
          o.num("hue_min_deg", b.hue_min_deg).num("hue_max_deg", b.hue_max_deg);
          o.num("min_saturation", b.min_saturation).num("min_value", b.min_value);
        }
      },
      c.body);
  o.end();
  o.close();
}

}  // namespace

Result<ExportStats> exportMcap(const SessionReader& session, const std::string& path,
                               const McapOptions& options, const ExportControl& control) {
  using R = Result<ExportStats>;
  McapWriter w(options.chunk_bytes, options.zstd_level);
  if (auto e = w.open(path, "pingpose-export 0.1.0")) return R::failure(*e);
  auto fail = [&](const std::string& message) {
    w.abandon();
    std::error_code ec;
    std::filesystem::remove(path, ec);
    return R::failure(message);
  };

  const auto s_state = w.addSchema("pingpose.State", "jsonschema", stateSchema());
  const auto s_pose = w.addSchema("foxglove.PoseInFrame", "jsonschema", poseInFrameSchema());
  const auto s_image =
      w.addSchema("foxglove.CompressedImage", "jsonschema", compressedImageSchema());
  const auto s_log = w.addSchema("foxglove.Log", "jsonschema", logSchema());
  const auto s_heartbeat = w.addSchema(
      "pingpose.Heartbeat", "jsonschema",
      simpleSchema(
          "pingpose.Heartbeat",
          R"("flight_state":{"type":"string"},"simulating":{"type":"boolean"},"uptime_s":{"type":"number"})"));
  const auto s_command = w.addSchema(
      "pingpose.Command", "jsonschema",
      simpleSchema(
          "pingpose.Command",
          R"("command_id":{"type":"integer"},"kind":{"type":"string"},"args":{"type":"object"})"));
  const auto s_ack = w.addSchema(
      "pingpose.Ack", "jsonschema",
      simpleSchema(
          "pingpose.Ack",
          R"("command_id":{"type":"integer"},"kind":{"type":"string"},"status":{"type":"string","enum":["accepted","rejected","in_progress","done","timeout"]},"reason":{"type":"string"})"));
  const auto s_gains = w.addSchema(
      "pingpose.GainChange", "jsonschema",
      simpleSchema(
          "pingpose.GainChange",
          R"("command_id":{"type":"integer"},"axis":{"type":"string"},"kp":{"type":"number"},"ki":{"type":"number"},"kd":{"type":"number"},"limits_given":{"type":"boolean"},"output_min":{"type":"number"},"output_max":{"type":"number"},"integral_limit":{"type":"number"})"));
  const auto s_note = w.addSchema("pingpose.Note", "jsonschema",
                                  simpleSchema("pingpose.Note", R"("text":{"type":"string"})"));

  std::string link_fields =
      R"("agent_t_s":{"type":"number"},"ground_stations":{"type":"integer"},"received":{"type":"integer"},"accepted":{"type":"integer"},"duplicate_commands":{"type":"integer"})";
  for (int k = 1; k < pp::kDropReasonCount; ++k)
    link_fields += std::string(R"(,"dropped_)") + pp::toString(static_cast<pp::DropReason>(k)) +
                   R"(":{"type":"integer"})";
  const auto s_link = w.addSchema("pingpose.LinkStats", "jsonschema",
                                  simpleSchema("pingpose.LinkStats", link_fields.c_str()));

  struct Topic {
    const char* name;
    std::uint16_t id;
  };
  const Topic t_state{"/pingpose/state", w.addChannel(s_state, "/pingpose/state", "json")};
  const Topic t_pose{"/pingpose/pose", w.addChannel(s_pose, "/pingpose/pose", "json")};
  const Topic t_truth{"/pingpose/truth/pose", w.addChannel(s_pose, "/pingpose/truth/pose", "json")};
  const Topic t_camera{"/pingpose/camera", w.addChannel(s_image, "/pingpose/camera", "json")};
  const Topic t_events{"/pingpose/events", w.addChannel(s_log, "/pingpose/events", "json")};
  const Topic t_heartbeats{"/pingpose/heartbeats",
                           w.addChannel(s_heartbeat, "/pingpose/heartbeats", "json")};
  const Topic t_commands{"/pingpose/commands",
                         w.addChannel(s_command, "/pingpose/commands", "json")};
  const Topic t_acks{"/pingpose/acks", w.addChannel(s_ack, "/pingpose/acks", "json")};
  const Topic t_gains{"/pingpose/gains", w.addChannel(s_gains, "/pingpose/gains", "json")};
  const Topic t_notes{"/pingpose/notes", w.addChannel(s_note, "/pingpose/notes", "json")};
  const Topic t_link{"/pingpose/link_stats", w.addChannel(s_link, "/pingpose/link_stats", "json")};
  const Topic all[] = {t_state,    t_pose, t_truth, t_camera, t_events, t_heartbeats,
                       t_commands, t_acks, t_gains, t_notes,  t_link};

  const std::uint64_t base_ns =
      static_cast<std::uint64_t>(std::max<std::int64_t>(0, session.header().created_unix_us)) *
      1000ull;
  std::string json;
  json.reserve(1 << 16);
  auto emit = [&](const Topic& t, std::uint64_t ns) {
    w.addMessage(t.id, ns, ns, {reinterpret_cast<const std::uint8_t*>(json.data()), json.size()});
  };
  const std::size_t n = session.itemCount();
  for (std::size_t i = 0; i < n; ++i) {
    if ((i & 1023) == 0) {
      if (control.cancel && control.cancel->load()) return fail("export cancelled");
      if (control.on_progress) control.on_progress(static_cast<double>(i) / static_cast<double>(n));
    }
    auto item = session.item(i);
    if (!item) continue;
    const std::uint64_t ns = base_ns + item->time_us * 1000ull;
    json.clear();
    switch (item->kind) {
      case ItemKind::kState: {
        const auto& s = std::get<pp::StateMessage>(item->value);
        stateJson(json, ns, s);
        emit(t_state, ns);
        if (s.pose_valid) {
          json.clear();
          pose(json, ns, s.position_m, s.rpy_rad);
          emit(t_pose, ns);
        }
        if (s.truth) {
          json.clear();
          pose(json, ns, s.truth->position_m, s.truth->rpy_rad);
          emit(t_truth, ns);
        }
        break;
      }
      case ItemKind::kThumbnail: {
        const auto& t = std::get<pp::Thumbnail>(item->value);
        JsonObject o(json);
        stamp(o, ns);
        o.str("frame_id", "camera");
        o.key("data");
        json += '"';
        appendBase64(json, t.jpeg);
        json += '"';
        o.str("format", "jpeg");
        o.close();
        emit(t_camera, ns);
        break;
      }
      case ItemKind::kEvent: {
        const auto& e = std::get<pp::Event>(item->value);
        JsonObject o(json);
        stamp(o, ns);
        o.uint("level", static_cast<std::uint64_t>(e.severity) + 1);
        o.str("message", e.text).str("name", "agent").str("file", "").uint("line", 0);
        o.close();
        emit(t_events, ns);
        break;
      }
      case ItemKind::kHeartbeat: {
        const auto& h = std::get<pp::Heartbeat>(item->value);
        JsonObject o(json);
        stamp(o, ns);
        o.str("flight_state", pp::toString(h.flight_state)).boolean("simulating", h.simulating);
        o.num("uptime_s", h.uptime_ms * 1e-3);
        o.close();
        emit(t_heartbeats, ns);
        break;
      }
      case ItemKind::kCommand:
        commandJson(json, ns, std::get<pp::Command>(item->value));
        emit(t_commands, ns);
        break;
      case ItemKind::kAck: {
        const auto& a = std::get<pp::Ack>(item->value);
        JsonObject o(json);
        stamp(o, ns);
        o.uint("command_id", a.command_id).str("kind", pp::toString(a.kind));
        o.str("status", pp::toString(a.status)).str("reason", a.reason);
        o.close();
        emit(t_acks, ns);
        break;
      }
      case ItemKind::kCommandTimeout: {
        JsonObject o(json);
        stamp(o, ns);
        o.uint("command_id", std::get<CommandTimeout>(item->value).command_id).str("kind", "");
        o.str("status", "timeout").str("reason", "no acknowledgement");
        o.close();
        emit(t_acks, ns);
        break;
      }
      case ItemKind::kGainChange: {
        const auto& g = std::get<GainChange>(item->value);
        JsonObject o(json);
        stamp(o, ns);
        o.uint("command_id", g.command_id).str("axis", pp::toString(g.gains.axis));
        o.num("kp", g.gains.kp).num("ki", g.gains.ki).num("kd", g.gains.kd);
        o.boolean("limits_given", g.gains.limits_given);
        o.num("output_min", g.gains.output_min).num("output_max", g.gains.output_max);
        o.num("integral_limit", g.gains.integral_limit);
        o.close();
        emit(t_gains, ns);
        break;
      }
      case ItemKind::kNote: {
        JsonObject o(json);
        stamp(o, ns);
        o.str("text", std::get<Note>(item->value).text);
        o.close();
        emit(t_notes, ns);
        break;
      }
      case ItemKind::kLinkStats: {
        const auto& l = std::get<pp::LinkStats>(item->value);
        JsonObject o(json);
        stamp(o, ns);
        o.num("agent_t_s", static_cast<double>(l.time_us) * 1e-6);
        o.uint("ground_stations", l.ground_stations).uint("received", l.received);
        o.uint("accepted", l.accepted).uint("duplicate_commands", l.duplicate_commands);
        for (int k = 1; k < pp::kDropReasonCount; ++k)
          o.uint((std::string("dropped_") + pp::toString(static_cast<pp::DropReason>(k))).c_str(),
                 static_cast<std::size_t>(k - 1) < l.dropped.size() ? l.dropped[k - 1] : 0);
        o.close();
        emit(t_link, ns);
        break;
      }
      case ItemKind::kConfig:
      case ItemKind::kMetadata:
        break;  // in the MCAP Metadata record below
    }
  }
  Metadata meta = session.metadata();
  if (auto c = session.latestOf(ItemKind::kConfig, UINT64_MAX))
    if (auto it = session.item(*c)) meta["config"] = std::get<pp::ConfigText>(it->value).yaml;
  meta["session_writer"] = session.header().writer_name + " " + session.header().writer_version;
  meta["session_created_unix_us"] = std::to_string(session.header().created_unix_us);
  w.addMetadata("pingpose.session", meta);
  if (auto e = w.close()) {
    std::error_code ec;
    std::filesystem::remove(path, ec);
    return R::failure(*e);
  }
  ExportStats stats;
  for (const auto& t : all) stats.counts[t.name] = w.messageCount(t.id);
  stats.bytes = w.bytesWritten();
  if (control.on_progress) control.on_progress(1.0);
  return stats;
}

}  // namespace pingpose::session
