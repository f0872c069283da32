#include "pingpose/gs/parameters.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <sstream>
#include <tuple>

#include "pingpose/common/config_range.hpp"
#include "pingpose/gs/gains.hpp"

namespace pingpose::gs {

namespace {

// A node as one line of flow YAML.
std::string flowText(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

void flattenInto(const YAML::Node& n, const std::string& prefix,
                 std::map<std::string, std::string>& out) {
  for (const auto& kv : n) {
    const std::string key = prefix + kv.first.as<std::string>();
    if (kv.second.IsMap())
      flattenInto(kv.second, key + ".", out);
    else
      out[key] = flowText(kv.second);
  }
}

std::optional<double> parseNumber(const std::string& text) {
  try {
    const YAML::Node n = YAML::Load(text);
    if (!n.IsScalar()) return std::nullopt;
    return n.as<double>();
  } catch (const YAML::Exception&) {
    return std::nullopt;
  }
}

bool inRange(const ParamSpec& s, double v) {
  if (std::isnan(v) || !std::isfinite(v)) return false;
  if (s.min && (s.min_open ? !(v > *s.min) : !(v >= *s.min))) return false;
  if (s.max && (s.max_open ? !(v < *s.max) : !(v <= *s.max))) return false;
  return true;
}

bool isWhole(double v) {
  return std::isfinite(v) && std::floor(v) == v;
}

}  // namespace

Result<std::vector<ParamSpec>> parseSchema(const std::string& yaml) {
  using R = Result<std::vector<ParamSpec>>;
  std::vector<ParamSpec> out;
  try {
    const YAML::Node root = YAML::Load(yaml);
    if (!root.IsMap() || !root["schema_version"])
      return R::failure("configuration schema: no schema_version");
    if (root["schema_version"].as<int>() != 1)
      return R::failure("configuration schema: schema_version " + root["schema_version"].Scalar() +
                        " is not 1");
    const YAML::Node keys = root["keys"];
    if (!keys || !keys.IsSequence()) return R::failure("configuration schema: no keys list");
    for (std::size_t i = 0; i < keys.size(); ++i) {
      const YAML::Node k = keys[i];
      const std::string where = "configuration schema: keys[" + std::to_string(i) + "]";
      if (!k.IsMap() || !k["key"] || !k["type"] || !k["default"])
        return R::failure(where + ": needs key, type and default");
      ParamSpec s;
      s.key = k["key"].as<std::string>();
      s.type = k["type"].as<std::string>();
      s.unit = k["unit"].as<std::string>("");
      if (k["min"]) s.min = k["min"].as<double>();
      if (k["max"]) s.max = k["max"].as<double>();
      s.min_open = k["min_open"].as<bool>(false);
      s.max_open = k["max_open"].as<bool>(false);
      s.range = k["range"].as<std::string>("");
      if (k["choices"])
        for (const auto& c : k["choices"]) s.choices.push_back(c.as<std::string>());
      s.default_value = flowText(k["default"]);
      s.live = k["live"].as<std::string>("");
      s.description = k["description"].as<std::string>("");
      out.push_back(std::move(s));
    }
  } catch (const YAML::Exception& e) {
    return R::failure(std::string("configuration schema: ") + e.what());
  }
  return out;
}

std::optional<std::string> SchemaPages::add(const std::string& yaml) {
  auto specs = parseSchema(yaml);
  if (!specs) return specs.error();
  std::size_t page = 0, pages = 1;
  try {
    const YAML::Node root = YAML::Load(yaml);
    if (root["page"]) page = root["page"].as<std::size_t>();
    if (root["pages"]) pages = root["pages"].as<std::size_t>();
  } catch (const YAML::Exception& e) {
    return std::string("configuration schema: page: ") + e.what();
  }
  if (pages == 0 || pages > 65536 || page >= pages)
    return "configuration schema: page " + std::to_string(page) + " of " + std::to_string(pages);
  if (pages_.size() != pages) pages_.assign(pages, std::nullopt);
  pages_[page] = std::move(specs.value());
  return std::nullopt;
}

std::optional<std::uint16_t> SchemaPages::missing() const {
  if (pages_.empty()) return 0;
  for (std::size_t i = 0; i < pages_.size(); ++i)
    if (!pages_[i]) return static_cast<std::uint16_t>(i);
  return std::nullopt;
}

std::vector<ParamSpec> SchemaPages::specs() const {
  std::vector<ParamSpec> out;
  for (const auto& p : pages_)
    if (p) out.insert(out.end(), p->begin(), p->end());
  return out;
}

Result<std::map<std::string, std::string>> flattenConfig(const std::string& yaml) {
  using R = Result<std::map<std::string, std::string>>;
  std::map<std::string, std::string> out;
  try {
    YAML::Node root = YAML::Load(yaml);
    if (root.IsNull()) return out;
    if (!root.IsMap()) return R::failure("configuration: expected a mapping");
    if (root["resolved"]) root.remove("resolved");
    flattenInto(root, "", out);
  } catch (const YAML::Exception& e) {
    return R::failure(std::string("configuration: ") + e.what());
  }
  return out;
}

std::optional<std::string> checkValue(const ParamSpec& s, const std::string& text) {
  const std::string bad = s.key + ": ";
  const std::string range = s.range.empty() ? "" : s.range + ", ";
  if (s.type == "number" || s.type == "integer" || s.type == "unsigned") {
    const auto v = parseNumber(text);
    if (!v) return bad + "expected a number, not '" + text + "'";
    if (s.type != "number" && !isWhole(*v))
      return bad + "expected a whole number, not '" + text + "'";
    if (s.type == "unsigned" && *v < 0) return bad + "must be >= 0, not " + text;
    if (!inRange(s, *v)) return bad + (range.empty() ? "must be finite, " : range) + "not " + text;
    return std::nullopt;
  }
  if (s.type == "boolean") {
    if (text == "true" || text == "false") return std::nullopt;
    return bad + "expected true or false, not '" + text + "'";
  }
  if (s.type == "enum") {
    for (const auto& c : s.choices)
      if (c == text) return std::nullopt;
    std::string list;
    for (const auto& c : s.choices) list += (list.empty() ? "" : " | ") + c;
    return bad + "expected " + list + ", not '" + text + "'";
  }
  if (s.type == "vector3" || s.type == "integer_list") {
    YAML::Node n;
    try {
      n = YAML::Load(text);
    } catch (const YAML::Exception&) {
      return bad + "expected a list like [1, 2, 3], not '" + text + "'";
    }
    if (!n.IsSequence()) return bad + "expected a list like [1, 2, 3], not '" + text + "'";
    if (s.type == "vector3" && n.size() != 3)
      return bad + "expected 3 numbers, not " + std::to_string(n.size());
    for (const auto& e : n) {
      const auto v = e.IsScalar() ? parseNumber(e.Scalar()) : std::nullopt;
      if (!v || (s.type == "integer_list" && !isWhole(*v)))
        return bad + "expected numbers in the list, not '" + flowText(e) + "'";
      if (!inRange(s, *v)) return bad + "each " + range + "not " + flowText(e);
    }
    return std::nullopt;
  }
  return std::nullopt;  // text: any
}

bool sameValue(const std::string& a, const std::string& b) {
  if (a == b) return true;
  try {
    const YAML::Node x = YAML::Load(a), y = YAML::Load(b);
    // An empty value and "" are the same empty text.
    auto text = [](const YAML::Node& n) -> std::optional<std::string> {
      if (n.IsNull()) return std::string();
      if (n.IsScalar()) return n.Scalar();
      return std::nullopt;
    };
    auto same = [&](const YAML::Node& p, const YAML::Node& q) {
      const auto s = text(p), t = text(q);
      if (!s || !t) return false;
      if (*s == *t) return true;
      // Equal as f32 too: live values travel as f32 (set_gains), so the agent's copy of an
      // applied 0.45 reads back as 0.449999988.
      const auto u = parseNumber(*s), v = parseNumber(*t);
      return u && v && (*u == *v || static_cast<float>(*u) == static_cast<float>(*v));
    };
    if (x.IsSequence() && y.IsSequence()) {
      if (x.size() != y.size()) return false;
      for (std::size_t i = 0; i < x.size(); ++i)
        if (!same(x[i], y[i])) return false;
      return true;
    }
    return same(x, y);
  } catch (const YAML::Exception&) {
    return false;
  }
}

void ParameterModel::setSchema(std::vector<ParamSpec> schema) {
  specs_ = std::move(schema);
  index_.clear();
  for (std::size_t i = 0; i < specs_.size(); ++i) index_[specs_[i].key] = i;
}

std::optional<std::string> ParameterModel::setAgentConfig(const std::string& yaml) {
  auto flat = flattenConfig(yaml);
  if (!flat) return flat.error();
  agent_ = std::move(flat.value());
  for (auto it = edits_.begin(); it != edits_.end();) {
    const auto a = agent_.find(it->first);
    if (a != agent_.end() && sameValue(a->second, it->second)) {
      errors_.erase(it->first);
      it = edits_.erase(it);
    } else {
      ++it;
    }
  }
  return std::nullopt;
}

std::optional<std::size_t> ParameterModel::indexOf(const std::string& key) const {
  const auto it = index_.find(key);
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

std::string ParameterModel::agentValue(std::size_t i) const {
  const auto it = agent_.find(specs_[i].key);
  return it == agent_.end() ? std::string() : it->second;
}

bool ParameterModel::differsFromDefault(std::size_t i) const {
  return !sameValue(value(i), specs_[i].default_value);
}

std::optional<std::string> ParameterModel::edit(const std::string& key, const std::string& text) {
  const auto i = indexOf(key);
  if (!i) return key + ": not a configuration key of this agent";
  if (sameValue(text, agentValue(*i))) {
    revert(key);
    return std::nullopt;
  }
  edits_[key] = text;
  auto error = checkValue(specs_[*i], text);
  if (error)
    errors_[key] = *error;
  else
    errors_.erase(key);
  return error;
}

void ParameterModel::revert(const std::string& key) {
  edits_.erase(key);
  errors_.erase(key);
}

void ParameterModel::revertAll() {
  edits_.clear();
  errors_.clear();
}

std::optional<std::string> ParameterModel::editOf(std::size_t i) const {
  const auto it = edits_.find(specs_[i].key);
  if (it == edits_.end()) return std::nullopt;
  return it->second;
}

std::optional<std::string> ParameterModel::errorOf(std::size_t i) const {
  const auto it = errors_.find(specs_[i].key);
  if (it == errors_.end()) return std::nullopt;
  return it->second;
}

std::string ParameterModel::value(std::size_t i) const {
  if (auto e = editOf(i)) return *e;
  return agentValue(i);
}

std::vector<protocol::CommandBody> ParameterModel::liveCommands() const {
  std::vector<protocol::CommandBody> out;
  if (!errors_.empty()) return out;
  auto num = [&](const std::string& key) {
    const auto i = indexOf(key);
    return i ? parseNumber(value(*i)).value_or(0.0) : 0.0;
  };
  auto edited = [&](const std::string& prefix) {
    for (const auto& [k, v] : edits_)
      if (k.rfind(prefix, 0) == 0 && indexOf(k) && !specs_[*indexOf(k)].live.empty()) return true;
    return false;
  };
  for (int a = 0; a < protocol::kAxisCount; ++a) {
    const auto axis = static_cast<protocol::Axis>(a);
    const std::string p = std::string("control.") + protocol::toString(axis) + ".";
    if (!edited(p)) continue;
    protocol::SetGainsCmd c;
    c.axis = axis;
    c.kp = num(p + "kp");
    c.ki = num(p + "ki");
    c.kd = num(p + "kd");
    if (edits_.count(p + "integral_limit")) {
      // The limits travel together: the output limits as the controller clips them.
      std::ostringstream yaml;
      yaml << "control:\n";
      for (const char* k : {"max_tilt_rad", "max_yaw_rate_rad_s", "mass_kg", "gravity_m_s2",
                            "thrust_min_n", "thrust_max_n"})
        if (const auto i = indexOf(std::string("control.") + k))
          yaml << "  " << k << ": " << agentValue(*i) << "\n";
      for (int b = 0; b < protocol::kAxisCount; ++b)
        yaml << "  " << protocol::toString(static_cast<protocol::Axis>(b)) << ": {kp: 0}\n";
      if (auto g = gainsFromAgentConfig(yaml.str())) {
        c.limits_given = true;
        c.output_min = g.value()[axis].output_min;
        c.output_max = g.value()[axis].output_max;
        c.integral_limit = num(p + "integral_limit");
      }
    }
    out.emplace_back(c);
  }
  const std::string colour = "estimator.detector.colour.";
  if (edited(colour))
    out.emplace_back(protocol::SetColourThresholdsCmd{
        num(colour + "hue_min_deg"), num(colour + "hue_max_deg"), num(colour + "min_saturation"),
        num(colour + "min_value")});
  if (edited("link.thumbnail_")) {
    protocol::SetThumbnailsCmd t;
    t.rate_hz = num("link.thumbnail_rate_hz");
    t.width_px = static_cast<std::uint16_t>(num("link.thumbnail_width_px"));
    t.height_px = static_cast<std::uint16_t>(num("link.thumbnail_height_px"));
    out.emplace_back(t);
  }
  return out;
}

std::vector<std::string> ParameterModel::restartEdits() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : edits_)
    if (const auto i = indexOf(k); i && specs_[*i].live.empty()) out.push_back(k);
  return out;
}

Result<std::string> ParameterModel::toConfigFile(bool only_changed) const {
  if (!errors_.empty()) return Result<std::string>::failure(errors_.begin()->second);
  std::ostringstream os;
  os << "# pingpose-agent configuration written by pingpose-gs: pingpose-agent --config FILE\n"
        "# Keys not listed keep their built-in defaults (resources/config/default.yaml).\n";
  std::vector<std::string> open;  // the sections written so far, outermost first
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    if (only_changed && !differsFromDefault(i)) continue;
    std::vector<std::string> parts;
    std::stringstream ss(specs_[i].key);
    for (std::string part; std::getline(ss, part, '.');) parts.push_back(part);
    std::size_t common = 0;
    while (common < open.size() && common + 1 < parts.size() && open[common] == parts[common])
      ++common;
    open.resize(common);
    for (std::size_t d = common; d + 1 < parts.size(); ++d) {
      os << std::string(2 * d, ' ') << parts[d] << ":\n";
      open.push_back(parts[d]);
    }
    std::string v = value(i);
    if (v.empty() && specs_[i].type == "text") v = "\"\"";
    os << std::string(2 * (parts.size() - 1), ' ') << parts.back() << ": " << v << "  # "
       << (specs_[i].unit.empty() ? "" : "[" + specs_[i].unit + "] ")
       << (specs_[i].live.empty() ? "" : "(live) ") << specs_[i].description << "\n";
  }
  return os.str();
}

