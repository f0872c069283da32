#pragma once
// The pose refinement's four-lane arithmetic (pose_solver.cpp): the four markers side by
// side, one per lane, so each line of its Gauss-Newton pass is one vector operation over the
// markers (two SSE2 or one AVX operation). In a header so the tests can check the distortion
// Jacobian the refinement uses, not a copy of it.
#include "pingpose/common/camera.hpp"

namespace pingpose::detail {

using Lanes = double __attribute__((vector_size(32)));

inline double laneSum(const Lanes& x) {
  return (x[0] + x[1]) + (x[2] + x[3]);
}

// Distorted pixels (u, v) of normalised coordinates (x, y), OpenCV's model as in
// CameraModel::distortNormalized(), and the 2x2 Jacobian [j00 j01; j10 j11] =
// d(u, v) / d(x, y), per lane. tests/pose/test_distortion_jacobian.cpp checks it against
// central differences.
inline void distortWithJacobian(const CameraModel& c, const Lanes& x, const Lanes& y, Lanes* u,
                                Lanes* v, Lanes* j00, Lanes* j01, Lanes* j10, Lanes* j11) {
  const auto& k = c.distortion;
  const Lanes r2 = x * x + y * y;
  const Lanes num = 1.0 + r2 * (k[0] + r2 * (k[1] + r2 * k[4]));
  const Lanes den = 1.0 + r2 * (k[5] + r2 * (k[6] + r2 * k[7]));
  const Lanes dnum = k[0] + r2 * (2.0 * k[1] + 3.0 * r2 * k[4]);
  const Lanes dden = k[5] + r2 * (2.0 * k[6] + 3.0 * r2 * k[7]);
  const Lanes radial = num / den;
  const Lanes dradial = (dnum * den - num * dden) / (den * den);  // d radial / d r2
  const double p1 = k[2], p2 = k[3];
  const Lanes xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
  const Lanes yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
  const Lanes cross = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y;
  *u = c.fx_px * xd + c.cx_px;
  *v = c.fy_px * yd + c.cy_px;
  *j00 = c.fx_px * (radial + 2.0 * x * x * dradial + 2.0 * p1 * y + 6.0 * p2 * x);
  *j01 = c.fx_px * cross;
  *j10 = c.fy_px * cross;
  *j11 = c.fy_px * (radial + 2.0 * y * y * dradial + 6.0 * p1 * y + 2.0 * p2 * x);
}

}  // namespace pingpose::detail
