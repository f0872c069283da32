#include "pingpose/gs/gains.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace pingpose::gs {

namespace {

double* field(AxisGains& g, int k) {
  switch (k) {
    case 0:
      return &g.kp;
    case 1:
      return &g.ki;
    case 2:
      return &g.kd;
    case 3:
      return &g.output_min;
    case 4:
      return &g.output_max;
    default:
      return &g.integral_limit;
  }
}

}  // namespace

std::optional<std::string> AxisGains::validate() const {
  for (const auto& [name, v] : {std::pair{"kp", kp}, std::pair{"ki", ki}, std::pair{"kd", kd},
                                std::pair{"integral_limit", integral_limit}}) {
    if (!std::isfinite(v)) return std::string(name) + ": must be finite";
    if (v < 0) return std::string(name) + ": must be >= 0";
  }
  if (!std::isfinite(output_min) || !std::isfinite(output_max))
    return std::string("output_min/output_max: must be finite");
  if (!(output_min < output_max)) return std::string("output_min: must be below output_max");
  return std::nullopt;
}

std::optional<std::string> GainSet::validate() const {
  for (int a = 0; a < protocol::kAxisCount; ++a)
    if (auto e = axes[a].validate())
      return std::string(protocol::toString(static_cast<protocol::Axis>(a))) + "." + *e;
  return std::nullopt;
}

Result<GainSet> gainsFromAgentConfig(const std::string& yaml) {
  GainSet out;
  try {
    const YAML::Node root = YAML::Load(yaml);
    const YAML::Node control = root["control"];
    if (!control || !control.IsMap())
      return Result<GainSet>::failure("agent configuration: no control section");
    auto num = [&](const char* key, double fallback) {
      return control[key] ? control[key].as<double>() : fallback;
    };
    const double max_tilt = num("max_tilt_rad", 0.35);
    const double max_yaw_rate = num("max_yaw_rate_rad_s", 1.0);
    const double hover = num("mass_kg", 0.57) * num("gravity_m_s2", 9.81);
    const double thrust_min = num("thrust_min_n", 1.0) - hover;
    const double thrust_max = num("thrust_max_n", 11.0) - hover;
    for (int a = 0; a < protocol::kAxisCount; ++a) {
      const auto axis = static_cast<protocol::Axis>(a);
      const char* name = protocol::toString(axis);
      const YAML::Node n = control[name];
      if (!n || !n.IsMap())
        return Result<GainSet>::failure(std::string("agent configuration: no control.") + name);
      AxisGains& g = out.axes[a];
      g.kp = n["kp"].as<double>(0.0);
      g.ki = n["ki"].as<double>(0.0);
      g.kd = n["kd"].as<double>(0.0);
      g.integral_limit = n["integral_limit"].as<double>(0.0);
      switch (axis) {
        case protocol::Axis::kRoll:
        case protocol::Axis::kPitch:
          g.output_min = -max_tilt;
          g.output_max = max_tilt;
          break;
        case protocol::Axis::kYaw:
          g.output_min = -max_yaw_rate;
          g.output_max = max_yaw_rate;
          break;
        case protocol::Axis::kThrust:
          g.output_min = thrust_min;
          g.output_max = thrust_max;
          break;
      }
    }
  } catch (const YAML::Exception& e) {
    return Result<GainSet>::failure(std::string("agent configuration: ") + e.what());
  }
  if (auto e = out.validate())
    return Result<GainSet>::failure("agent configuration: control." + *e);
  return out;
}

std::string gainsToPresetYaml(const GainSet& gains) {
  std::ostringstream os;
  os.precision(9);
  os << "# pingpose-gs gain preset (PROTOCOL.md 5.5 for units); also a partial agent\n"
        "# configuration: pingpose-agent --config THIS_FILE\n"
        "control:\n";
  for (int a = 0; a < protocol::kAxisCount; ++a) {
    const AxisGains& g = gains.axes[static_cast<std::size_t>(a)];
    os << "  " << protocol::toString(static_cast<protocol::Axis>(a)) << ":\n"
       << "    kp: " << g.kp << "\n"
       << "    ki: " << g.ki << "\n"
       << "    kd: " << g.kd << "\n"
       << "    integral_limit: " << g.integral_limit << "\n";
  }
  return os.str();
}

namespace {

using GainsResult = Result<GainSet>;

// Every key of node must be in known; the message names the first one that is not.
std::optional<std::string> unknownKey(const YAML::Node& node, const std::set<std::string>& known,
                                      const std::string& prefix) {
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    if (!known.count(key)) return "gain preset: unknown key '" + prefix + key + "'";
  }
  return std::nullopt;
}

// The axes of either layout: each names its keys (aliases: an old name of the same field,
// read on load only).
struct KeySpec {
  const char* name;
  int field;  // index for field()
  const char* alias = nullptr;
};

