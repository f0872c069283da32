#pragma once
// The benchmark set of ordinary images (docs/benchmarks.md, "Real photographs"): the pattern
// rendered in front of real photographs from the photo sample data that Debian's opencv-doc
// ships, under the conditions of a real camera (sim/camera_effects.hpp), plus photographs
// with no pattern at all. Frames are made on demand, reproducibly by seed; none are shipped.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pingpose/common/camera.hpp"
#include "pingpose/common/pattern.hpp"
#include "pingpose/common/result.hpp"
#include "pingpose/estimator/estimator.hpp"
#include "pingpose/sim/camera_effects.hpp"
#include "pingpose/sim/renderer.hpp"

namespace pingpose::eval {

struct Photo {
  std::string name;  // file name without directory
  std::shared_ptr<const cv::Mat> bgr;
};

// The photographs of opencv-doc's sample data used by default (brick, skin, fruit and other
// orange objects, a yellow painting, foliage, a street...), as installed paths.
std::vector<std::string> defaultPhotoPaths();

// Loads each file as 8-bit BGR; a file that is missing, unreadable or smaller than 64 x 64
// fails with a message naming it.
Result<std::vector<Photo>> loadPhotos(const std::vector<std::string>& paths);

// One condition of the set: how frames are posed, lit, rendered and degraded.
struct BenchCondition {
  std::string name;
  std::string description;
  double distance_min_m = 1.0, distance_max_m = 3.5;  // camera centre from the pattern origin
  double off_axis_max_rad = 40.0 * kPi / 180.0;       // camera direction from the board normal
  bool pattern = true;          // false: a photograph with no pattern (must give no pose)
  bool distorted_lens = false;  // the estimator gets the same calibration
  bool custom_pattern = false;  // customPattern() instead of the default pattern
  int loose_balls = 0;          // orange balls of the pattern's size near it (distractors)
  int orange_patches = 0;       // flat orange rectangles on the wall behind
  bool motion_blur = false;     // camera moving during the exposure (renderer's blur)
  Eigen::Vector3d ball_bgr{0.02, 0.30, 0.95};  // linear reflectance of the balls
  sim::CameraEffects effects;
};

// The standard conditions, in report order (docs/benchmarks.md lists them).
std::vector<BenchCondition> standardConditions();

// A non-default planar pattern (ball 50 mm, a narrower, taller layout) for the
// custom-geometry condition.
Pattern customPattern();
// The default rig's camera with the barrel distortion of a wide-angle webcam.
CameraModel distortedCamera();

struct BenchFrame {
  cv::Mat image;  // CV_8UC1 raw in `format`, or CV_8UC3 BGR
  PixelFormat format = PixelFormat::kBgr;
  bool has_pattern = true;
  Eigen::Isometry3d T_camera_pattern = Eigen::Isometry3d::Identity();  // mid exposure
  double distance_m = 0;  // camera centre from the pattern origin
  std::string photo;      // the wall photograph's name
};

class BenchSet {
 public:
  // photos must not be empty (asserted).
  BenchSet(std::vector<Photo> photos, std::uint64_t seed);

  // Frame `index` of condition c: the same seed, condition name and index give the same
  // bytes, whatever was made before.
  BenchFrame frame(const BenchCondition& c, int index);

  const CameraModel& camera(const BenchCondition& c) const;
  const Pattern& pattern(const BenchCondition& c) const;
  const std::vector<Photo>& photos() const { return photos_; }

 private:
  std::vector<Photo> photos_;
  std::uint64_t seed_;
  CameraModel plain_camera_, distorted_camera_;
  Pattern default_pattern_, custom_pattern_;
  std::map<std::pair<bool, bool>, std::unique_ptr<sim::Renderer>> renderers_;
};

// Per-condition figures of the estimator over a condition's frames.
struct ConditionReport {
  std::string name;
  int frames = 0;
  int found = 0;
  int frames_to_3m = 0, found_to_3m = 0;  // camera within 3 m of the pattern
  int gross = 0;                          // found, but over 10 cm or 5 degrees off
  // |error| of the camera pose in the pattern frame over the found frames that are not
  // gross: x, y, z (m) of the camera centre in P; rotation (rad) of the error rotation
  // R_true^T R_est about the camera's x, y, z axes.
  std::array<double, 6> mean_error{}, p95_error{};
  int false_positives = 0;  // found on a frame without a pattern
  double median_us = 0, p95_us = 0;
  std::map<std::string, int> reasons;  // why frames with a pattern were not found

  double foundRate() const { return frames ? double(found) / frames : 0.0; }
  double foundRateTo3m() const { return frames_to_3m ? double(found_to_3m) / frames_to_3m : 0.0; }
};

// Runs the estimator (config; camera and pattern those of the condition) on frames
// 0 .. frames-1 of the condition.
ConditionReport runCondition(BenchSet* set, const BenchCondition& c, const EstimatorConfig& config,
                             int frames);

std::string reportMarkdownHeader();
std::string reportMarkdownRow(const ConditionReport& r);

}  // namespace pingpose::eval
