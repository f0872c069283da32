#include "pingpose/agent/config.hpp"

#include <charconv>

#include "pingpose/agent/core_fields.hpp"
#include "pingpose/common/transforms_fields.hpp"
#include "pingpose/common/yaml_io.hpp"
#include "pingpose/control/control_fields.hpp"
#include "pingpose/estimator/estimator_fields.hpp"

namespace pingpose::agent {

// The link section's own fields (link.flight_volume is the core's setpoint_volume).
template <class V>
void visitFields(V& v, LinkOptions& l) {
  v.text("listen", l.listen);
  v.text("key_file", l.key_file);
  // Also at most link.bounds' thumbnail_rate_max_hz, and the size within its maximum.
  v.number("thumbnail_rate_hz", l.thumbnail_rate_hz, Range::closed(0.0, 1000.0));
  v.integer("thumbnail_width_px", l.thumbnail_width_px, IntRange{8, 4096});
  v.integer("thumbnail_height_px", l.thumbnail_height_px, IntRange{8, 4096});
  v.integer("jpeg_quality", l.jpeg_quality, IntRange{1, 100});
  v.number("gain_max", l.bounds.gain_max, Range::above(0.0));
}

namespace {

// The reader and the writer of the visitFields() lists next to each struct: the reader
// (YAML -> struct, with the ranges of the lists and errors naming the full key), the writer
// (struct -> YAML, for get_config and for checking that resources/config/default.yaml
// matches the built-in defaults).
struct ReadVisitor {
  YamlReader r;
  ReadVisitor child(const char* key) { return {r.child(key)}; }
  void number(const char* key, double& v, Range range = Range::any()) { r.number(key, &v, range); }
  void integer(const char* key, int& v, IntRange range) { r.integer(key, &v, range); }
  void integerList(const char* key, std::vector<int>& v, IntRange range) {
    r.integerList(key, &v, range);
  }
  void u64(const char* key, std::uint64_t& v) { r.unsignedInteger(key, &v); }
  void u32(const char* key, std::uint32_t& v) {
    std::uint64_t x = v;
    r.unsignedInteger(key, &x);
    if (x > 0xFFFFFFFFull) r.fail(key, "must fit in 32 bits");
    v = static_cast<std::uint32_t>(x);
  }
  void boolean(const char* key, bool& v) { r.boolean(key, &v); }
  void text(const char* key, std::string& v) { r.text(key, &v); }
  void vec3(const char* key, Eigen::Vector3d& v, Range range = Range::any()) {
    r.vector3(key, &v, range);
  }
  template <class E>
  void enumeration(const char* key, E& v, std::initializer_list<std::pair<const char*, E>> names) {
    r.enumeration(key, &v, names);
  }
};

struct WriteVisitor {
  YAML::Node node;
  WriteVisitor child(const char* key) {
    YAML::Node c = node[key];
    if (!c.IsMap()) c = YAML::Node(YAML::NodeType::Map);
    node[key] = c;
    return {c};
  }
  void number(const char* key, double& v, Range = {}) { node[key] = formatLimit(v); }
  void integer(const char* key, int& v, IntRange) { node[key] = v; }
  void integerList(const char* key, std::vector<int>& v, IntRange) {
    YAML::Node list(YAML::NodeType::Sequence);
    for (int x : v) list.push_back(x);
    list.SetStyle(YAML::EmitterStyle::Flow);
    node[key] = list;
  }
  void u64(const char* key, std::uint64_t& v) { node[key] = v; }
  void u32(const char* key, std::uint32_t& v) { node[key] = v; }
  void boolean(const char* key, bool& v) { node[key] = v; }
  void text(const char* key, std::string& v) { node[key] = v; }
  void vec3(const char* key, Eigen::Vector3d& v, Range = {}) {
    YAML::Node list(YAML::NodeType::Sequence);
    for (int i = 0; i < 3; ++i) list.push_back(formatLimit(v[i]));
    list.SetStyle(YAML::EmitterStyle::Flow);
    node[key] = list;
  }
  template <class E>
  void enumeration(const char* key, E& v, std::initializer_list<std::pair<const char*, E>> names) {
    for (const auto& [n, e] : names)
      if (e == v) node[key] = std::string(n);
  }
};

// The YAML layout of AgentConfig (docs/config.md); the fields and their ranges are the
// modules' visitFields() lists.
template <class V>
void visitAgent(V v, AgentConfig& c) {
  {
    auto cam = v.child("camera");
    visitFields(cam, c.camera);
  }
  {
    auto pat = v.child("pattern");
    pat.text("file", c.pattern_file);
    visitFields(pat, c.estimator.placement);
  }
  {
    auto mount = v.child("mount");
    visitFields(mount, c.estimator.mount);
  }
  {
    auto est = v.child("estimator");
    visitFields(est, c.estimator);
  }
  {
    auto f = v.child("filter");
    visitFields(f, c.filter);
  }
  {
    auto control = v.child("control");
    visitFields(control, c.control);
  }
  {
    auto flight = v.child("flight");
    visitFields(flight, c.flight);
    auto e = flight.child("envelope");
    e.boolean("enabled", c.envelope_enabled);
    visitFields(e, c.envelope);
  }
  {
    auto veh = v.child("vehicle");
    veh.text("type", c.vehicle);
    auto m = veh.child("mavlink");
    visitFields(m, c.mavlink);
  }
  {
    auto a = v.child("agent");
    a.enumeration("clock", c.clock,
                  {{"lockstep", ClockMode::kLockstep}, {"realtime", ClockMode::kRealtime}});
    auto rt = a.child("realtime");
    visitFields(rt, c.realtime);
  }
  {
    auto s = v.child("sim");
    visitFields(s, c.sim);
  }
  {
    auto l = v.child("link");
    visitFields(l, c.link);
    auto vol = l.child("flight_volume");
    vol.number("x_min_m", c.setpoint_volume.x_min_m);
    vol.number("x_max_m", c.setpoint_volume.x_max_m);
    vol.number("y_min_m", c.setpoint_volume.y_min_m);
    vol.number("y_max_m", c.setpoint_volume.y_max_m);
    vol.number("z_min_m", c.setpoint_volume.z_min_m);
    vol.number("z_max_m", c.setpoint_volume.z_max_m);
  }
}

// Lists every numeric key with its range, for configRanges().
struct RangeListVisitor {
  std::string prefix;
  std::vector<ConfigKeyRange>* out;
  RangeListVisitor child(const char* key) { return {prefix + key + ".", out}; }
  void number(const char* key, double&, Range range = Range::any()) {
    out->push_back({prefix + key, range, false, false});
  }
  void integer(const char* key, int&, IntRange range) {
    out->push_back({prefix + key,
                    Range::closed(static_cast<double>(range.lo), static_cast<double>(range.hi)),
                    true, false});
  }
  void vec3(const char* key, Eigen::Vector3d&, Range range = Range::any()) {
    out->push_back({prefix + key, range, false, true});
  }
  void integerList(const char* key, std::vector<int>&, IntRange range) {
    out->push_back({prefix + key,
                    Range::closed(static_cast<double>(range.lo), static_cast<double>(range.hi)),
                    true, true});
  }
  void u64(const char*, std::uint64_t&) {}
  void u32(const char*, std::uint32_t&) {}
  void boolean(const char*, bool&) {}
  void text(const char*, std::string&) {}
  template <class E>
  void enumeration(const char*, E&, std::initializer_list<std::pair<const char*, E>>) {}
};

}  // namespace

std::vector<ConfigKeyRange> configRanges() {
  std::vector<ConfigKeyRange> out;
  AgentConfig c;
  visitAgent(RangeListVisitor{"", &out}, c);
  return out;
}

std::optional<HostPort> parseListenAddress(const std::string& listen) {
  return parseHostPort(listen, {.allow_port_zero = true});
}

std::optional<std::string> RealtimeOptions::validate() const {
  if (auto e = checkRanges(*this)) return e;
  for (std::size_t i = 0; i < cpus.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (cpus[i] == cpus[k]) return "cpus: CPU " + std::to_string(cpus[i]) + " listed twice";
  return std::nullopt;
}

std::optional<std::string> LinkOptions::validate() const {
  if (auto e = checkRanges(*this)) return "link." + *e;
  if (!parseListenAddress(listen)) return "link.listen: expected HOST:PORT, not '" + listen + "'";
  if (!(thumbnail_rate_hz <= bounds.thumbnail_rate_max_hz))
    return "link.thumbnail_rate_hz: must be <= " + formatLimit(bounds.thumbnail_rate_max_hz);
  if (thumbnail_width_px > bounds.thumbnail_width_max_px)
    return "link.thumbnail_width_px: must be <= " + std::to_string(bounds.thumbnail_width_max_px);
  if (thumbnail_height_px > bounds.thumbnail_height_max_px)
    return "link.thumbnail_height_px: must be <= " + std::to_string(bounds.thumbnail_height_max_px);
  return bounds.validate();
}

std::string dumpAgentConfig(const AgentConfig& config) {
  AgentConfig copy = config;
  YAML::Node root(YAML::NodeType::Map);
  visitAgent(WriteVisitor{root}, copy);
  YAML::Node resolved(YAML::NodeType::Map);
  const CameraModel& m = config.camera_model;
  YAML::Node cam(YAML::NodeType::Map);
  cam["width_px"] = m.width_px;
  cam["height_px"] = m.height_px;
  cam["fx_px"] = m.fx_px;
  cam["fy_px"] = m.fy_px;
  cam["cx_px"] = m.cx_px;
  cam["cy_px"] = m.cy_px;
  YAML::Node dist(YAML::NodeType::Sequence);
  for (int i = 0; i < m.num_distortion; ++i)
    dist.push_back(m.distortion[static_cast<std::size_t>(i)]);
  cam["distortion"] = dist;
  resolved["camera"] = cam;
  YAML::Node pat(YAML::NodeType::Map);
  pat["ball_diameter_m"] = config.pattern.ball_diameter_m;
  YAML::Node markers(YAML::NodeType::Map);
  for (int i = 0; i < 4; ++i) {
    YAML::Node p(YAML::NodeType::Sequence);
    for (int k = 0; k < 3; ++k)
      p.push_back(config.pattern.markers_m[static_cast<std::size_t>(i)][k]);
    p.SetStyle(YAML::EmitterStyle::Flow);
    markers[kMarkerNames[static_cast<std::size_t>(i)]] = p;
  }
  pat["markers"] = markers;
  resolved["pattern"] = pat;
  root["resolved"] = resolved;
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

std::string defaultConfigPath() {
  return resourceDir() + "/config/default.yaml";
}

std::optional<std::string> AgentConfig::validate() const {
  if (auto e = AgentCoreConfig::validate()) return e;
  if (camera.source != "sim" && camera.source.rfind("v4l2:", 0) != 0 &&
      camera.source.rfind("gstreamer:", 0) != 0 && camera.source.rfind("video:", 0) != 0 &&
      camera.source.rfind("images:", 0) != 0)
    return "camera.source: expected sim, v4l2:DEVICE, gstreamer:PIPELINE, video:FILE or "
           "images:DIR, not '" +
           camera.source + "'";
  if (camera.source.rfind("v4l2:", 0) != 0) {
    for (const auto& [key, value] :
         {std::pair{"exposure_us", camera.exposure_us}, std::pair{"gain", camera.gain},
          std::pair{"white_balance_k", camera.white_balance_k}})
      if (value != 0.0)
        return std::string("camera.") + key + ": only for v4l2 sources (0 for '" + camera.source +
               "')";
  }
  if (vehicle != "sim" && vehicle != "none" && vehicle != "mavlink")
    return "vehicle.type: expected sim, none or mavlink, not '" + vehicle + "'";
  if (vehicle == "sim" && camera.source != "sim")
    return "vehicle.type: the simulated vehicle needs camera.source sim";
  if (auto e = mavlink.validate()) return "vehicle.mavlink." + *e;
  if (auto e = sim.validate(camera.rate_hz)) return e;
  if (auto e = link.validate()) return e;
  if (auto e = realtime.validate()) return "agent.realtime." + *e;
  return commandBounds().validate();
}

Result<AgentConfig> loadAgentConfig(const std::string& path,
                                    const std::vector<std::string>& overrides,
                                    const std::vector<std::string>& origins) {
  using R = Result<AgentConfig>;
  YAML::Node root(YAML::NodeType::Map);
  const std::string file = path.empty() ? "(defaults)" : path;
  if (!path.empty()) {
    auto loaded = loadYamlFile(path);
    if (!loaded) return R::failure(loaded.error());
    root = loaded.value();
  }
  // What dumpAgentConfig() adds for ground stations, not configuration.
  if (root.IsMap() && root["resolved"]) root.remove("resolved");
  // The short form "vehicle: sim" is vehicle.type.
  if (root.IsMap() && root["vehicle"] && root["vehicle"].IsScalar()) {
    YAML::Node section(YAML::NodeType::Map);
    section["type"] = root["vehicle"].Scalar();
    root["vehicle"] = section;
  }
  YamlReader r(root, "", file);
  for (std::size_t i = 0; i < overrides.size(); ++i) {
    std::string o = overrides[i];
    if (o.rfind("vehicle=", 0) == 0) o = "vehicle.type=" + o.substr(8);
    const std::string origin = i < origins.size() ? origins[i] : "--set " + o;
    if (auto e = applyOverride(root, o)) return R::failure(*e);
    r.setOrigin(o.substr(0, o.find('=')), origin);
  }

  AgentConfig c;
  visitAgent(ReadVisitor{r}, c);
  r.finish();
  if (!r.ok()) return R::failure(r.error());

  if (!c.camera.calibration_file.empty()) {
    auto cam = loadCameraFile(c.camera.calibration_file);
    if (!cam) return R::failure(cam.error());
    c.camera_model = cam.value();
  }
  auto pattern = loadPatternFile(c.pattern_file.empty() ? defaultPatternPath() : c.pattern_file);
  if (!pattern) return R::failure(pattern.error());
  c.pattern = pattern.value();
  // validate() names the full key first ("flight.max_dt_s: ..."): blame where it was set.
  if (auto e = c.validate()) return R::failure(r.originOf(e->substr(0, e->find(':'))) + ": " + *e);
  return c;
}

}  // namespace pingpose::agent
