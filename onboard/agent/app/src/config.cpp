#include "pingpose/agent/config.hpp"

#include <charconv>

#include "pingpose/common/yaml_io.hpp"

namespace pingpose::agent {

namespace {

// One field list per struct, visited by a reader (YAML -> struct, with range checks and
// errors naming the key) or a writer (struct -> YAML, for get_config and for checking that
// resources/config/default.yaml matches the built-in defaults).
struct ReadVisitor {
  YamlReader r;
  ReadVisitor child(const char* key) { return {r.child(key)}; }
  void number(const char* key, double& v, double min = -1e300, double max = 1e300) {
    r.number(key, &v, min, max);
  }
  void integer(const char* key, int& v, int min, int max) { r.integer(key, &v, min, max); }
  void u64(const char* key, std::uint64_t& v) { r.unsignedInteger(key, &v); }
  void u32(const char* key, std::uint32_t& v) {
    std::uint64_t x = v;
    r.unsignedInteger(key, &x);
    if (x > 0xFFFFFFFFull) r.fail(key, "must fit in 32 bits");
    v = static_cast<std::uint32_t>(x);
  }
  void boolean(const char* key, bool& v) { r.boolean(key, &v); }
  void text(const char* key, std::string& v) { r.text(key, &v); }
  void vec3(const char* key, Eigen::Vector3d& v) { r.vector3(key, &v); }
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
  // Shortest text that reads back to the same double.
  static std::string shortest(double v) {
    char buf[64];
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, res.ptr);
  }
  void number(const char* key, double& v, double = 0, double = 0) { node[key] = shortest(v); }
  void integer(const char* key, int& v, int, int) { node[key] = v; }
  void u64(const char* key, std::uint64_t& v) { node[key] = v; }
  void u32(const char* key, std::uint32_t& v) { node[key] = v; }
  void boolean(const char* key, bool& v) { node[key] = v; }
  void text(const char* key, std::string& v) { node[key] = v; }
  void vec3(const char* key, Eigen::Vector3d& v) {
    YAML::Node list(YAML::NodeType::Sequence);
    for (int i = 0; i < 3; ++i) list.push_back(shortest(v[i]));
    list.SetStyle(YAML::EmitterStyle::Flow);
    node[key] = list;
  }
  template <class E>
  void enumeration(const char* key, E& v, std::initializer_list<std::pair<const char*, E>> names) {
    for (const auto& [n, e] : names)
      if (e == v) node[key] = std::string(n);
  }
};

template <class V>
void visitFormat(V& v, const char* key, PixelFormat& f) {
  v.enumeration(key, f,
                {{"rggb", PixelFormat::kRggb},
                 {"bggr", PixelFormat::kBggr},
                 {"grbg", PixelFormat::kGrbg},
                 {"gbrg", PixelFormat::kGbrg},
                 {"bgr", PixelFormat::kBgr}});
}

template <class V>
void visitGains(V v, PidGains& g) {
  v.number("kp", g.kp, 0.0);
  v.number("ki", g.ki, 0.0);
  v.number("kd", g.kd, 0.0);
  v.number("integral_limit", g.integral_limit, 0.0);
  v.number("derivative_cutoff_hz", g.derivative_cutoff_hz, 0.0);
}

template <class V>
void visitDetector(V v, DetectorConfig& d) {
  v.integer("grid_step_px", d.grid_step_px, 1, 64);
  auto c = v.child("colour");
  c.number("hue_min_deg", d.colour.hue_min_deg, -180.0, 360.0);
  c.number("hue_max_deg", d.colour.hue_max_deg, -180.0, 360.0);
  c.number("min_saturation", d.colour.min_saturation, 0.0, 1.0);
  c.number("min_value", d.colour.min_value, 0.0, 1.0);
  v.integer("min_region_pixels", d.min_region_pixels, 1, 1 << 24);
  v.integer("max_region_pixels", d.max_region_pixels, 1, 1 << 24);
  v.integer("min_bbox_px", d.min_bbox_px, 1, 4096);
  v.number("max_aspect_ratio", d.max_aspect_ratio, 1.0);
  v.integer("rht_iterations", d.rht_iterations, 1, 100000);
  v.number("rht_tolerance_px", d.rht_tolerance_px, 0.0);
  v.number("rht_relative_tolerance", d.rht_relative_tolerance, 0.0, 1.0);
  v.number("min_circle_support", d.min_circle_support, 0.0, 1.0);
  v.number("min_disc_area_ratio", d.min_disc_area_ratio, 0.0, 10.0);
  v.number("max_disc_area_ratio", d.max_disc_area_ratio, 0.0, 10.0);
  v.number("max_bbox_fill", d.max_bbox_fill, 0.0, 1.0);
  v.enumeration("centre_method", d.centre_method,
                {{"subpixel", CentreMethod::kSubpixel}, {"bbox", CentreMethod::kBoundingBox}});
  v.integer("max_regions", d.max_regions, 1, 100000);
  v.u64("seed", d.seed);
}

template <class V>
void visitPose(V v, PoseConfig& p) {
  v.enumeration("root_policy", p.root_policy,
                {{"robust", RootPolicy::kRobust}, {"paper", RootPolicy::kPaper}});
  v.boolean("refine", p.refine);
  v.integer("refine_iterations", p.refine_iterations, 0, 100);
  v.number("sigma_px", p.sigma_px, 1e-6);
  v.boolean("try_other_assignments", p.try_other_assignments);
  v.number("reassign_above_px", p.reassign_above_px, 0.0);
}

template <class V>
void visitControl(V v, PositionControllerConfig& c) {
  visitGains(v.child("roll"), c.roll);
  visitGains(v.child("pitch"), c.pitch);
  visitGains(v.child("yaw"), c.yaw);
  visitGains(v.child("thrust"), c.thrust);
  v.number("mass_kg", c.mass_kg, 1e-3);
  v.number("gravity_m_s2", c.gravity_m_s2, 0.0);
  v.number("max_tilt_rad", c.max_tilt_rad, 0.0, 1.5);
  v.number("max_yaw_rate_rad_s", c.max_yaw_rate_rad_s, 0.0);
  v.number("thrust_min_n", c.thrust_min_n, 0.0);
  v.number("thrust_max_n", c.thrust_max_n, 0.0);
  v.number("min_tilt_compensation_cos", c.min_tilt_compensation_cos, 0.0, 1.0);
}

template <class V>
void visitFlight(V v, FlightManagerConfig& f) {
  v.number("min_confidence", f.min_confidence, 0.0, 1.0);
  v.number("pose_timeout_s", f.pose_timeout_s, 0.0);
  v.number("pose_coast_s", f.pose_coast_s, 0.0);
  v.number("pose_recover_s", f.pose_recover_s, 0.0);
  v.number("link_timeout_s", f.link_timeout_s, 0.0);
  v.number("link_hold_s", f.link_hold_s, 0.0);
  v.number("takeoff_rate_m_s", f.takeoff_rate_m_s, 0.0);
  v.number("landing_rate_m_s", f.landing_rate_m_s, 0.0);
  v.number("setpoint_speed_xy_m_s", f.setpoint_speed_xy_m_s, 0.0);
  v.number("setpoint_yaw_rate_rad_s", f.setpoint_yaw_rate_rad_s, 0.0);
  v.boolean("yaw_towards_pattern", f.yaw_towards_pattern);
  v.number("takeoff_tolerance_m", f.takeoff_tolerance_m, 0.0);
  v.number("takeoff_timeout_s", f.takeoff_timeout_s, 0.0);
  v.number("airborne_height_m", f.airborne_height_m, 0.0);
  v.number("min_takeoff_height_m", f.min_takeoff_height_m, 0.0);
  v.number("max_height_m", f.max_height_m, 0.0);
  v.number("idle_thrust_n", f.idle_thrust_n, 0.0);
  v.number("landing_push_below_m", f.landing_push_below_m, 0.0);
  v.number("touchdown_height_margin_m", f.touchdown_height_margin_m, 0.0);
  v.number("touchdown_speed_m_s", f.touchdown_speed_m_s, 0.0);
  v.number("touchdown_time_s", f.touchdown_time_s, 0.0);
  v.number("velocity_filter_hz", f.velocity_filter_hz, 0.0);
  v.number("failsafe_touchdown_speed_m_s", f.failsafe_touchdown_speed_m_s, 0.0);
  v.number("failsafe_descent_speed_m_s", f.failsafe_descent_speed_m_s, 1e-3);
  v.number("failsafe_descent_gain_1_s", f.failsafe_descent_gain_1_s, 0.0);
  v.number("trim_filter_tau_s", f.trim_filter_tau_s, 0.0);
  v.number("failsafe_min_descent_accel_m_s2", f.failsafe_min_descent_accel_m_s2, 0.0);
  v.number("failsafe_time_margin", f.failsafe_time_margin, 0.0);
  v.number("failsafe_max_descent_s", f.failsafe_max_descent_s, 0.0);
  v.number("nominal_dt_s", f.nominal_dt_s, 1e-6);
  v.number("max_dt_s", f.max_dt_s, 1e-6);
}

template <class V>
void visitVehicle(V v, sim::QuadrotorParams& q) {
  v.number("mass_kg", q.mass_kg, 1e-3);
  v.vec3("inertia_kg_m2", q.inertia_kg_m2);
  v.number("gravity_m_s2", q.gravity_m_s2, 0.0);
  v.number("arm_length_m", q.arm_length_m, 1e-3);
  v.number("yaw_torque_per_thrust_m", q.yaw_torque_per_thrust_m, 0.0);
  v.number("thrust_to_weight", q.thrust_to_weight, 1.0);
  v.number("motor_tau_up_s", q.motor_tau_up_s, 0.0);
  v.number("motor_tau_down_s", q.motor_tau_down_s, 0.0);
  v.vec3("drag_body_n_s_m", q.drag_body_n_s_m);
  v.number("attitude_kp_1_s2", q.attitude_kp_1_s2, 0.0);
  v.number("attitude_kd_1_s", q.attitude_kd_1_s, 0.0);
  v.number("yaw_rate_k_1_s", q.yaw_rate_k_1_s, 0.0);
  v.number("max_angle_command_rad", q.max_angle_command_rad, 0.0, 1.5);
  v.number("gear_height_m", q.gear_height_m, 0.0);
  v.number("crash_touchdown_speed_m_s", q.crash_touchdown_speed_m_s, 0.0);
  v.number("crash_tilt_rad", q.crash_tilt_rad, 0.0, 3.2);
  v.number("integration_rate_hz", q.integration_rate_hz, 1.0);
}

template <class V>
void visitWind(V v, sim::WindParams& w) {
  v.vec3("mean_world_m_s", w.mean_world_m_s);
  v.vec3("turbulence_sigma_m_s", w.turbulence_sigma_m_s);
  v.number("turbulence_tau_s", w.turbulence_tau_s, 1e-6);
  v.number("gust_rate_hz", w.gust_rate_hz, 0.0);
  v.number("gust_max_m_s", w.gust_max_m_s, 0.0);
  v.number("gust_min_duration_s", w.gust_min_duration_s, 0.0);
  v.number("gust_max_duration_s", w.gust_max_duration_s, 0.0);
  v.boolean("gust_horizontal_only", w.gust_horizontal_only);
}

template <class V>
void visitRender(V v, sim::RenderConfig& c) {
  visitFormat(v, "format", c.format);
  v.vec3("ball_bgr", c.ball_bgr);
  v.vec3("board_bgr", c.board_bgr);
  v.number("board_margin_m", c.board_margin_m, 0.0);
  v.vec3("light_dir_pattern", c.light_dir_pattern);
  v.number("ambient", c.ambient, 0.0);
  v.number("diffuse", c.diffuse, 0.0);
  v.number("exposure_scale", c.exposure_scale, 0.0);
  v.boolean("background", c.background);
  v.u32("background_seed", c.background_seed);
  v.number("wall_distance_m", c.wall_distance_m, 0.0);
  v.number("floor_distance_m", c.floor_distance_m, 0.0);
  v.integer("motion_blur_samples", c.motion_blur_samples, 1, 64);
  v.integer("edge_supersampling", c.edge_supersampling, 1, 8);
  v.boolean("noise", c.noise);
  v.number("read_noise_dn", c.read_noise_dn, 0.0);
  v.number("shot_noise_gain_e_per_dn", c.shot_noise_gain_e_per_dn, 1e-6);
}

template <class V>
void visitAgent(V v, AgentConfig& c) {
  {
    auto cam = v.child("camera");
    cam.text("calibration_file", c.camera.calibration_file);
    cam.text("source", c.camera.source);
    visitFormat(cam, "format", c.camera.format);
    cam.number("rate_hz", c.camera.rate_hz, 1e-3, 1000.0);
    cam.number("spin_wait_us", c.camera.spin_wait_us, 0.0, 10000.0);
  }
  {
    auto pat = v.child("pattern");
    pat.text("file", c.pattern_file);
    pat.vec3("origin_world_m", c.estimator.placement.origin_world_m);
  }
  {
    auto mount = v.child("mount");
    mount.vec3("position_body_m", c.estimator.mount.position_body_m);
    mount.number("tilt_up_rad", c.estimator.mount.tilt_up_rad, -1.5, 1.5);
  }
  {
    auto est = v.child("estimator");
    est.number("min_confidence", c.estimator.min_confidence, 0.0, 1.0);
    visitDetector(est.child("detector"), c.estimator.detector);
    visitPose(est.child("pose"), c.estimator.pose);
  }
  {
    auto f = v.child("filter");
    f.boolean("enabled", c.filter.enabled);
    f.number("accel_noise_m_s2", c.filter.accel_noise_m_s2, 1e-6);
    f.number("yaw_accel_noise_rad_s2", c.filter.yaw_accel_noise_rad_s2, 1e-6);
    f.number("position_noise_m", c.filter.position_noise_m, 1e-9);
    f.number("yaw_noise_rad", c.filter.yaw_noise_rad, 1e-9);
    f.number("gate_sigma", c.filter.gate_sigma, 1e-3);
    f.integer("max_refused", c.filter.max_refused, 0, 1000);
    f.number("max_gap_s", c.filter.max_gap_s, 1e-3);
  }
  visitControl(v.child("control"), c.control);
  visitFlight(v.child("flight"), c.flight);
  {
    auto e = v.child("flight").child("envelope");
    e.boolean("enabled", c.envelope_enabled);
    e.number("margin_px", c.envelope.margin_px, 0.0, 1000.0);
    e.number("tilt_margin_rad", c.envelope.tilt_margin_rad, 0.0, 0.5);
    e.number("move_tilt_rad", c.envelope.move_tilt_rad, 0.0, 0.5);
    e.number("max_distance_m", c.envelope.max_distance_m, 0.0, 100.0);
    e.number("position_tolerance_m", c.envelope.position_tolerance_m, 0.0, 1.0);
    e.number("vertical_tolerance_m", c.envelope.vertical_tolerance_m, 0.0, 1.0);
    e.number("path_step_m", c.envelope.path_step_m, 1e-3, 1.0);
  }
  v.text("vehicle", c.vehicle);
  v.child("agent").enumeration(
      "clock", c.clock, {{"lockstep", ClockMode::kLockstep}, {"realtime", ClockMode::kRealtime}});
  {
    auto s = v.child("sim");
    s.u64("seed", c.sim.seed);
    s.vec3("start_position_world_m", c.sim.start_position_world_m);
    s.number("start_yaw_rad", c.sim.start_yaw_rad, -10.0, 10.0);
    s.integer("latency_frames", c.sim.latency_frames, 0, 10);
    s.number("exposure_s", c.sim.exposure_s, 0.0, 1.0);
    visitVehicle(s.child("vehicle"), c.sim.vehicle);
    visitWind(s.child("wind"), c.sim.wind);
    visitRender(s.child("render"), c.sim.render);
  }
  {
    auto l = v.child("link");
    l.text("listen", c.link.listen);
    l.text("key_file", c.link.key_file);
    l.number("thumbnail_rate_hz", c.link.thumbnail_rate_hz, 0.0, 1000.0);
    l.integer("thumbnail_width_px", c.link.thumbnail_width_px, 1, 4096);
    l.integer("thumbnail_height_px", c.link.thumbnail_height_px, 1, 4096);
    l.integer("jpeg_quality", c.link.jpeg_quality, 1, 100);
    auto vol = l.child("flight_volume");
    vol.number("x_min_m", c.setpoint_volume.x_min_m);
    vol.number("x_max_m", c.setpoint_volume.x_max_m);
    vol.number("y_min_m", c.setpoint_volume.y_min_m);
    vol.number("y_max_m", c.setpoint_volume.y_max_m);
    vol.number("z_min_m", c.setpoint_volume.z_min_m);
    vol.number("z_max_m", c.setpoint_volume.z_max_m);
    l.number("gain_max", c.link.bounds.gain_max, 0.0);
  }
}

}  // namespace

