#include "pingpose/gs/reprojection.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <stdexcept>

namespace pingpose::gs {

namespace {

// Pixel centres: (0, 0) is the centre of the top-left pixel in both images.
Eigen::Vector2d scalePixel(const Eigen::Vector2d& uv, double sx, double sy) {
  return {(uv.x() + 0.5) * sx - 0.5, (uv.y() + 0.5) * sy - 0.5};
}

bool readVector3(const YAML::Node& node, Eigen::Vector3d* out) {
  if (!node || !node.IsSequence() || node.size() != 3) return false;
  for (int i = 0; i < 3; ++i) (*out)[i] = node[i].as<double>();
  return true;
}

double number(const YAML::Node& node, const char* key, const std::string& path) {
  if (!node[key]) throw std::runtime_error(path + key + ": missing");
  try {
    return node[key].as<double>();
  } catch (const YAML::Exception&) {
    throw std::runtime_error(path + key + ": not a number");
  }
}

CameraModel resolvedCamera(const YAML::Node& n) {
  const std::string path = "resolved.camera.";
  CameraModel m;
  m.width_px = static_cast<int>(number(n, "width_px", path));
  m.height_px = static_cast<int>(number(n, "height_px", path));
  m.fx_px = number(n, "fx_px", path);
  m.fy_px = number(n, "fy_px", path);
  m.cx_px = number(n, "cx_px", path);
  m.cy_px = number(n, "cy_px", path);
  m.distortion = {};
  m.num_distortion = 0;
  if (const YAML::Node d = n["distortion"]) {
    if (!d.IsSequence() || d.size() > m.distortion.size())
      throw std::runtime_error(path + "distortion: expected a list of at most 8 numbers");
    for (std::size_t i = 0; i < d.size(); ++i) m.distortion[i] = d[i].as<double>();
    m.num_distortion = static_cast<int>(d.size());
  }
  if (auto e = m.validate()) throw std::runtime_error("resolved.camera: " + *e);
  return m;
}

Pattern resolvedPattern(const YAML::Node& n) {
  Pattern p;
  p.ball_diameter_m = number(n, "ball_diameter_m", "resolved.pattern.");
  const YAML::Node markers = n["markers"];
  if (!markers || !markers.IsMap())
    throw std::runtime_error("resolved.pattern.markers: expected {L, M, R, S}");
  for (std::size_t i = 0; i < 4; ++i)
    if (!readVector3(markers[kMarkerNames[i]], &p.markers_m[i]))
      throw std::runtime_error(std::string("resolved.pattern.markers.") + kMarkerNames[i] +
                               ": expected [x, y, z]");
  if (auto e = p.validate()) throw std::runtime_error("resolved.pattern: " + *e);
  return p;
}

}  // namespace

std::array<Eigen::Vector3d, 4> RigModel::markersWorld() const {
  const Eigen::Isometry3d T_world_pattern = placement.T_world_pattern();
  std::array<Eigen::Vector3d, 4> out;
  for (int i = 0; i < 4; ++i) out[i] = T_world_pattern * pattern.markers_m[i];
  return out;
}

Result<RigModel> rigFromAgentConfig(const std::string& yaml) {
  RigModel rig;
  try {
    const YAML::Node root = YAML::Load(yaml);
    // What the agent loaded (get_config's resolved section), whatever files this host has.
    const YAML::Node resolved = root["resolved"];
    const bool resolved_camera = resolved && resolved["camera"];
    const bool resolved_pattern = resolved && resolved["pattern"];
    if (resolved_camera) rig.camera = resolvedCamera(resolved["camera"]);
    if (resolved_pattern) rig.pattern = resolvedPattern(resolved["pattern"]);
    if (const YAML::Node mount = root["mount"]) {
      if (mount["position_body_m"] &&
          !readVector3(mount["position_body_m"], &rig.mount.position_body_m))
        return Result<RigModel>::failure("mount.position_body_m: expected [x, y, z]");
      if (mount["tilt_up_rad"]) rig.mount.tilt_up_rad = mount["tilt_up_rad"].as<double>();
    }
    if (const YAML::Node pattern = root["pattern"]) {
      if (pattern["origin_world_m"] &&
          !readVector3(pattern["origin_world_m"], &rig.placement.origin_world_m))
        return Result<RigModel>::failure("pattern.origin_world_m: expected [x, y, z]");
      if (!resolved_pattern && pattern["file"]) {
        const std::string file = pattern["file"].as<std::string>();
        if (!file.empty() && std::filesystem::exists(file)) {
          auto p = loadPatternFile(file);
          if (!p) return Result<RigModel>::failure(p.error());
          rig.pattern = p.value();
        }
      }
    }
    if (const YAML::Node camera = root["camera"]; camera && !resolved_camera) {
      if (camera["calibration_file"]) {
        const std::string file = camera["calibration_file"].as<std::string>();
        if (!file.empty() && std::filesystem::exists(file)) {
          auto c = loadCameraFile(file);
          if (!c) return Result<RigModel>::failure(c.error());
          rig.camera = c.value();
        }
      }
    }
  } catch (const YAML::Exception& e) {
    return Result<RigModel>::failure(std::string("agent configuration: ") + e.what());
  } catch (const std::runtime_error& e) {
    return Result<RigModel>::failure(std::string("agent configuration: ") + e.what());
  }
  if (auto e = rig.mount.validate()) return Result<RigModel>::failure(*e);
  return rig;
}

ThumbnailOverlay computeOverlay(const protocol::StateMessage& state, const RigModel& rig,
                                int thumb_width_px, int thumb_height_px) {
  ThumbnailOverlay out;
  out.confidence = state.confidence;
  if (thumb_width_px <= 0 || thumb_height_px <= 0) return out;
  const double sx = static_cast<double>(thumb_width_px) / rig.camera.width_px;
  const double sy = static_cast<double>(thumb_height_px) / rig.camera.height_px;
  if (state.markers_valid) {
    out.measured_valid = true;
    for (int i = 0; i < 4; ++i) {
      out.measured_px[i] = scalePixel({state.markers_px[i][0], state.markers_px[i][1]}, sx, sy);
      if (!out.measured_px[i].allFinite()) out.measured_valid = false;
    }
  }
  if (state.pose_valid) {
    const Eigen::Vector3d position(state.position_m[0], state.position_m[1], state.position_m[2]);
    if (!position.allFinite()) return out;
    const Eigen::Isometry3d T_world_camera =
        makeT_world_body(position, state.rpy_rad[0], state.rpy_rad[1], state.rpy_rad[2]) *
        rig.mount.T_body_camera();
    const Eigen::Isometry3d T_camera_world = T_world_camera.inverse();
    const auto world = rig.markersWorld();
    out.reprojected_valid = true;
    for (int i = 0; i < 4; ++i) {
      Eigen::Vector2d uv;
      if (!rig.camera.project(T_camera_world * world[i], &uv)) {
        out.reprojected_valid = false;
        break;
      }
      out.reprojected_px[i] = scalePixel(uv, sx, sy);
    }
  }
  return out;
}

}  // namespace pingpose::gs
