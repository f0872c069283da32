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
  // A fifth ball, or other round orange things, can push a marker out of the four largest
  // regions: then try the other four-subsets of the circular candidates (at most 70 for 8)
  // and keep the one that reprojects best.
  const int n = e.detection.num_candidates;
  if (n > 4 && (!e.pose.valid || e.pose.confidence < config_.min_confidence)) {
    std::array<int, 4> idx{};
    for (idx[0] = 0; idx[0] < n; ++idx[0])
      for (idx[1] = idx[0] + 1; idx[1] < n; ++idx[1])
        for (idx[2] = idx[1] + 1; idx[2] < n; ++idx[2])
          for (idx[3] = idx[2] + 1; idx[3] < n; ++idx[3]) {
            if (idx[3] < 4) continue;  // the first subset, tried above
            for (int i = 0; i < 4; ++i) points[i] = e.detection.candidates[idx[i]].centre_px;
            const PoseEstimate p = solver_.solve(points);
            if (p.valid && (!e.pose.valid || p.confidence > e.pose.confidence)) e.pose = p;
          }
  }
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
