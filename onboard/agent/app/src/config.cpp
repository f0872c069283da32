#include "pingpose/agent/config.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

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

// Lists every key with its type, range and default, for configSchema().
struct SchemaVisitor {
  std::string prefix;
  std::vector<ConfigKeySchema>* out;
  SchemaVisitor child(const char* key) { return {prefix + key + ".", out}; }
  ConfigKeySchema& add(const char* key, const char* type, std::string value) {
    ConfigKeySchema s;
    s.key = prefix + key;
    s.type = type;
    s.default_value = std::move(value);
    out->push_back(std::move(s));
    return out->back();
  }
  static Range ofInts(IntRange r) {
    return Range::closed(static_cast<double>(r.lo), static_cast<double>(r.hi));
  }
  void number(const char* key, double& v, Range range = Range::any()) {
    add(key, "number", formatLimit(v)).range = range;
  }
  void integer(const char* key, int& v, IntRange range) {
    add(key, "integer", std::to_string(v)).range = ofInts(range);
  }
  void integerList(const char* key, std::vector<int>& v, IntRange range) {
    std::string text = "[";
    for (std::size_t i = 0; i < v.size(); ++i) text += (i ? ", " : "") + std::to_string(v[i]);
    add(key, "integer_list", text + "]").range = ofInts(range);
  }
  void u64(const char* key, std::uint64_t& v) { add(key, "unsigned", std::to_string(v)); }
  void u32(const char* key, std::uint32_t& v) { add(key, "unsigned", std::to_string(v)); }
  void boolean(const char* key, bool& v) { add(key, "boolean", v ? "true" : "false"); }
  void text(const char* key, std::string& v) {
    YAML::Emitter e;
    e << v;  // quoted when it must be ("" for an empty text)
    add(key, "text", e.c_str());
  }
  void vec3(const char* key, Eigen::Vector3d& v, Range range = Range::any()) {
    add(key, "vector3",
        "[" + formatLimit(v[0]) + ", " + formatLimit(v[1]) + ", " + formatLimit(v[2]) + "]")
        .range = range;
  }
  template <class E>
  void enumeration(const char* key, E& v, std::initializer_list<std::pair<const char*, E>> names) {
    std::string value;
    std::vector<std::string> choices;
    for (const auto& [n, e] : names) {
      choices.emplace_back(n);
      if (e == v) value = n;
    }
    add(key, "enum", value).choices = std::move(choices);
  }
};

// The unit a key's suffix names (docs/config.md), longest suffix first.
std::string unitOfSuffix(const std::string& key) {
  static const std::pair<const char*, const char*> kSuffixes[] = {
      {"_n_s_m", "N s/m"},  {"_e_per_dn", "e-/DN"},
      {"_kg_m2", "kg m^2"}, {"_rad_s2", "rad/s^2"},
      {"_rad_s", "rad/s"},  {"_m_s2", "m/s^2"},
      {"_1_s2", "1/s^2"},   {"_m_s", "m/s"},
      {"_1_s", "1/s"},      {"_deg", "deg"},
      {"_rad", "rad"},      {"_hz", "Hz"},
      {"_kg", "kg"},        {"_px", "px"},
      {"_us", "us"},        {"_kb", "KiB"},
      {"_dn", "DN"},        {"_m", "m"},
      {"_s", "s"},          {"_n", "N"},
  };
  for (const auto& [suffix, unit] : kSuffixes) {
    const std::string_view sfx(suffix);
    if (key.size() > sfx.size() && key.compare(key.size() - sfx.size(), sfx.size(), sfx) == 0)
      return unit;
  }
  return "";
}

// A PID gain's unit is its loop's (PROTOCOL.md 5.7): output per error (kp), per error times
// second (ki), per error rate (kd); the integral limit is in output units.
std::string unitOfKey(const std::string& key) {
  struct Loop {
    const char* name;
    const char *kp, *ki, *kd, *out;
  };
  static const Loop kLoops[] = {{"roll", "rad/m", "rad/(m s)", "rad s/m", "rad"},
                                {"pitch", "rad/m", "rad/(m s)", "rad s/m", "rad"},
                                {"yaw", "1/s", "1/s^2", "", "rad/s"},
                                {"thrust", "N/m", "N/(m s)", "N s/m", "N"}};
  for (const Loop& l : kLoops) {
    const std::string p = std::string("control.") + l.name + ".";
    if (key.rfind(p, 0) != 0) continue;
    const std::string leaf = key.substr(p.size());
    if (leaf == "kp") return l.kp;
    if (leaf == "ki") return l.ki;
    if (leaf == "kd") return l.kd;
    if (leaf == "integral_limit") return l.out;
  }
  return unitOfSuffix(key);
}

// The command that changes a key while the agent runs (LinkServer::handle), or "".
std::string liveCommandOf(const std::string& key) {
  for (const char* axis : {"roll", "pitch", "yaw", "thrust"})
    for (const char* leaf : {"kp", "ki", "kd", "integral_limit"})
      if (key == std::string("control.") + axis + "." + leaf) return "set_gains";
  if (key.rfind("estimator.detector.colour.", 0) == 0) return "set_colour_thresholds";
  if (key == "link.thumbnail_rate_hz" || key == "link.thumbnail_width_px" ||
      key == "link.thumbnail_height_px")
    return "set_thumbnails";
  return "";
}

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

