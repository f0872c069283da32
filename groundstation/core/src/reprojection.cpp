#include "pingpose/gs/reprojection.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>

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
      if (pattern["file"]) {
        const std::string file = pattern["file"].as<std::string>();
        if (!file.empty() && std::filesystem::exists(file)) {
          auto p = loadPatternFile(file);
          if (!p) return Result<RigModel>::failure(p.error());
          rig.pattern = p.value();
        }
      }
    }
    if (const YAML::Node camera = root["camera"]) {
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
