#pragma once
// The full P4P of the paper (section 3.2): sort the four detected markers along an image
// axis, solve the paper's P3P on L, M, R, use S to pick the solution and to score it
// (eps, confidence), optionally refine on all four markers.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <limits>
#include <optional>
#include <span>
#include <string>

#include "pingpose/common/camera.hpp"
#include "pingpose/common/pattern.hpp"

namespace pingpose {

// Two poses closer than both of these are one hypothesis for the ambiguity measures
// (PoseEstimate::alternative_sse_px2): well inside the 10 cm / 5 deg gross error.
inline constexpr double kDistinctPoseM = 0.05;
inline constexpr double kDistinctPoseRad = 0.05236;  // 3 deg

// True when the two poses differ by at least kDistinctPoseM or kDistinctPoseRad.
bool distinctPoses(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

// kPaper: the largest real root only (right when the camera is on M's side of the LR line,
// wrong in most poses on the far side); kRobust: every real root, the best reprojection of S
// wins.
enum class RootPolicy { kPaper, kRobust };
// The image axis and direction along which the markers appear in Pattern::sortOrder().
enum class SortAxis { kUAscending, kUDescending, kVAscending, kVDescending };

struct PoseConfig {
  RootPolicy root_policy = RootPolicy::kRobust;
  SortAxis sort_axis = SortAxis::kVAscending;  // the default vertical mount sorts along v
  bool refine = true;                          // Gauss-Newton on all four markers
  int refine_iterations = 6;
  double sigma_px = 14.0;  // confidence c = exp(-eps^2 / sigma^2)
  bool try_other_assignments = true;
  double reassign_above_px = 8.0;  // eps above which other consistent assignments are tried
  // Empty when valid, else a message naming the key.
  std::optional<std::string> validate() const;
};

struct PoseEstimate {
  bool valid = false;
  const char* reason = "";  // static text; set when !valid
  // Camera pose in the pattern frame P: X_pattern = T_pattern_camera * X_camera.
  Eigen::Isometry3d T_pattern_camera = Eigen::Isometry3d::Identity();
  double reprojection_error_px = 0;  // eps: sum over L, M, R, S of |detected - reprojected|
  double confidence = 0;             // exp(-eps^2 / sigma^2), the paper's
  // Sum of squared reprojection errors of the four markers (px^2) of this pose, and the
  // smallest of any other optimum the solver reached (other P3P roots, other assignments)
  // whose pose is materially different (kDistinctPoseM or kDistinctPoseRad away); infinite
  // when there was none. Their difference measures the planar pattern's two-fold ambiguity.
  double sse_px2 = std::numeric_limits<double>::infinity();
  double alternative_sse_px2 = std::numeric_limits<double>::infinity();
  std::array<Eigen::Vector2d, 4> image_px{};        // input points assigned to L, M, R, S
  std::array<Eigen::Vector2d, 4> reprojected_px{};  // L, M, R, S through the pose (distorted)
  std::array<int, 4> assignment{};                  // assignment[marker] = index into input
  int num_p3p_solutions = 0;  // physically valid P3P solutions of the chosen assignment
  bool reassigned = false;    // a swap of sort-neighbours beat the sorted assignment
  bool refined = false;       // the Gauss-Newton result was kept (it lowered eps)
};

// Options of the Gauss-Newton refinement on the four markers (refinePose), as plain values
// with the solver's defaults. It stops at the first of: max_iterations steps; a step that
// gained, or whose linear model predicts a gain, below min_relative_gain of the squared
// error; a step shorter than min_step_squared; after the first step, a model that predicts no
// squared error below give_up_above_sse_px2; reprojections within same_basin_px2 of a known
// optimum.
struct RefineOptions {
  int max_iterations = 6;  // PoseConfig::refine_iterations; 0: only score the start
  // The flat tilt direction of a small planar pattern makes the last steps' convergence
  // linear, and what they would gain is far below the pixel noise.
  double min_relative_gain = 1e-3;
  double min_step_squared = 1e-18;  // |rotation step|^2 (rad^2) + |translation step|^2 (m^2)
  // The squared error (px^2) a candidate must be able to get below to be worth refining
  // (PoseSolver: a bound from the best candidate refined before it).
  double give_up_above_sse_px2 = std::numeric_limits<double>::infinity();
  // Reprojections of optima other candidates converged to (the first three are used): once
  // this one's four reprojections come within same_basin_px2 (sum of squares, px^2) of one,
  // it is in that basin and can end no better (Gauss-Newton's model about a minimum x*:
  // SSE(x) ~ SSE(x*) + |proj(x) - proj(x*)|^2).
  std::span<const std::array<Eigen::Vector2d, 4>* const> known_optima{};
  double same_basin_px2 = 0.01;
};

// What one refinePose() did.
struct RefineStats {
  int iterations = 0;  // Gauss-Newton steps taken
  // Squared reprojection error (sum over the four markers, px^2) at the start and of the best
  // pose visited, the one returned; infinite when the start has no valid reprojection.
  double initial_sse_px2 = std::numeric_limits<double>::infinity();
  double sse_px2 = std::numeric_limits<double>::infinity();
  double eps_px = std::numeric_limits<double>::infinity();  // its sum of distances (eps)
  bool converged = false;  // stopped at a minimum (not given up, not at max_iterations)
  bool improved = false;   // sse_px2 < initial_sse_px2
};

// Gauss-Newton on the squared pixel error of the four markers (pattern frame, metres) from
// *T_camera_pattern, the maximum-likelihood criterion for Gaussian pixel noise. Unless
// stats.sse_px2 is infinite (both outputs then untouched), *T_camera_pattern and
// *reprojected_px (distorted pixels) receive the best pose it visited, the start rebuilt from
// its own parametrisation when no step improved. No heap allocation.
RefineStats refinePose(const CameraModel& camera, const std::array<Eigen::Vector3d, 4>& markers_m,
                       const std::array<Eigen::Vector2d, 4>& image_px, const RefineOptions& options,
                       Eigen::Isometry3d* T_camera_pattern,
                       std::array<Eigen::Vector2d, 4>* reprojected_px);

class PoseSolver {
 public:
  // camera, pattern and config must be valid (asserted); both are copied.
  PoseSolver(const CameraModel& camera, const Pattern& pattern, const PoseConfig& config);

  // points_px: four detected marker centres, distorted pixels, in any order. Undistorts,
  // sorts along config.sort_axis, assigns them to pattern.sortOrder(), solves. Never
  // throws, never returns a non-finite pose, no heap allocation: degenerate input (NaN or
  // inf, coincident or collinear points, a pixel no ray in front of the camera maps to, no
  // physical root) gives valid = false with a reason. When eps of the sorted assignment
  // exceeds config.reassign_above_px, the consistent alternatives are tried: swaps of
  // image neighbours along the sort axis whose separation is more across that axis than
  // along it (each of the three neighbour pairs alone, or the two outer pairs together).
  //
  // give_up_s_px: an assignment whose best P3P solution reprojects S further than this is
  // not refined (a cheap rejection of four points that are not the pattern, for a search
  // over many subsets); infinite by default.
  PoseEstimate solve(const std::array<Eigen::Vector2d, 4>& points_px,
                     double give_up_s_px = std::numeric_limits<double>::infinity()) const;

  void setConfig(const PoseConfig& c);  // c must be valid (asserted)
  const PoseConfig& config() const { return config_; }
  const CameraModel& camera() const { return camera_; }
  const Pattern& pattern() const { return pattern_; }

 private:
  struct Candidate;
  // The best candidate of one assignment; *num_exact: the P3P's exact solutions.
  // *alternative: the best squared error of the other optima that are distinct from *best
  // (infinite when none).
  bool evaluateAssignment(const std::array<Eigen::Vector2d, 4>& image_px,
                          const std::array<Eigen::Vector3d, 4>& bearings, double give_up_s_px,
                          Candidate* best, int* num_exact, double* alternative_sse) const;
  // CameraModel::project() without its per-call distortion check (distorted_ is known).
  bool project(const Eigen::Vector3d& X_camera, Eigen::Vector2d* uv) const;
  double reprojectionError(const Eigen::Isometry3d& T_camera_pattern,
                           const std::array<Eigen::Vector2d, 4>& image_px,
                           std::array<Eigen::Vector2d, 4>* reprojected, bool* in_front) const;
  // refinePose() with this solver's camera and markers (whether it distorts is known).
  RefineStats refine(const std::array<Eigen::Vector2d, 4>& image_px, const RefineOptions& options,
                     Eigen::Isometry3d* T_camera_pattern,
                     std::array<Eigen::Vector2d, 4>* reprojected) const;

  CameraModel camera_;
  Pattern pattern_;
  PoseConfig config_;
  Eigen::Isometry3d T_canonical_pattern_;
  std::array<int, 4> sort_order_{};
  double half_base_m_ = 0;
  double offset_m_ = 0;
  bool distorted_ = false;
  bool canonical_is_pattern_ = false;  // T_canonical_pattern_ has no rotation
};

// Pattern markers (L, M, R, S) through T_pattern_camera and the camera model into distorted
// pixels; a marker that is not in front of the camera gives (NaN, NaN).
std::array<Eigen::Vector2d, 4> reprojectPattern(const CameraModel& camera, const Pattern& pattern,
                                                const Eigen::Isometry3d& T_pattern_camera);

}  // namespace pingpose
