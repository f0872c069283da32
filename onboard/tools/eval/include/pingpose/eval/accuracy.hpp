#pragma once
// Accuracy of the whole estimator over the operating range on rendered images: the measure
// behind the paper's Table 1, used by the tests, the benchmark report and pingpose-accuracy.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "pingpose/estimator/estimator.hpp"
#include "pingpose/sim/renderer.hpp"

namespace pingpose::eval {

// Vehicle poses in the world (docs/frames.md, default rig), uniformly sampled.
struct OperatingRange {
  double distance_min_m = 0.6, distance_max_m = 3.5;    // X_W, in front of the pattern
  double lateral_max_m = 1.0;                           // |Y_W|
  double height_min_m = 0.1, height_max_m = 1.4;        // Z_W
  double yaw_max_rad = 30.0 * 3.14159265358979 / 180;   // from facing the pattern (yaw = pi)
  double tilt_max_rad = 15.0 * 3.14159265358979 / 180;  // |roll|, |pitch|
  // A sample counts only when every ball is inside the image by this margin (pixels).
  double image_margin_px = 4.0;
};

// Draws vehicle poses until one has the whole pattern in view (at most 1000 tries; returns
// false if none did). *T_camera_pattern receives the camera's view of the pattern.
bool samplePose(const OperatingRange& range, const CameraModel& camera, const Pattern& pattern,
                const CameraMount& mount, const PatternPlacement& placement, std::mt19937_64* rng,
                Eigen::Isometry3d* T_world_body, Eigen::Isometry3d* T_camera_pattern);

// n loose orange spheres (0.02-0.06 m, 0.4-5 m from the camera, of orange hues inside the
// default thresholds) at random in the camera's view, none covering a pattern ball's image
// in truth (which is for T_camera_pattern); in P, for RenderConfig::distractors. Fewer when
// 50 n draws do not find room. Deterministic for a seed.
void placeDistractors(int n, const CameraModel& camera, const Eigen::Isometry3d& T_camera_pattern,
                      const sim::RenderTruth& truth, std::uint64_t seed,
                      std::vector<sim::Distractor>* out);

struct AxisStats {
  double mean = 0, stddev = 0, max = 0;
};

struct AccuracyReport {
  int frames = 0;
  int found = 0;
  int wrong = 0;  // found, but position error over 0.1 m (a wrong solution, not noise)
  int gross = 0;  // found, but over 0.1 m or 5 deg off (issue 14's gross error)
  double position_error_p99_m = 0;  // 99th percentile of |position error| over found frames
  // Wall time per frame of detection + pose: median and 99th percentile (microseconds).
  double time_median_us = 0, time_p99_us = 0;
  double mean_candidates = 0;  // circular candidates per frame
  double mean_subsets = 0;     // 4-subsets solved per frame
  // |estimate - truth| of the vehicle pose in W over the found frames that are not wrong:
  // x, y, z (m) and roll, pitch, yaw (rad).
  std::array<AxisStats, 6> error;
  // The same over every found frame, the wrong ones included.
  std::array<AxisStats, 6> error_all;
  // Marker centre error (px) against the rendered truth, over the found frames that are not
  // wrong.
  AxisStats centre_error_px;
  double mean_detect_us = 0, mean_pose_us = 0;

  std::string markdownRow(const std::string& label) const;  // one row in cm / deg
  static std::string markdownHeader();
  // Selection table: found, gross errors, p99 position error, candidates, subsets, time.
  std::string selectionRow(const std::string& label) const;
  static std::string selectionHeader();
};

struct AccuracyOptions {
  int frames = 500;
  std::uint64_t seed = 7;
  OperatingRange range;
  sim::RenderConfig render;  // nominal noise by default
  // Loose orange spheres per frame (table-tennis balls and other sizes), placed at random in
  // the camera's view, 0.4-5 m away, none covering a pattern ball: clutter for the
  // estimator's marker selection. Drawn from the frame's seed.
  int distractor_balls = 0;
};

AccuracyReport measureAccuracy(const CameraModel& camera, const Pattern& pattern,
                               const EstimatorConfig& config, const AccuracyOptions& options);

}  // namespace pingpose::eval
