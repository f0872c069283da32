#include "pingpose/estimator/estimator.hpp"

#include <cassert>
#include <chrono>
#include <cmath>

namespace pingpose {

namespace {
double microsecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

SortAxis sortAxisFor(const CameraMount& mount, const PatternPlacement& placement,
                     const Pattern& pattern) {
  // A level vehicle in front of the pattern, facing it: heading = direction from the
  // vehicle to the pattern, i.e. opposite to the pattern normal projected on the floor.
  const Eigen::Isometry3d T_world_pattern = placement.T_world_pattern();
  const Eigen::Vector3d normal_world = T_world_pattern.linear() * Eigen::Vector3d::UnitZ();
  const double yaw = std::atan2(-normal_world.y(), -normal_world.x());
  const Eigen::Isometry3d T_world_body = makeT_world_body(Eigen::Vector3d::Zero(), 0, 0, yaw);
  const Eigen::Matrix3d R_camera_pattern =
      (T_world_body * mount.T_body_camera()).linear().transpose() * T_world_pattern.linear();
  // The sort axis is the canonical +y (L -> R) direction of the pattern.
  const Eigen::Vector3d axis_camera =
      R_camera_pattern * pattern.T_pattern_canonical().linear() * Eigen::Vector3d::UnitY();
  if (std::abs(axis_camera.x()) > std::abs(axis_camera.y()))
    return axis_camera.x() > 0 ? SortAxis::kUAscending : SortAxis::kUDescending;
  return axis_camera.y() > 0 ? SortAxis::kVAscending : SortAxis::kVDescending;
}

Estimator::Estimator(const CameraModel& camera, const Pattern& pattern,
                     const EstimatorConfig& config)
    : camera_(camera),
      pattern_(pattern),
      config_(config),
      detector_(config.detector, camera),
      solver_(camera, pattern, config.pose),
      T_camera_body_(config.mount.T_body_camera().inverse()),
      T_world_pattern_(config.placement.T_world_pattern()) {
  assert(!camera.validate() && !pattern.validate() && !config.validate());
  if (config_.auto_sort_axis) {
    config_.pose.sort_axis = sortAxisFor(config_.mount, config_.placement, pattern_);
    solver_.setConfig(config_.pose);
  }
}

void Estimator::setColourThresholds(const ColourThresholds& t) {
  config_.detector.colour = t;
  detector_.setColourThresholds(t);
}

void Estimator::setPoseConfig(const PoseConfig& c) {
  const SortAxis axis = config_.pose.sort_axis;
  config_.pose = c;
  if (config_.auto_sort_axis) config_.pose.sort_axis = axis;
  solver_.setConfig(config_.pose);
}

const Estimate& Estimator::process(const ImageView& image) {
  Estimate& e = estimate_;
  e.found = false;
  e.reason = "";
  e.confidence = 0.0;
  e.pose = PoseEstimate{};
  const auto t0 = std::chrono::steady_clock::now();
  if (image.validate() || image.width != camera_.width_px || image.height != camera_.height_px) {
    e.detection = DetectionResult{};
    e.reason = "image size does not match the camera calibration";
    e.detect_us = microsecondsSince(t0);
    e.pose_us = 0.0;
    return e;
  }
  detector_.detect(image, &e.detection);
  e.detect_us = microsecondsSince(t0);
  if (e.detection.num_markers < 4) {
    e.reason = e.detection.reason[0] != '\0' ? e.detection.reason : "fewer than four markers";
    e.pose_us = 0.0;
    return e;
  }
  const auto t1 = std::chrono::steady_clock::now();
  std::array<Eigen::Vector2d, 4> points;
  for (int i = 0; i < 4; ++i) points[i] = e.detection.markers[i].centre_px;
  e.pose = solver_.solve(points);
  e.pose_us = microsecondsSince(t1);
  if (!e.pose.valid) {
    e.reason = e.pose.reason;
    return e;
  }
  e.confidence = e.pose.confidence;
  e.T_pattern_camera = e.pose.T_pattern_camera;
  e.T_world_body = T_world_pattern_ * e.T_pattern_camera * T_camera_body_;
  if (e.confidence < config_.min_confidence) {
    e.reason = "confidence below threshold";
    return e;
  }
  e.found = true;
  return e;
}

}  // namespace pingpose
