// Stage 5: least-squares circle fit and sphere-offset correction.
#include "circle_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pingpose::detector_detail {
namespace {

// Sums of a 3-parameter linear least-squares problem whose rows are (u, v, 1) with right-hand
// side w: the normal matrix [uu uv u; uv vv v; u v n] and the vector (uw, vw, w). The
// circle fit's algebraic start (u, v = x, y; w = x^2 + y^2) and its Gauss-Newton steps
// (u, v = the unit vector from the centre; w = the residual) are both of this form.
struct NormalSums {
  double uu = 0, uv = 0, vv = 0, u = 0, v = 0, uw = 0, vw = 0, w = 0, n = 0;
  void add(double pu, double pv, double pw) {
    uu += pu * pu, uv += pu * pv, vv += pv * pv, u += pu, v += pv;
    uw += pu * pw, vw += pv * pw, w += pw, n += 1;
  }
  // Solves the problem of these sums plus k times other's.
  bool solve(const NormalSums& o, double k, Eigen::Vector3d* x) const {
    return solveSym3(
        {uu + k * o.uu, uv + k * o.uv, u + k * o.u, vv + k * o.vv, v + k * o.v, n + k * o.n},
        Eigen::Vector3d(uw + k * o.uw, vw + k * o.vw, w + k * o.w), x);
  }
};

}  // namespace

// Points from n_full on go to a second set of sums, so there is no product per point.
bool fitCircle(const double* xs, const double* ys, int n, int n_full, double rest_weight,
               double* cx, double* cy, double* r) {
  if (n < 5) return false;
  double mx = 0, my = 0;
  for (int i = 0; i < n; ++i) mx += xs[i], my += ys[i];
  mx /= n, my /= n;
  // x^2 + y^2 + D x + E y + F = 0: (x, y, 1) . (D, E, F) = -(x^2 + y^2).
  NormalSums kasa_full, kasa_rest;
  for (int i = 0; i < n; ++i) {
    const double x = xs[i] - mx, y = ys[i] - my;
    (i < n_full ? kasa_full : kasa_rest).add(x, y, x * x + y * y);
  }
  Eigen::Vector3d sol;  // -(D, E, F)
  if (!kasa_full.solve(kasa_rest, rest_weight, &sol)) return false;
  double a = 0.5 * sol[0], b = 0.5 * sol[1];
  double rr = a * a + b * b + sol[2];
  if (!(rr > 0)) return false;
  double rad = std::sqrt(rr);
  bool beyond_gate = true;  // some point of the last iteration was more than 1 px off
  bool converged = false;   // the last pass ended on a small enough step (below)
  for (int pass = 0; pass < 2 && (beyond_gate || !converged); ++pass) {
    const double gate = pass == 0 ? std::numeric_limits<double>::infinity() : 1.0;
    converged = false;
    for (int it = 0; it < 4; ++it) {
      double max_res = 0;
      // J = -(ux, uy, 1) with u the unit vector from the centre.
      NormalSums full, rest;
      for (int i = 0; i < n; ++i) {
        const double dx = xs[i] - mx - a, dy = ys[i] - my - b;
        const double d = std::sqrt(dx * dx + dy * dy);
        if (d < 1e-9) continue;
        const double res = d - rad;
        max_res = std::max(max_res, std::abs(res));
        if (std::abs(res) > gate) continue;
        const double inv = 1.0 / d;
        (i < n_full ? full : rest).add(dx * inv, dy * inv, res);
      }
      beyond_gate = max_res > 1.0;
      if (full.n + rest.n < 5) return false;
      Eigen::Vector3d step;
      if (!full.solve(rest, rest_weight, &step)) return false;
      a += step[0], b += step[1], rad += step[2];
      // Stop after a step below 0.1 px when no point can have left the 1 px gate (the next
      // step is smaller by about the residual-to-radius ratio, far below the centre's
      // noise), otherwise after one below 0.01 px.
      const double step2 = step.squaredNorm();
      if ((step2 < 0.01 && max_res + 2 * std::sqrt(step2) < 1.0) || step2 < 1e-4) {
        converged = true;
        break;
      }
    }
  }
  if (!(rad > 0.5) || !std::isfinite(a) || !std::isfinite(b)) return false;
  *cx = a + mx, *cy = b + my, *r = rad;
  return true;
}

// The silhouette is an ellipse elongated along the radial direction; the circle fit's
// radius lies between its semi-axes. With the centre fixed at the circle fit's (the
// ellipse is symmetric about it), x_u^2 / a^2 + x_v^2 / b^2 = 1 is linear in 1/a^2, 1/b^2.
double radialSemiAxis(const CameraModel& camera, const double* xs, const double* ys, int n,
                      double cx, double cy, double r) {
  const Eigen::Vector2d nc = camera.undistortPixel(Eigen::Vector2d(cx, cy));
  if (!(nc.norm() > 1e-9) || n < 8) return r;
  const Eigen::Vector2d u =
      Eigen::Vector2d(camera.fx_px * nc.x(), camera.fy_px * nc.y()).normalized();
  double s_uu = 0, s_uv = 0, s_vv = 0, s_u = 0, s_v = 0;
  for (int i = 0; i < n; ++i) {
    const double dx = xs[i] - cx, dy = ys[i] - cy;
    const double pu = dx * u.x() + dy * u.y(), pv = -dx * u.y() + dy * u.x();
    const double qu = pu * pu, qv = pv * pv;
    s_uu += qu * qu, s_uv += qu * qv, s_vv += qv * qv, s_u += qu, s_v += qv;
  }
  const double det = s_uu * s_vv - s_uv * s_uv;
  if (!(std::abs(det) > 1e-12 * s_uu * s_vv)) return r;
  const double A = (s_u * s_vv - s_v * s_uv) / det;
  if (!(A > 0)) return r;
  const double a = 1.0 / std::sqrt(A);
  return (a >= 0.8 * r && a <= 1.5 * r) ? a : r;
}

// A sphere's silhouette is the image of a circular cone around the ray to its centre. In
// the plane of the optical axis and that ray, the cone's two extreme rays lie at
// theta - alpha and theta + alpha from the axis, so the centre ray is at the mean of the
// two extreme angles, whatever the ball's size. The image centre of the ellipse is not.
Eigen::Vector2d sphereCorrected(const CameraModel& camera, const Eigen::Vector2d& c_px,
                                double r_px) {
  const Eigen::Vector2d nc = camera.undistortPixel(c_px);
  const double len = nc.norm();
  if (!(len > 1e-9) || !(r_px > 0)) return c_px;
  const Eigen::Vector2d dir = nc / len;
  const Eigen::Vector2d u_px =
      Eigen::Vector2d(camera.fx_px * dir.x(), camera.fy_px * dir.y()).normalized();
  const double rho1 = camera.undistortPixel(c_px - r_px * u_px).dot(dir);
  const double rho2 = camera.undistortPixel(c_px + r_px * u_px).dot(dir);
  const double phi = 0.5 * (std::atan(rho1) + std::atan(rho2));
  const Eigen::Vector2d corrected = camera.distortNormalized(std::tan(phi) * dir);
  // (Extremes at c +- r_px u: r_px is the radial semi-axis, see radialSemiAxis.)
  return corrected.allFinite() ? corrected : c_px;
}

}  // namespace pingpose::detector_detail