Result<std::size_t> ParameterModel::loadConfigFile(const std::string& yaml) {
  using R = Result<std::size_t>;
  auto flat = flattenConfig(yaml);
  if (!flat) return R::failure(flat.error());
  for (const auto& [k, v] : flat.value()) {
    const auto i = indexOf(k);
    if (!i) return R::failure(k + ": unknown key");
    if (auto e = checkValue(specs_[*i], v)) return R::failure(*e);
  }
  std::size_t n = 0;
  for (const auto& [k, v] : flat.value()) {
    if (sameValue(v, agentValue(*indexOf(k)))) continue;
    edit(k, v);
    ++n;
  }
  return n;
}

bool isLargeChange(double before, double after, double factor) {
  return before > 0 ? (after > before * factor || after < before / factor) : after > 0;
}

std::vector<std::string> ParameterModel::largeGainEdits() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : edits_) {
    const auto i = indexOf(k);
    if (!i || specs_[*i].live != "set_gains" || k.find("integral_limit") != std::string::npos)
      continue;
    const auto before = parseNumber(agentValue(*i)), after = parseNumber(v);
    if (before && after && isLargeChange(*before, *after))
      out.push_back(k + " " + agentValue(*i) + " -> " + v);
  }
  return out;
}

std::vector<std::string> largeGainChanges(const GainSet& before, const GainSet& after,
                                          double factor) {
  std::vector<std::string> out;
  for (int a = 0; a < protocol::kAxisCount; ++a) {
    const auto axis = static_cast<protocol::Axis>(a);
    const AxisGains &b = before[axis], &n = after[axis];
    for (const auto& [name, x, y] : {std::tuple{"kp", b.kp, n.kp}, std::tuple{"ki", b.ki, n.ki},
                                     std::tuple{"kd", b.kd, n.kd}}) {
      if (isLargeChange(x, y, factor))
        out.push_back(std::string(protocol::toString(axis)) + "." + name + " " + formatLimit(x) +
                      " -> " + formatLimit(y));
    }
  }
  return out;
}

}  // namespace pingpose::gs