std::optional<std::pair<std::string, std::uint16_t>> parseHostPort(const std::string& s) {
  std::string host;
  std::string port;
  if (!s.empty() && s[0] == '[') {
    const auto close = s.find(']');
    if (close == std::string::npos || close + 1 >= s.size() || s[close + 1] != ':')
      return std::nullopt;
    host = s.substr(1, close - 1);
    port = s.substr(close + 2);
  } else {
    const auto colon = s.rfind(':');
    if (colon == std::string::npos) return std::nullopt;
    host = s.substr(0, colon);
    port = s.substr(colon + 1);
  }
  if (host.empty() || port.empty() || port.size() > 5) return std::nullopt;
  for (char c : port)
    if (c < '0' || c > '9') return std::nullopt;
  const long p = std::stol(port);
  if (p > 65535) return std::nullopt;
  return std::make_pair(host, static_cast<std::uint16_t>(p));
}

std::optional<std::string> LinkOptions::validate() const {
  if (!parseHostPort(listen)) return "link.listen: expected HOST:PORT, not '" + listen + "'";
  if (!(thumbnail_rate_hz >= 0 && thumbnail_rate_hz <= bounds.thumbnail_rate_max_hz))
    return std::string("link.thumbnail_rate_hz: out of range");
  if (thumbnail_width_px < 8 || thumbnail_width_px > bounds.thumbnail_width_max_px ||
      thumbnail_height_px < 8 || thumbnail_height_px > bounds.thumbnail_height_max_px)
    return std::string("link.thumbnail size: out of range");
  if (jpeg_quality < 1 || jpeg_quality > 100) return std::string("link.jpeg_quality: 1..100");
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
  if (vehicle != "sim" && vehicle != "none") return "vehicle: expected sim or none";
  if (vehicle == "sim" && camera.source != "sim")
    return "vehicle: the simulated vehicle needs camera.source sim";
  if (auto e = sim.validate(camera.rate_hz)) return e;
  if (auto e = link.validate()) return e;
  return commandBounds().validate();
}

Result<AgentConfig> loadAgentConfig(const std::string& path,
                                    const std::vector<std::string>& overrides) {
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
  for (const auto& o : overrides)
    if (auto e = applyOverride(root, o)) return R::failure(*e);

  AgentConfig c;
  YamlReader r(root, "", file);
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
  if (auto e = c.validate()) return R::failure(file + ": " + *e);
  return c;
}

}  // namespace pingpose::agent
