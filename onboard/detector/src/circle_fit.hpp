#pragma once
// Stage 5, circle fit: the least-squares circle through the sub-pixel edge points and the
// sphere-offset correction of its centre.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "pingpose/common/camera.hpp"
#include "pingpose/common/sym3.hpp"

namespace pingpose::detector_detail {

// x = A^-1 b for a symmetric 3x3 A; false when A is (nearly) singular.
inline bool solveSym3(const Sym3& A, const Eigen::Vector3d& b, Eigen::Vector3d* x) {
  double det;
  const Sym3 c = adjugate(A, &det);
  const double scale = std::max({std::abs(A.xx), std::abs(A.xy), std::abs(A.xz), std::abs(A.yy),
                                 std::abs(A.yz), std::abs(A.zz)});
  if (!(std::abs(det) > 1e-13 * scale * scale * scale)) return false;
  const double id = 1.0 / det;
  *x = Eigen::Vector3d(c.xx * b[0] + c.xy * b[1] + c.xz * b[2],
                       c.xy * b[0] + c.yy * b[1] + c.yz * b[2],
                       c.xz * b[0] + c.yz * b[1] + c.zz * b[2]) *
       id;
  return x->allFinite();
}

// Least-squares circle through (xs[i], ys[i]): algebraic (Kasa) start, then Gauss-Newton on
// geometric distances, once more without the points further than 1 px off (when there are
// any, or when the first pass has not converged). Points from n_full on weigh rest_weight.
// False when ill-posed (fewer than 5 points, collinear, radius not above 0.5 px).
bool fitCircle(const double* xs, const double* ys, int n, int n_full, double rest_weight,
               double* cx, double* cy, double* r);

// The silhouette's semi-axis along the radial direction (from the principal point through
// the centre), from an axis-aligned ellipse fit about the fixed centre (cx, cy); r when the
// fit is ill-posed or outside 0.8 .. 1.5 r.
double radialSemiAxis(const CameraModel& camera, const double* xs, const double* ys, int n,
                      double cx, double cy, double r);

// The image of the sphere's centre ray, from the silhouette centre and its radial semi-axis.
Eigen::Vector2d sphereCorrected(const CameraModel& camera, const Eigen::Vector2d& centre_px,
                                double radius_px);

}  // namespace pingpose::detector_detail
