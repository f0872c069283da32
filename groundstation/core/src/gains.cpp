#include "pingpose/gs/gains.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace pingpose::gs {

namespace {

constexpr const char* kKeys[] = {"kp", "ki", "kd", "output_min", "output_max", "integral_limit"};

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
  os << "# pingpose-gs gain preset: the four PID loops (PROTOCOL.md 5.5 for units)\n";
  for (int a = 0; a < protocol::kAxisCount; ++a) {
    AxisGains g = gains.axes[a];
    os << protocol::toString(static_cast<protocol::Axis>(a)) << ":\n";
    for (int k = 0; k < 6; ++k) os << "  " << kKeys[k] << ": " << *field(g, k) << "\n";
  }
  return os.str();
}

Result<GainSet> gainsFromPresetYaml(const std::string& yaml) {
  GainSet out;
  try {
    const YAML::Node root = YAML::Load(yaml);
    if (!root.IsMap()) return Result<GainSet>::failure("gain preset: expected a mapping");
    for (const auto& kv : root) {
      const std::string key = kv.first.as<std::string>();
      if (!protocol::axisFromString(key))
        return Result<GainSet>::failure("gain preset: unknown key '" + key + "'");
    }
    for (int a = 0; a < protocol::kAxisCount; ++a) {
      const std::string name = protocol::toString(static_cast<protocol::Axis>(a));
      const YAML::Node n = root[name];
      if (!n || !n.IsMap()) return Result<GainSet>::failure("gain preset: missing " + name);
      std::set<std::string> known(std::begin(kKeys), std::end(kKeys));
      for (const auto& kv : n) {
        const std::string key = kv.first.as<std::string>();
        if (!known.count(key))
          return Result<GainSet>::failure("gain preset: unknown key '" + name + "." + key + "'");
      }
      for (int k = 0; k < 6; ++k) {
        if (!n[kKeys[k]])
          return Result<GainSet>::failure("gain preset: missing " + name + "." + kKeys[k]);
        try {
          *field(out.axes[a], k) = n[kKeys[k]].as<double>();
        } catch (const YAML::Exception&) {
          return Result<GainSet>::failure("gain preset: " + name + "." + kKeys[k] +
                                          ": not a number");
        }
      }
    }
  } catch (const YAML::Exception& e) {
    return Result<GainSet>::failure(std::string("gain preset: ") + e.what());
  }
  if (auto e = out.validate()) return Result<GainSet>::failure("gain preset: " + *e);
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

Result<GainSet> loadGainPreset(const std::string& path) {
  std::ifstream f(path);
  if (!f) return Result<GainSet>::failure(path + ": cannot be read");
  std::ostringstream ss;
  ss << f.rdbuf();
  auto r = gainsFromPresetYaml(ss.str());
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
