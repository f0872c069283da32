#pragma once
// Where the markers are in a camera thumbnail: the detected marker pixels from the state
// message, and the pattern reprojected from the estimated pose, both scaled from the
// camera's image size to the thumbnail's.
#include <Eigen/Core>
#include <array>
#include <string>

#include "pingpose/common/camera.hpp"
#include "pingpose/common/pattern.hpp"
#include "pingpose/common/result.hpp"
#include "pingpose/common/transforms.hpp"
#include "pingpose/protocol/messages.hpp"

namespace pingpose::gs {

// The rig the agent flies with (defaults: the project's default rig).
struct RigModel {
  CameraModel camera = CameraModel::defaultVga();
  Pattern pattern;
  CameraMount mount;
  PatternPlacement placement;
  // Pattern ball centres in W, metres, L M R S.
  std::array<Eigen::Vector3d, 4> markersWorld() const;
};

// The rig from the agent's configuration YAML (get_config): mount.position_body_m,
// mount.tilt_up_rad, pattern.origin_world_m, and the camera model and pattern the agent
// loaded from its `resolved:` section (resolved.camera.{width_px, height_px, fx_px, fy_px,
// cx_px, cy_px, distortion}, resolved.pattern.{ball_diameter_m, markers: {L, M, R, S}}).
// Without that section (older agents) the calibration and pattern files are read when they
// exist on this host, else the defaults stay. Keys that are absent keep defaults.
Result<RigModel> rigFromAgentConfig(const std::string& yaml);

struct ThumbnailOverlay {
  bool measured_valid = false;
  std::array<Eigen::Vector2d, 4> measured_px{};     // thumbnail pixels, L M R S
  bool reprojected_valid = false;                   // pose valid and all four in front
  std::array<Eigen::Vector2d, 4> reprojected_px{};  // thumbnail pixels, L M R S
  double confidence = 0;
};

// Reprojects the pattern with T_camera_world = (T_world_body * T_body_camera)^-1, where
// T_world_body comes from the state's position and roll/pitch/yaw, and scales pixel
// coordinates (pixel centres) from rig.camera's size to thumb_width x thumb_height.
ThumbnailOverlay computeOverlay(const protocol::StateMessage& state, const RigModel& rig,
                                int thumb_width_px, int thumb_height_px);

}  // namespace pingpose::gs
