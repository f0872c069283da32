#pragma once
// The paper's own P3P (Masselli & Zell, section 3.2) with the corrections of
// docs/estimator-math.md: an intermediate frame through L, R and the camera, the inscribed-angle
// circle k, and a quartic in the foot of M on that frame's x axis.
#include <Eigen/Core>
#include <array>

namespace pingpose {

struct P3PSolution {
  // Camera pose in the canonical pattern frame: X_canonical = R^T * X_camera + position,
  // R = R_camera_canonical (the form a pose of the pattern in the camera frame is built from).
  Eigen::Matrix3d R_camera_canonical = Eigen::Matrix3d::Identity();
  Eigen::Vector3d position_canonical_m = Eigen::Vector3d::Zero();
  // The quartic's root x = x_M - x_C (metres) this solution came from.
  double root = 0;
  // false for a near solution: from the real part of a complex root pair (see
  // solveP3P's include_near_roots), not an exact solution of the three correspondences.
  bool exact = true;
};

// f_L, f_M, f_R: unit bearing vectors in the camera frame towards L, M, R. The canonical
// frame (Pattern::T_pattern_canonical()): L = (0, -half_base, 0), R = (0, half_base, 0),
// M = (offset, 0, 0), metres, offset > 0. Writes the physically valid solutions (M in front
// of the camera along f_M, the camera on the side of LR the bearings imply) and returns
// their number (0..4), sorted by root descending, so solutions[0] is the paper's
// "largest root" choice. Returns 0 for degenerate bearings (l parallel to r, or m
// perpendicular to the plane of l and r). No heap allocation.
//
// include_near_roots: also return, after the exact ones, the approximate solution of a
// complex root pair that pixel noise made out of two close real roots (e.g. near a frontal
// view). It reprojects L, M, R only approximately and is meant to seed a refinement.
int solveP3P(const Eigen::Vector3d& f_L, const Eigen::Vector3d& f_M, const Eigen::Vector3d& f_R,
             double half_base_m, double offset_m, std::array<P3PSolution, 4>* solutions,
             bool include_near_roots = false);

// The quartic solveP3P builds, for tests and the documentation; c[i] multiplies the i-th
// power. paper_x is the paper's form in x = x_M - x_C with the corrected coefficients
// (docs/estimator-math.md item 1); solved_x_M is the same polynomial in x_M, the better
// conditioned form solveP3P actually solves on [-offset, offset].
struct P3PQuartic {
  bool valid = false;  // false for degenerate bearings
  double x_C_m = 0;    // centre of circle k on the intermediate frame's x axis
  std::array<double, 5> paper_x{};
  std::array<double, 5> solved_x_M{};
};
P3PQuartic p3pQuartic(const Eigen::Vector3d& f_L, const Eigen::Vector3d& f_M,
                      const Eigen::Vector3d& f_R, double half_base_m, double offset_m);

}  // namespace pingpose
