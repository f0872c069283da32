#include "pingpose/common/yaml_io.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace pingpose {

Result<YAML::Node> loadYamlFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Result<YAML::Node>::failure(path + ": cannot open file");
  std::stringstream text;
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    // cv::FileStorage writes "%YAML:1.0", which is not a YAML 1.2 directive.
    if (first && line.rfind("%YAML", 0) == 0) {
      first = false;
      continue;
    }
    first = false;
    text << line << '\n';
  }
  try {
    YAML::Node root = YAML::Load(text.str());
    if (!root.IsMap()) return Result<YAML::Node>::failure(path + ": not a YAML mapping");
    return root;
  } catch (const YAML::Exception& e) {
    return Result<YAML::Node>::failure(path + ": YAML syntax error at line " +
                                       std::to_string(e.mark.line + 2) + ": " + e.msg);
  }
}

Result<double> readNumber(const YAML::Node& node, const std::string& key,
                          const std::string& where) {
  const YAML::Node v = node[key];
  if (!v) return Result<double>::failure(where + ": missing key '" + key + "'");
  if (!v.IsScalar()) return Result<double>::failure(where + ": '" + key + "' is not a number");
  try {
    const double d = v.as<double>();
    if (!std::isfinite(d))
      return Result<double>::failure(where + ": '" + key + "' is not a finite number");
    return d;
  } catch (const YAML::Exception&) {
    return Result<double>::failure(where + ": '" + key + "' is not a number: '" + v.Scalar() + "'");
  }
}

Result<std::vector<double>> readNumberList(const YAML::Node& node, const std::string& key,
                                           const std::string& where) {
  using R = Result<std::vector<double>>;
  const YAML::Node v = node[key];
  if (!v) return R::failure(where + ": missing key '" + key + "'");
  if (!v.IsSequence()) return R::failure(where + ": '" + key + "' is not a list of numbers");
  std::vector<double> out;
  out.reserve(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    try {
      const double d = v[i].as<double>();
      if (!std::isfinite(d))
        return R::failure(where + ": '" + key + "'[" + std::to_string(i) + "] is not finite");
      out.push_back(d);
    } catch (const YAML::Exception&) {
      return R::failure(where + ": '" + key + "'[" + std::to_string(i) + "] is not a number");
    }
  }
  return out;
}

}  // namespace pingpose