GainsResult readAxes(const YAML::Node& axes, const std::string& prefix,
                     std::initializer_list<KeySpec> keys, GainSet out) {
  std::set<std::string> axis_names;
  for (int a = 0; a < protocol::kAxisCount; ++a)
    axis_names.insert(protocol::toString(static_cast<protocol::Axis>(a)));
  if (auto e = unknownKey(axes, axis_names, prefix)) return GainsResult::failure(*e);
  std::set<std::string> known;
  for (const KeySpec& k : keys) {
    known.insert(k.name);
    if (k.alias) known.insert(k.alias);
  }
  for (int a = 0; a < protocol::kAxisCount; ++a) {
    const std::string name = prefix + protocol::toString(static_cast<protocol::Axis>(a));
    const YAML::Node n = axes[protocol::toString(static_cast<protocol::Axis>(a))];
    if (!n || !n.IsMap()) return GainsResult::failure("gain preset: missing " + name);
    if (auto e = unknownKey(n, known, name + ".")) return GainsResult::failure(*e);
    for (const KeySpec& k : keys) {
      const char* key = k.name;
      if (!n[k.name] && k.alias && n[k.alias]) key = k.alias;
      if (n[k.name] && k.alias && n[k.alias])
        return GainsResult::failure("gain preset: " + name + ": both " + k.name + " and " +
                                    k.alias);
      if (!n[key]) return GainsResult::failure("gain preset: missing " + name + "." + k.name);
      try {
        *field(out.axes[static_cast<std::size_t>(a)], k.field) = n[key].as<double>();
      } catch (const YAML::Exception&) {
        return GainsResult::failure("gain preset: " + name + "." + key + ": not a number");
      }
    }
  }
  return out;
}

}  // namespace

Result<GainSet> gainsFromPresetYaml(const std::string& yaml, const GainSet& base) {
  GainsResult out = GainsResult::failure("gain preset: empty");
  try {
    const YAML::Node root = YAML::Load(yaml);
    if (!root.IsMap()) return GainsResult::failure("gain preset: expected a mapping");
    if (root["control"]) {
      // The agent's layout: control.<axis>.{kp, ki, kd, integral_limit}.
      if (auto e = unknownKey(root, {"control"}, "")) return GainsResult::failure(*e);
      if (!root["control"].IsMap())
        return GainsResult::failure("gain preset: control: expected a mapping");
      out = readAxes(root["control"], "control.",
                     {{"kp", 0}, {"ki", 1}, {"kd", 2}, {"integral_limit", 5}}, base);
    } else {
      // The old layout: <axis>.{kp, ki, kd, output_min, output_max, integrator_limit}.
      out = readAxes(root, "",
                     {{"kp", 0},
                      {"ki", 1},
                      {"kd", 2},
                      {"output_min", 3},
                      {"output_max", 4},
                      {"integrator_limit", 5, "integral_limit"}},
                     base);
    }
  } catch (const YAML::Exception& e) {
    return GainsResult::failure(std::string("gain preset: ") + e.what());
  }
  if (!out) return out;
  if (auto e = out.value().validate()) return GainsResult::failure("gain preset: " + *e);
  return out;
}

std::optional<std::string> saveGainPreset(const std::string& path, const GainSet& gains) {
  if (auto e = gains.validate()) return path + ": " + *e;
  std::ofstream f(path);
  if (!f) return path + ": cannot be written";
  f << gainsToPresetYaml(gains);
  f.close();
  if (!f) return path + ": write failed";
  return std::nullopt;
}

Result<GainSet> loadGainPreset(const std::string& path, const GainSet& base) {
  std::ifstream f(path);
  if (!f) return Result<GainSet>::failure(path + ": cannot be read");
  std::ostringstream ss;
  ss << f.rdbuf();
  auto r = gainsFromPresetYaml(ss.str(), base);
  if (!r) return Result<GainSet>::failure(path + ": " + r.error());
  return r;
}

AxisGains scaleGains(const AxisGains& gains, double percent) {
  AxisGains out = gains;
  const double f = std::max(0.0, 1.0 + percent / 100.0);
  out.kp *= f;
  out.ki *= f;
  out.kd *= f;
  return out;
}

protocol::SetGainsCmd toCommand(protocol::Axis axis, const AxisGains& gains) {
  protocol::SetGainsCmd c;
  c.axis = axis;
  c.kp = gains.kp;
  c.ki = gains.ki;
  c.kd = gains.kd;
  c.limits_given = true;
  c.output_min = gains.output_min;
  c.output_max = gains.output_max;
  c.integral_limit = gains.integral_limit;
  return c;
}

}  // namespace pingpose::gs
