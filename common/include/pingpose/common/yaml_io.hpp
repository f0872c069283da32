#pragma once
// Loading YAML files with errors that name the file and the key.
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "pingpose/common/config_range.hpp"
#include "pingpose/common/result.hpp"

namespace pingpose {

// Parses a YAML file. OpenCV FileStorage's "%YAML:1.0" header line is accepted.
Result<YAML::Node> loadYamlFile(const std::string& path);

// Reads node[key] as a number / a list of numbers. `where` prefixes the message, e.g.
// "camera.yaml: camera_matrix.data".
Result<double> readNumber(const YAML::Node& node, const std::string& key, const std::string& where);
Result<std::vector<double>> readNumberList(const YAML::Node& node, const std::string& key,
                                           const std::string& where);

}  // namespace pingpose

#include <Eigen/Core>
#include <initializer_list>
#include <memory>
#include <set>
#include <utility>

namespace pingpose {

// Reads a YAML mapping into a config struct, key by key. Missing keys keep the struct's
// defaults; a wrong type, an out-of-range value or an unknown key is an error naming the
// file and the full key path ("config.yaml: control.roll.kp: must be >= 0"). Only the first
// error is kept. Usage:
//   YamlReader r(root, "", path);
//   auto roll = r.child("control").child("roll");
//   roll.number("kp", &gains.kp, Range::atLeast(0.0));
//   ...; r.finish();  if (!r.ok()) ... r.error()
class YamlReader {
 public:
  YamlReader(const YAML::Node& node, std::string key_path, std::string file);

  YamlReader child(const std::string& key);
  bool has(const std::string& key) const;

  void number(const std::string& key, double* out, const Range& range = Range::any());
  void integer(const std::string& key, int* out, const IntRange& range);
  // A list of whole numbers ([] or [0, 3]), each in `range`.
  void integerList(const std::string& key, std::vector<int>* out, const IntRange& range);
  // Each element in `range`.
  void vector3(const std::string& key, Eigen::Vector3d* out, const Range& range);
  void unsignedInteger(const std::string& key, std::uint64_t* out);
  void boolean(const std::string& key, bool* out);
  void text(const std::string& key, std::string* out);
  void vector3(const std::string& key, Eigen::Vector3d* out);
  void vector2(const std::string& key, Eigen::Vector2d* out);
  template <class E>
  void enumeration(const std::string& key, E* out,
                   std::initializer_list<std::pair<const char*, E>> names) {
    std::string s;
    if (!has(key)) return;
    text(key, &s);
    if (!ok()) return;
    std::string valid;
    for (const auto& [n, v] : names) {
      if (s == n) {
        *out = v;
        return;
      }
      valid += valid.empty() ? n : std::string(", ") + n;
    }
    fail(key, "unknown value '" + s + "' (one of: " + valid + ")");
  }
  // Records an error for a key of this map (e.g. from a validate() message).
  void fail(const std::string& key, const std::string& message);
  // Errors about `key` (a full dotted key) or anything under it name `origin` instead of the
  // file, e.g. "--set control.roll.kp=-1" for a value that came from the command line.
  void setOrigin(const std::string& key, const std::string& origin);
  // The origin setOrigin() gave for a full dotted key (or a section holding it), else the file.
  std::string originOf(const std::string& full_key) const;
  // Checks every reader made from the root for keys nobody read.
  void finish();

  bool ok() const { return shared_->error.empty(); }
  const std::string& error() const { return shared_->error; }
  std::string fullKey(const std::string& key) const;

 private:
  struct Shared {
    std::string file;
    std::string error;
    std::vector<std::pair<YAML::Node, std::string>> maps;      // every map visited, with its path
    std::set<std::string> used;                                // full key paths read
    std::vector<std::pair<std::string, std::string>> origins;  // (full key, origin)
  };
  YamlReader(const YAML::Node& node, std::string key_path, std::shared_ptr<Shared> shared);
  YAML::Node node_;
  std::string path_;
  std::shared_ptr<Shared> shared_;
};

// Applies "a.b.c=value" overrides to a YAML tree (value parsed as YAML: a number, a word,
// or a flow list like [1, 2, 3]). Returns an error naming the override when malformed.
std::optional<std::string> applyOverride(YAML::Node root, const std::string& assignment);

}  // namespace pingpose
