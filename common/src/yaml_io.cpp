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
