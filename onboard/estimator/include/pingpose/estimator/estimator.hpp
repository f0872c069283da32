#pragma once
// The whole estimator of the paper (sections 3.1 and 3.2): camera image -> marker detection ->
// P4P -> camera pose in the pattern frame and vehicle pose in the world, with a confidence.
// Qt-free; no heap allocation per frame after the first frame of a given size.
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pingpose/common/camera.hpp"
#include "pingpose/common/image.hpp"
#include "pingpose/common/pattern.hpp"
#include "pingpose/common/transforms.hpp"
#include "pingpose/detector/detector.hpp"
#include "pingpose/pose/pose_solver.hpp"

namespace pingpose {

// How the four balls are chosen among the detector's circular candidates.
// kGeometry: every 4-subset of the candidates that the pruning leaves (below) is solved, and
// each solution is scored by its reprojection (P3P on L, M, R, chosen and refined with S) and
// by the balls' image radii against the ranges the pose gives them; the confidence is the
// best fit's, times its posterior against the other distinct poses (docs/estimator-math.md).
// kPaper: the paper's four largest regions, and its confidence exp(-eps^2 / sigma^2).
enum class SelectionMode { kGeometry, kPaper };

struct SelectionConfig {
  SelectionMode mode = SelectionMode::kGeometry;
  // Standard deviation of a detected centre (px) in the confidence model: the ambiguity
  // term weighs the other poses by their likelihood under it, the conditioning term turns
  // it into the pose's position covariance, and the fit term is the p-value of the
  // reprojection's squared error (2 degrees of freedom) under five times it (an outlier
  // test, not a noise estimate). The detector's noise on clean rendered frames is about
  // 0.05 px; raise it for a noisier camera (JPEG, blur), which trades found rate far away
  // for a confidence that stays calibrated.
  double centre_noise_px = 0.06;
  // The conditioning term is the probability, under that covariance, that the position is
  // within this of the truth along the pose's worst direction.
  double max_position_error_m = 0.05;
  // Standard deviation of a detected ball radius relative to the radius the pose predicts
  // (plus 0.1 px), in the confidence's size term; the pruning admits four of them plus
  // 0.25 px. Measured on rendered frames: 0.03 px std dev, 0.1 px at the 99th percentile.
  double radius_noise = 0.03;
  // More candidates than this: 4-subsets are pruned by the balls' ranges from their radii
  // (two balls of the pattern are at most its diameter apart). Up to it all are solved.
  int prune_above_candidates = 8;
  // At most this many 4-subsets are solved per frame, the most consistent in size first (a
  // time bound; reached only in clutter that the pruning cannot thin out).
  int max_subsets = 1000;
};

struct EstimatorConfig {
  DetectorConfig detector;
  PoseConfig pose;
  SelectionConfig selection;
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
  // kGeometry: fit x size x posterior (docs/estimator-math.md); kPaper: pose.confidence.
  double confidence = 0.0;
  double fit_confidence = 0.0;    // kGeometry: p-value of the reprojection error
  double size_confidence = 0.0;   // kGeometry: p-value of the radii against the pose
  double posterior = 0.0;         // kGeometry: against the distinct alternative poses
  double conditioning = 0.0;      // kGeometry: P(position error <= max_position_error_m)
  double position_sigma_m = 0.0;  // kGeometry: std dev along the worst direction
  int subsets_solved = 0;         // 4-subsets of the candidates given to the pose solver
  double detect_us = 0.0;         // wall time of detection
  double pose_us = 0.0;           // wall time of the pose stage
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
  // One solved 4-subset of the candidates.
  struct Hypothesis {
    Eigen::Isometry3d T_pattern_camera;
    double likelihood = 0;  // exp(-SSE / (2 sigma^2)) x size term
  };
  void selectByGeometry(Estimate* e);
  void selectPaper(Estimate* e);
  // The size term of a pose against the detected radii of the balls it was solved from.
  double sizeConfidence(const PoseEstimate& pose, const std::array<double, 4>& radius_px) const;
  // Largest standard deviation of the camera position (m) under centre noise sigma_px,
  // from the Gauss-Newton normal equations of the four markers at the pose (pinhole).
  double positionSigma(const PoseEstimate& pose, double sigma_px) const;
  // Radius (px) of a circle fitted to a sphere's image; 0 when not in front of the camera.
  double apparentRadiusPx(const Eigen::Vector3d& centre_camera_m, double radius_m) const;

  Eigen::Isometry3d T_camera_body_;
  Eigen::Isometry3d T_world_pattern_;
  double pattern_diameter_m_ = 0;  // largest distance between two ball centres
  Estimate estimate_;
  // Per-frame buffers of selectByGeometry(), sized once.
  std::vector<Eigen::Vector3d> bearing_;
  std::vector<double> range_lo_, range_hi_;
  std::vector<std::array<std::uint64_t, 2>> adjacent_;
  std::vector<std::pair<double, std::array<int, 4>>> subsets_;
  std::vector<Hypothesis> hypotheses_;
};

}  // namespace pingpose