std::map<std::string, std::string> configComments(const std::string& yaml_text) {
  std::map<std::string, std::string> out;
  std::vector<std::pair<std::size_t, std::string>> parents;  // (indent, key) of the sections
  std::istringstream in(yaml_text);
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t indent = line.find_first_not_of(' ');
    if (indent == std::string::npos || line[indent] == '#') continue;
    const std::size_t colon = line.find(':', indent);
    if (colon == std::string::npos) continue;
    const std::string key = line.substr(indent, colon - indent);
    if (key.find_first_of(" \"'[{") != std::string::npos) continue;
    while (!parents.empty() && parents.back().first >= indent) parents.pop_back();
    std::string full;
    for (const auto& p : parents) full += p.second + ".";
    full += key;
    // A comment starts at " #" outside quotes (no key's value here holds one).
    std::string comment;
    bool quoted = false;
    for (std::size_t i = colon + 1; i < line.size(); ++i) {
      if (line[i] == '"') quoted = !quoted;
      if (!quoted && line[i] == '#' && line[i - 1] == ' ') {
        comment = line.substr(line.find_first_not_of(' ', i + 1) == std::string::npos
                                  ? line.size()
                                  : line.find_first_not_of(' ', i + 1));
        break;
      }
    }
    if (!comment.empty()) out[full] = comment;
    parents.emplace_back(indent, key);
  }
  return out;
}

std::vector<ConfigKeySchema> configSchema(const std::string& documented_yaml) {
  std::vector<ConfigKeySchema> out;
  AgentConfig c;
  visitAgent(SchemaVisitor{"", &out}, c);
  const auto comments = configComments(documented_yaml);
  for (ConfigKeySchema& k : out) {
    k.unit = unitOfKey(k.key);
    k.live = liveCommandOf(k.key);
    if (auto it = comments.find(k.key); it != comments.end()) k.description = it->second;
  }
  return out;
}

Result<std::vector<ConfigKeySchema>> loadConfigSchema() {
  const std::string path = defaultConfigPath();
  std::ifstream f(path);
  if (!f) return Result<std::vector<ConfigKeySchema>>::failure(path + ": cannot be read");
  std::ostringstream text;
  text << f.rdbuf();
  return configSchema(text.str());
}

namespace {

// One key of the schema as one line of the keys list: "  - {key: ..., type: ...}".
std::string schemaLine(const ConfigKeySchema& k) {
  YAML::Emitter out;
  out << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "key" << YAML::Value << k.key;
  out << YAML::Key << "type" << YAML::Value << k.type;
  if (!k.unit.empty()) out << YAML::Key << "unit" << YAML::Value << k.unit;
  if (k.range) {
    if (std::isfinite(k.range->lo))
      out << YAML::Key << "min" << YAML::Value << formatLimit(k.range->lo);
    if (std::isfinite(k.range->hi))
      out << YAML::Key << "max" << YAML::Value << formatLimit(k.range->hi);
    if (k.range->lo_open) out << YAML::Key << "min_open" << YAML::Value << true;
    if (k.range->hi_open) out << YAML::Key << "max_open" << YAML::Value << true;
    const bool whole = k.type == "integer" || k.type == "integer_list";
    out << YAML::Key << "range" << YAML::Value
        << (whole
                ? IntRange{static_cast<long long>(k.range->lo), static_cast<long long>(k.range->hi)}
                      .describe()
                : k.range->describe());
  }
  if (!k.choices.empty()) {
    out << YAML::Key << "choices" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const auto& ch : k.choices) out << ch;
    out << YAML::EndSeq;
  }
  out << YAML::Key << "default" << YAML::Value << k.default_value;
  if (!k.live.empty()) out << YAML::Key << "live" << YAML::Value << k.live;
  out << YAML::Key << "description" << YAML::Value << k.description;
  out << YAML::EndMap;
  return std::string("  - ") + out.c_str() + "\n";
}

}  // namespace

std::string configSchemaYaml(const std::vector<ConfigKeySchema>& schema) {
  std::string out = "schema_version: 1\nkeys:\n";
  for (const ConfigKeySchema& k : schema) out += schemaLine(k);
  return out;
}

std::vector<std::string> configSchemaPages(const std::vector<ConfigKeySchema>& schema,
                                           std::size_t max_bytes) {
  std::vector<std::string> bodies(1);
  for (const ConfigKeySchema& k : schema) {
    const std::string line = schemaLine(k);
    // A page holds at least one key, however long its line.
    if (!bodies.back().empty() && bodies.back().size() + line.size() > max_bytes)
      bodies.emplace_back();
    bodies.back() += line;
  }
  std::vector<std::string> pages;
  for (std::size_t i = 0; i < bodies.size(); ++i)
    pages.push_back("schema_version: 1\npage: " + std::to_string(i) +
                    "\npages: " + std::to_string(bodies.size()) + "\nkeys:\n" + bodies[i]);
  return pages;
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
