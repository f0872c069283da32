#pragma once
// The whole estimator of the paper (sections 3.1 and 3.2): camera image -> marker detection ->
// P4P -> camera pose in the pattern frame and vehicle pose in the world, with a confidence.
// Qt-free; no heap allocation per frame after the first frame of a given size.
#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "pingpose/common/camera.hpp"
#include "pingpose/common/image.hpp"
#include "pingpose/common/pattern.hpp"
#include "pingpose/common/transforms.hpp"
#include "pingpose/detector/detector.hpp"
#include "pingpose/pose/pose_solver.hpp"

namespace pingpose {

struct EstimatorConfig {
  DetectorConfig detector;
  PoseConfig pose;
  CameraMount mount;
  PatternPlacement placement;
  // A pose counts as found when its confidence is at least this.
  double min_confidence = 0.5;
  // Derive pose.sort_axis from the mount and placement (vehicle level, facing the pattern).
  bool auto_sort_axis = true;

  std::optional<std::string> validate() const;
};

struct Estimate {
  bool found = false;       // a pose with confidence >= min_confidence
  const char* reason = "";  // static text when !found
  DetectionResult detection;
  PoseEstimate pose;  // pose.valid may be true with found == false (low confidence)
  Eigen::Isometry3d T_pattern_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  double confidence = 0.0;
  double detect_us = 0.0;  // wall time of detection
  double pose_us = 0.0;    // wall time of the pose stage
};

// The image axis along which the pattern's sort order appears for a level vehicle facing
// the pattern with the given mount.
SortAxis sortAxisFor(const CameraMount& mount, const PatternPlacement& placement,
                     const Pattern& pattern);

class Estimator {
 public:
  // camera, pattern and config must validate (checked with assert; callers validate first).
  Estimator(const CameraModel& camera, const Pattern& pattern, const EstimatorConfig& config);

  // Processes one frame. Never throws. The result stays valid until the next call.
  const Estimate& process(const ImageView& image);

  const CameraModel& camera() const { return camera_; }
  const Pattern& pattern() const { return pattern_; }
  const EstimatorConfig& config() const { return config_; }
  void setColourThresholds(const ColourThresholds& t);
  void setPoseConfig(const PoseConfig& c);

 private:
  CameraModel camera_;
  Pattern pattern_;
  EstimatorConfig config_;
  MarkerDetector detector_;
  PoseSolver solver_;
  Eigen::Isometry3d T_camera_body_;
  Eigen::Isometry3d T_world_pattern_;
  Estimate estimate_;
};

}  // namespace pingpose