namespace pingpose {

YamlReader::YamlReader(const YAML::Node& node, std::string key_path, std::string file)
    : node_(node), path_(std::move(key_path)), shared_(std::make_shared<Shared>()) {
  shared_->file = std::move(file);
  if (node_ && !node_.IsMap() && !node_.IsNull())
    shared_->error = shared_->file + ": " + (path_.empty() ? "top level" : path_) +
                     ": expected a mapping of keys";
  if (node_ && node_.IsMap()) shared_->maps.emplace_back(node_, path_);
}

YamlReader::YamlReader(const YAML::Node& node, std::string key_path, std::shared_ptr<Shared> shared)
    : node_(node), path_(std::move(key_path)), shared_(std::move(shared)) {
  if (node_ && node_.IsMap()) shared_->maps.emplace_back(node_, path_);
}

std::string YamlReader::fullKey(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

bool YamlReader::has(const std::string& key) const {
  return node_ && node_.IsMap() && node_[key];
}

void YamlReader::setOrigin(const std::string& key, const std::string& origin) {
  shared_->origins.emplace_back(key, origin);
}

std::string YamlReader::originOf(const std::string& full_key) const {
  // The last matching override wins, as it is the one applied last.
  for (auto it = shared_->origins.rbegin(); it != shared_->origins.rend(); ++it) {
    const std::string& k = it->first;
    if (full_key == k || full_key.rfind(k + ".", 0) == 0) return it->second;
  }
  return shared_->file;
}

void YamlReader::fail(const std::string& key, const std::string& message) {
  if (!shared_->error.empty()) return;
  shared_->error = originOf(fullKey(key)) + ": " + fullKey(key) + ": " + message;
}

YamlReader YamlReader::child(const std::string& key) {
  shared_->used.insert(fullKey(key));
  YAML::Node c;
  if (has(key)) {
    c = node_[key];
    if (!c.IsMap() && !c.IsNull()) fail(key, "expected a mapping of keys");
  }
  return YamlReader(c.IsMap() ? c : YAML::Node(), fullKey(key), shared_);
}

void YamlReader::number(const std::string& key, double* out, const Range& range) {
  if (!has(key)) return;
  shared_->used.insert(fullKey(key));
  const YAML::Node v = node_[key];
  double d = 0;
  try {
    if (!v.IsScalar()) throw YAML::Exception(YAML::Mark(), "");
    d = v.as<double>();
  } catch (const YAML::Exception&) {
    fail(key, "expected a number");
    return;
  }
  if (!std::isfinite(d)) return fail(key, "must be a finite number");
  if (!range.contains(d)) return fail(key, range.describe());
  *out = d;
}

void YamlReader::integer(const std::string& key, int* out, const IntRange& range) {
  if (!has(key)) return;
  shared_->used.insert(fullKey(key));
  long long i = 0;
  try {
    i = node_[key].as<long long>();
  } catch (const YAML::Exception&) {
    return fail(key, "expected a whole number");
  }
  if (!range.contains(i)) return fail(key, range.describe());
  *out = static_cast<int>(i);
}

void YamlReader::integerList(const std::string& key, std::vector<int>* out, const IntRange& range) {
  if (!has(key)) return;
  shared_->used.insert(fullKey(key));
  const YAML::Node v = node_[key];
  if (!v.IsSequence()) return fail(key, "expected a list of whole numbers ([] or [0, 1])");
  std::vector<int> list;
  for (const auto& e : v) {
    long long i = 0;
    try {
      if (!e.IsScalar()) throw YAML::Exception(YAML::Mark(), "");
      i = e.as<long long>();
    } catch (const YAML::Exception&) {
      return fail(key, "expected a list of whole numbers ([] or [0, 1])");
    }
    if (!range.contains(i)) return fail(key, "each element " + range.describe());
    list.push_back(static_cast<int>(i));
  }
  *out = std::move(list);
}

void YamlReader::vector3(const std::string& key, Eigen::Vector3d* out, const Range& range) {
  Eigen::Vector3d v = *out;
  const std::string before = shared_->error;
  vector3(key, &v);
  if (shared_->error != before || !has(key)) return;
  for (int i = 0; i < 3; ++i)
    if (!range.contains(v[i])) return fail(key, "each element " + range.describe());
  *out = v;
}

void YamlReader::unsignedInteger(const std::string& key, std::uint64_t* out) {
  if (!has(key)) return;
  shared_->used.insert(fullKey(key));
  try {
    *out = node_[key].as<std::uint64_t>();
  } catch (const YAML::Exception&) {
    fail(key, "expected a non-negative whole number");
  }
}

void YamlReader::boolean(const std::string& key, bool* out) {
  if (!has(key)) return;
  shared_->used.insert(fullKey(key));
  try {
    *out = node_[key].as<bool>();
  } catch (const YAML::Exception&) {
    fail(key, "expected true or false");
  }
}

void YamlReader::text(const std::string& key, std::string* out) {
  if (!has(key)) return;
  shared_->used.insert(fullKey(key));
  const YAML::Node v = node_[key];
  if (!v.IsScalar()) return fail(key, "expected a text value");
  *out = v.Scalar();
}

void YamlReader::vector3(const std::string& key, Eigen::Vector3d* out) {
  if (!has(key)) return;
  auto list = readNumberList(node_, key, shared_->file + ": " + path_);
  shared_->used.insert(fullKey(key));
  if (!list) return fail(key, "expected a list of 3 numbers");
  if (list->size() != 3) return fail(key, "expected 3 numbers [x, y, z]");
  *out = Eigen::Vector3d(list.value()[0], list.value()[1], list.value()[2]);
}

void YamlReader::vector2(const std::string& key, Eigen::Vector2d* out) {
  if (!has(key)) return;
  auto list = readNumberList(node_, key, shared_->file + ": " + path_);
  shared_->used.insert(fullKey(key));
  if (!list) return fail(key, "expected a list of 2 numbers");
  if (list->size() != 2) return fail(key, "expected 2 numbers");
  *out = Eigen::Vector2d(list.value()[0], list.value()[1]);
}

void YamlReader::finish() {
  if (!ok()) return;
  for (const auto& [map, path] : shared_->maps) {
    for (const auto& kv : map) {
      const std::string k = kv.first.as<std::string>();
      const std::string full = path.empty() ? k : path + "." + k;
      if (!shared_->used.count(full)) {
        shared_->error = originOf(full) + ": " + full + ": unknown key";
        return;
      }
    }
  }
}

std::optional<std::string> applyOverride(YAML::Node root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    return "override '" + assignment + "': expected KEY=VALUE (e.g. control.roll.kp=0.8)";
  const std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  YAML::Node parsed;
  try {
    parsed = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    return "override '" + assignment + "': value is not valid YAML: " + e.msg;
  }
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    parts.push_back(key.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  // yaml-cpp nodes are handles: walk with copies that refer to the same tree.
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    if (parts[i].empty()) return "override '" + assignment + "': empty key part";
    YAML::Node next = chain.back()[parts[i]];
    if (next && !next.IsMap())
      return "override '" + assignment + "': " + parts[i] + " is not a section";
    chain.push_back(next);
  }
  chain.back()[parts.back()] = parsed;
  return std::nullopt;
}

}  // namespace pingpose
