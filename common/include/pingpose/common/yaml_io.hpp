#pragma once
// Loading YAML files with errors that name the file and the key.
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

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
