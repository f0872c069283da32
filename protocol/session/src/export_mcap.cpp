// MCAP export: JSON messages with a JSON Schema per channel; pose and camera in the shapes of
// foxglove.PoseInFrame and foxglove.CompressedImage, events as foxglove.Log.
#include <cmath>
#include <cstring>
#include <filesystem>

#include "mcap_writer.hpp"
#include "pingpose/common/json.hpp"
#include "pingpose/protocol/json.hpp"
#include "pingpose/session/export.hpp"
#include "pingpose/session/export_fields.hpp"
#include "text_out.hpp"

namespace pingpose::session {

namespace pp = pingpose::protocol;
using pp::Field;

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

std::string simpleSchema(const char* title, const char* properties) {
  return std::string(R"({"title":")") + title + R"(","type":"object","properties":{"timestamp":)" +
         kTimeSchema + "," + properties + "}}";
}

void stamp(JsonWriter& w, std::uint64_t ns) {
  w.plainKey("timestamp").beginObject();
  w.plainKey("sec").value(static_cast<unsigned long long>(ns / 1000000000ull));
  w.plainKey("nsec").value(static_cast<unsigned long long>(ns % 1000000000ull));
  w.endObject();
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
  JsonWriter w(out, JsonNumbers::kShortest);
  w.beginObject();
  stamp(w, ns);
  w.key("frame_id").value("world");
  const auto q = quaternion(rpy);
  w.key("pose").beginObject();
  w.key("position").beginObject();
  w.key("x").value(p[0]).key("y").value(p[1]).key("z").value(p[2]).endObject();
  w.key("orientation").beginObject();
  w.key("x").value(q[0]).key("y").value(q[1]).key("z").value(q[2]).key("w").value(q[3]);
  w.endObject();
  w.endObject();
  w.endObject();
}

// The MCAP JSON key of a number, flag, enumeration, time or vector field (key_unit built in
// place: the exporter writes one per value).
class LeafKey {
 public:
  explicit LeafKey(const Field& f) {
    if (f.export_key) {
      view_ = f.export_key;
    } else if (!*f.unit) {
      view_ = f.key;
    } else {
      const std::size_t k = std::strlen(f.key), u = std::strlen(f.unit);
      if (k + 1 + u > sizeof buf_) {
        view_ = f.key;  // no list has names this long; the schema test would catch it
        return;
      }
      std::memcpy(buf_, f.key, k);
      buf_[k] = '_';
      std::memcpy(buf_ + k + 1, f.unit, u);
      view_ = std::string_view(buf_, k + 1 + u);
    }
  }
  LeafKey(const LeafKey&) = delete;  // view_ may point into buf_
  operator std::string_view() const { return view_; }

 private:
  char buf_[64];
  std::string_view view_;
};
LeafKey leafKey(const Field& f) {
  return LeafKey(f);
}
// ... and of a matrix, group, object, indexed or optional field.
const char* nodeKey(const Field& f) {
  return f.export_key ? f.export_key : f.key;
}

// The MCAP message of a field list: keys as leafKey / nodeKey, vectors and matrices as
// objects keyed by their component names, absent optionals as null, numbers shortest.
class McapJson : public pp::JsonNodes<McapJson> {
 public:
  explicit McapJson(JsonWriter& w) : w_(w) {}
  JsonWriter& json() { return w_; }
  void nodeKey(const Field& f) { w_.plainKey(session::nodeKey(f)); }
  void time(const Field& f, std::uint64_t t) {
    w_.plainKey(leafKey(f)).value(static_cast<double>(t) * 1e-6);
  }
  template <class E>
  void enumeration(const Field& f, E e, int) {
    w_.plainKey(leafKey(f)).value(pp::toString(e));
  }
  void flag(const Field& f, bool b) { w_.plainKey(leafKey(f)).value(b); }
  void number(const Field& f, double v) { w_.plainKey(leafKey(f)).value(v); }
  template <class T>
  void integer(const Field& f, T v) {
    if (f.export_scale != 0) return number(f, static_cast<double>(v) * f.export_scale);
    w_.plainKey(leafKey(f)).value(static_cast<unsigned long long>(v));
  }
  void text(const Field& f, const std::string& v) { w_.plainKey(leafKey(f)).value(v); }
  void padding(std::size_t) {}
  template <class T>
  void count(const Field&, const std::vector<T>&) {}
  template <class Fn>
  void counters(const Field& f, const std::vector<std::uint32_t>& a, std::size_t n, Fn&& name) {
    for (std::size_t i = 0; i < n; ++i)
      w_.plainKey(std::string(f.key) + "_" + name(i))
          .value(static_cast<unsigned long long>(i < a.size() ? a[i] : 0));
  }
  template <std::size_t N>
  void vector(const Field& f, const std::array<double, N>& a, const pp::Names<N>& names) {
    w_.plainKey(leafKey(f)).beginObject();
    for (std::size_t i = 0; i < N; ++i) w_.plainKey(names[i]).value(a[i]);
    w_.endObject();
  }
  template <std::size_t R, std::size_t C>
  void matrix(const Field& f, const std::array<std::array<double, C>, R>& m,
              const pp::Names<R>& rows, const pp::Names<C>& cols) {
    nodeKey(f);
    w_.beginObject();
    for (std::size_t r = 0; r < R; ++r) {
      w_.plainKey(rows[r]).beginObject();
      for (std::size_t c = 0; c < C; ++c) w_.plainKey(cols[c]).value(m[r][c]);
      w_.endObject();
    }
    w_.endObject();
  }

 private:
  JsonWriter& w_;
};

// The JSON Schema of what McapJson writes.
class McapSchema {
 public:
  explicit McapSchema(JsonWriter& w) : w_(w) {}
  void time(const Field& f, std::uint64_t) { leaf(leafKey(f), "number"); }
  template <class E>
  void enumeration(const Field& f, E, int count) {
    w_.plainKey(leafKey(f)).beginObject().key("type").value("string").key("enum").beginArray();
    for (int i = f.wire.first; i < count; ++i) w_.value(pp::toString(static_cast<E>(i)));
    w_.endArray().endObject();
  }
  void flag(const Field& f, bool) { leaf(leafKey(f), "boolean"); }
  void number(const Field& f, double) { leaf(leafKey(f), "number"); }
  template <class T>
  void integer(const Field& f, T) {
    leaf(leafKey(f), f.export_scale != 0 ? "number" : "integer");
  }
  void text(const Field& f, const std::string&) { leaf(leafKey(f), "string"); }
  void padding(std::size_t) {}
  template <class T>
  void count(const Field&, const std::vector<T>&) {}
  template <class Fn>
  void counters(const Field& f, const std::vector<std::uint32_t>&, std::size_t n, Fn&& name) {
    for (std::size_t i = 0; i < n; ++i) leaf(std::string(f.key) + "_" + name(i), "integer");
  }
  template <std::size_t N>
  void vector(const Field& f, const std::array<double, N>&, const pp::Names<N>& names) {
    open(leafKey(f), f.doc);
    for (const char* n : names) leaf(n, "number");
    close();
  }
  template <std::size_t R, std::size_t C>
  void matrix(const Field& f, const std::array<std::array<double, C>, R>&, const pp::Names<R>& rows,
              const pp::Names<C>& cols) {
    open(nodeKey(f), f.doc);
    for (const char* r : rows) {
      open(r, nullptr);
      for (const char* c : cols) leaf(c, "number");
      close();
    }
    close();
  }
  template <class Fn>
  void group(const Field& f, Fn&& fn) {
    open(nodeKey(f), f.doc);
    fn(*this);
    close();
  }
  template <class T>
  void object(const Field& f, const T& member) {
    group(f, [&](McapSchema& v) { pp::visitFields(v, member); });
  }
  template <class T, std::size_t N, class Fn>
  void indexed(const Field& f, const std::array<T, N>& a, const pp::Names<N>& names,
               const pp::Names<N>&, Fn&& fn) {
    open(nodeKey(f), nullptr);
    for (std::size_t i = 0; i < N; ++i) {
      open(names[i], f.doc);
      fn(*this, a[i]);
      close();
    }
    close();
  }
  template <class T, class Fn>
  void optional(const Field& f, const std::optional<T>&, Fn&& fn) {
    w_.plainKey(nodeKey(f)).beginObject();
    w_.plainKey("type").beginArray().value("object").value("null").endArray();
    w_.plainKey("properties").beginObject();
    const T names_only{};
    fn(*this, names_only);
    close();
  }

 private:
  void leaf(std::string_view key, const char* type) {
    w_.plainKey(key).beginObject().key("type").value(type).endObject();
  }
  void open(std::string_view key, const char* doc) {
    w_.plainKey(key).beginObject().key("type").value("object");
    if (doc) w_.plainKey("description").value(doc);
    w_.plainKey("properties").beginObject();
  }
  void close() { w_.endObject().endObject(); }
  JsonWriter& w_;
};

void commandJson(std::string& out, std::uint64_t ns, const pp::Command& c) {
  JsonWriter o(out, JsonNumbers::kShortest);
  o.beginObject();
  stamp(o, ns);
  o.key("command_id").value(static_cast<unsigned long long>(c.id));
  o.key("kind").value(pp::toString(c.kind()));
  o.key("args").beginObject();
  std::visit(
      [&](const auto& b) {
        using T = std::decay_t<decltype(b)>;
        if constexpr (std::is_same_v<T, pp::TakeOffCmd>) {
          o.key("height_m").value(asTypedFloat(b.height_m));
        } else if constexpr (std::is_same_v<T, pp::SetSetpointCmd>) {
          o.key("x_m")
              .value(asTypedFloat(b.x_m))
              .key("y_m")
              .value(asTypedFloat(b.y_m))
              .key("z_m")
              .value(asTypedFloat(b.z_m));
          o.key("yaw_rad").value(asTypedFloat(b.yaw_rad));
        } else if constexpr (std::is_same_v<T, pp::SetGainsCmd>) {
          o.key("axis").value(pp::toString(b.axis)).key("kp").value(asTypedFloat(b.kp));
          o.key("ki").value(asTypedFloat(b.ki)).key("kd").value(asTypedFloat(b.kd));
          o.key("limits_given").value(b.limits_given);
          if (b.limits_given)
            o.key("output_min")
                .value(asTypedFloat(b.output_min))
                .key("output_max")
                .value(asTypedFloat(b.output_max))
                .key("integral_limit")
                .value(asTypedFloat(b.integral_limit));
        } else if constexpr (std::is_same_v<T, pp::SetThumbnailsCmd>) {
          o.key("rate_hz").value(asTypedFloat(b.rate_hz));
          o.key("width_px").value(static_cast<unsigned long long>(b.width_px));
          o.key("height_px").value(static_cast<unsigned long long>(b.height_px));
        } else if constexpr (std::is_same_v<T, pp::SetColourThresholdsCmd>) {
          o.key("hue_min_deg")
              .value(asTypedFloat(b.hue_min_deg))
              .key("hue_max_deg")
              .value(asTypedFloat(b.hue_max_deg));
          o.key("min_saturation")
              .value(asTypedFloat(b.min_saturation))
              .key("min_value")
              .value(asTypedFloat(b.min_value));
        } else if constexpr (std::is_same_v<T, pp::SimulatorCmd>) {
          o.key("action").value(pp::toString(b.action));
          if (b.action == pp::SimAction::kPlace)
            o.key("x_m")
                .value(asTypedFloat(b.x_m))
                .key("y_m")
                .value(asTypedFloat(b.y_m))
                .key("yaw_rad")
                .value(asTypedFloat(b.yaw_rad));
          if (b.action == pp::SimAction::kGust)
            o.key("speed_m_s")
                .value(asTypedFloat(b.speed_m_s))
                .key("direction_rad")
                .value(asTypedFloat(b.direction_rad))
                .key("duration_s")
                .value(asTypedFloat(b.duration_s));
        }
      },
      c.body);
  o.endObject();
  o.endObject();
}

}  // namespace

template <class M>
std::string jsonSchema(const char* title, const char* description) {
  JsonWriter w(JsonNumbers::kShortest);
  w.beginObject();
  w.key("title").value(title);
  if (description) w.key("description").value(description);
  w.key("type").value("object");
  w.key("properties").beginObject();
  w.key("timestamp").raw(kTimeSchema);
  McapSchema v(w);
  const M names_only{};
  pp::visitFields(v, names_only);
  w.endObject();
  w.endObject();
  return w.str();
}

template <class M>
void appendJson(std::string& out, std::uint64_t ns, const M& m) {
  JsonWriter w(out, JsonNumbers::kShortest);
  w.beginObject();
  stamp(w, ns);
  McapJson v(w);
  pp::visitFields(v, m);
  w.endObject();
}

#define PINGPOSE_MCAP(M)                                        \
  template std::string jsonSchema<M>(const char*, const char*); \
  template void appendJson<M>(std::string&, std::uint64_t, const M&);
PINGPOSE_MCAP(pp::StateMessage)
PINGPOSE_MCAP(pp::Heartbeat)
PINGPOSE_MCAP(pp::LinkStats)
PINGPOSE_MCAP(pp::AutopilotStatus)
#undef PINGPOSE_MCAP

Result<ExportStats> exportMcap(const SessionReader& session, const std::string& path,
                               const McapOptions& options, const ExportControl& control) {
  using R = Result<ExportStats>;
  if (auto refused = refuseExisting(path, control.overwrite)) return R::failure(*refused);
  McapWriter w(options.chunk_bytes, options.zstd_level);
  if (auto e = w.open(path, "pingpose-export 0.1.0")) return R::failure(*e);
  auto fail = [&](const std::string& message) {
    w.abandon();
    std::error_code ec;
    std::filesystem::remove(path, ec);
    return R::failure(message);
  };

  const auto s_state =
      w.addSchema("pingpose.State", "jsonschema",
                  jsonSchema<pp::StateMessage>(
                      "pingpose.State", "The agent state message, see protocol/PROTOCOL.md"));
  const auto s_pose = w.addSchema("foxglove.PoseInFrame", "jsonschema", poseInFrameSchema());
  const auto s_image =
      w.addSchema("foxglove.CompressedImage", "jsonschema", compressedImageSchema());
  const auto s_log = w.addSchema("foxglove.Log", "jsonschema", logSchema());
  const auto s_heartbeat = w.addSchema("pingpose.Heartbeat", "jsonschema",
                                       jsonSchema<pp::Heartbeat>("pingpose.Heartbeat", nullptr));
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

  const auto s_link = w.addSchema("pingpose.LinkStats", "jsonschema",
                                  jsonSchema<pp::LinkStats>("pingpose.LinkStats", nullptr));
  const auto s_autopilot = w.addSchema(
      "pingpose.AutopilotStatus", "jsonschema",
      jsonSchema<pp::AutopilotStatus>(
          "pingpose.AutopilotStatus",
          "The vehicle's autopilot (MAVLink), see protocol/PROTOCOL.md \"Autopilot status\""));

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
  const Topic t_autopilot{"/pingpose/autopilot",
                          w.addChannel(s_autopilot, "/pingpose/autopilot", "json")};
  const Topic all[] = {t_state,    t_pose, t_truth, t_camera, t_events, t_heartbeats,
                       t_commands, t_acks, t_gains, t_notes,  t_link,   t_autopilot};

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
        appendJson(json, ns, s);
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
        JsonWriter o(json, JsonNumbers::kShortest);
        o.beginObject();
        stamp(o, ns);
        o.key("frame_id").value("camera");
        o.key("data").raw("\"");  // the base64 text goes straight into json (no copy)
        appendBase64(json, t.jpeg);
        json += '"';
        o.key("format").value("jpeg");
        o.endObject();
        emit(t_camera, ns);
        break;
      }
      case ItemKind::kEvent: {
        const auto& e = std::get<pp::Event>(item->value);
        JsonWriter o(json, JsonNumbers::kShortest);
        o.beginObject();
        stamp(o, ns);
        o.key("level").value(static_cast<unsigned long long>(e.severity) + 1);
        o.key("message").value(e.text).key("name").value("agent").key("file").value("");
        o.key("line").value(0ull);
        o.endObject();
        emit(t_events, ns);
        break;
      }
      case ItemKind::kHeartbeat:
        appendJson(json, ns, std::get<pp::Heartbeat>(item->value));
        emit(t_heartbeats, ns);
        break;
      case ItemKind::kCommand:
        commandJson(json, ns, std::get<pp::Command>(item->value));
        emit(t_commands, ns);
        break;
      case ItemKind::kAck: {
        const auto& a = std::get<pp::Ack>(item->value);
        JsonWriter o(json, JsonNumbers::kShortest);
        o.beginObject();
        stamp(o, ns);
        o.key("command_id").value(static_cast<unsigned long long>(a.command_id));
        o.key("kind").value(pp::toString(a.kind));
        o.key("status").value(pp::toString(a.status)).key("reason").value(a.reason);
        o.endObject();
        emit(t_acks, ns);
        break;
      }
      case ItemKind::kCommandTimeout: {
        JsonWriter o(json, JsonNumbers::kShortest);
        o.beginObject();
        stamp(o, ns);
        o.key("command_id")
            .value(
                static_cast<unsigned long long>(std::get<CommandTimeout>(item->value).command_id));
        o.key("kind").value("");
        o.key("status").value("timeout").key("reason").value("no acknowledgement");
        o.endObject();
        emit(t_acks, ns);
        break;
      }
      case ItemKind::kGainChange: {
        const auto& g = std::get<GainChange>(item->value);
        JsonWriter o(json, JsonNumbers::kShortest);
        o.beginObject();
        stamp(o, ns);
        o.key("command_id").value(static_cast<unsigned long long>(g.command_id));
        o.key("axis").value(pp::toString(g.gains.axis));
        o.key("kp").value(g.gains.kp).key("ki").value(g.gains.ki).key("kd").value(g.gains.kd);
        o.key("limits_given").value(g.gains.limits_given);
        o.key("output_min").value(g.gains.output_min);
        o.key("output_max").value(g.gains.output_max);
        o.key("integral_limit").value(g.gains.integral_limit);
        o.endObject();
        emit(t_gains, ns);
        break;
      }
      case ItemKind::kNote: {
        JsonWriter o(json, JsonNumbers::kShortest);
        o.beginObject();
        stamp(o, ns);
        o.key("text").value(std::get<Note>(item->value).text);
        o.endObject();
        emit(t_notes, ns);
        break;
      }
      case ItemKind::kLinkStats:
        appendJson(json, ns, std::get<pp::LinkStats>(item->value));
        emit(t_link, ns);
        break;
      case ItemKind::kAutopilot:
        appendJson(json, ns, std::get<pp::AutopilotStatus>(item->value));
        emit(t_autopilot, ns);
        break;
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
