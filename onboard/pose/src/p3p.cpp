#include "pingpose/pose/p3p.hpp"

#include <limits>

#include <Eigen/Geometry>
#include <cmath>

#include "pingpose/pose/polynomial.hpp"

namespace pingpose {

namespace {

// Notation of the paper (section 3.2). The intermediate frame I: origin midway between L
// and R, +y towards R, the x,y-plane through L, R and the camera P with P_x >= 0,
// z = x × y. All 2-D quantities below are in I's x,y-plane.
struct Setup {
  Eigen::Vector3d ez_cam;  // z_I in the camera frame
  double n = 0;            // tan gamma, signed
  double cos_b = 0, sin_b = 0;
  double x_C = 0;  // circle k: centre (x_C, 0), squared radius B2
  double B2 = 0;
  double x_B = 0, y_B = 0;  // B - C
  double e = 0;             // x of B in I (x_C + x_B), computed without cancellation
};

bool makeSetup(const Eigen::Vector3d& f_L, const Eigen::Vector3d& f_M, const Eigen::Vector3d& f_R,
               double h, double r_w, Setup* s) {
  if (!(h > 0) || !(r_w > 0) || !std::isfinite(h) || !std::isfinite(r_w)) return false;
  // The plane of rays l and r; for P_x >= 0 the vector P->L × P->R points along -z_I.
  const Eigen::Vector3d lr = f_L.cross(f_R);
  const double sin_a = lr.norm();
  const double cos_a = f_L.dot(f_R);
  if (!(sin_a > 1e-12)) return false;
  s->ez_cam = lr * (-1.0 / sin_a);
  // m' is m projected onto that plane; gamma is signed by the side of the plane M is on.
  const double m_z = f_M.dot(s->ez_cam);
  const double m_par2 = f_M.squaredNorm() - m_z * m_z;
  if (!(m_par2 > 1e-20)) return false;
  const double m_par = std::sqrt(m_par2);
  s->n = m_z / m_par;
  // beta: signed angle from r to m' about z_I (f_R lies in the plane, so f_R.m' = f_R.f_M).
  s->cos_b = f_R.dot(f_M) / m_par;
  s->sin_b = f_R.cross(f_M).dot(s->ez_cam) / m_par;
  // Inscribed angle alpha over LR: C = (h / tan alpha, 0). B is R rotated about C by
  // 2 beta, in the sense that takes r to m' (docs/estimator-math.md item 3).
  s->x_C = h * cos_a / sin_a;
  s->B2 = s->x_C * s->x_C + h * h;
  const double cos_2b = s->cos_b * s->cos_b - s->sin_b * s->sin_b;
  const double sin_2b = 2.0 * s->cos_b * s->sin_b;
  s->x_B = -cos_2b * s->x_C - sin_2b * h;
  s->y_B = -sin_2b * s->x_C + cos_2b * h;
  s->e = 2.0 * s->sin_b * (s->x_C * s->sin_b - h * s->cos_b);
  return std::isfinite(s->x_C) && std::isfinite(s->n);
}

// The corrected quartic (docs/estimator-math.md item 1) is
//   |BM'|^2 (x_M^2 - r_w^2) + tan^2(gamma) (B^2 - x^2)^2 = 0,  x = x_M - x_C,
// since d(P, M') = |B^2 - x^2| / |BM'|. The paper writes it in x, whose roots sit near -x_C
// (up to 2 m at 3.5 m range) where its coefficients cancel to a few digits; two solutions
// can differ by 1e-4 in the root but by metres in position, so it is solved in x_M instead:
// the same polynomial, Taylor-shifted by x_C, with B^2 - x^2 = h^2 + 2 x_C x_M - x_M^2 and
// |BM'|^2 = (x_M - e)^2 + y_B^2.
std::array<double, 5> quarticInXm(const Setup& s, double h, double r_w) {
  const double g = s.e * s.e + s.y_B * s.y_B;
  const double r2 = r_w * r_w;
  const double n2 = s.n * s.n;
  const double h2 = h * h;
  return {-r2 * g + n2 * h2 * h2, 2.0 * s.e * r2 + 4.0 * n2 * s.x_C * h2,
          g - r2 + n2 * (4.0 * s.x_C * s.x_C - 2.0 * h2), -2.0 * s.e - 4.0 * n2 * s.x_C, 1.0 + n2};
}

}  // namespace

P3PQuartic p3pQuartic(const Eigen::Vector3d& f_L, const Eigen::Vector3d& f_M,
                      const Eigen::Vector3d& f_R, double half_base_m, double offset_m) {
  P3PQuartic q;
  Setup s;
  if (!makeSetup(f_L, f_M, f_R, half_base_m, offset_m, &s)) return q;
  const double n2 = s.n * s.n;
  const double v = s.x_C * s.x_C - offset_m * offset_m;
  q.valid = true;
  q.x_C_m = s.x_C;
  q.paper_x = {v * s.B2 + n2 * s.B2 * s.B2, 2.0 * (s.x_C * s.B2 - v * s.x_B),
               v + (1.0 - 2.0 * n2) * s.B2 - 4.0 * s.x_C * s.x_B, 2.0 * (s.x_C - s.x_B), 1.0 + n2};
  q.solved_x_M = quarticInXm(s, half_base_m, offset_m);
  return q;
}

int solveP3P(const Eigen::Vector3d& f_L, const Eigen::Vector3d& f_M, const Eigen::Vector3d& f_R,
             double half_base_m, double offset_m, std::array<P3PSolution, 4>* solutions,
             bool include_near_roots) {
  const double h = half_base_m;
  const double r_w = offset_m;
  Setup s;
  if (!makeSetup(f_L, f_M, f_R, h, r_w, &s)) return 0;
  const Eigen::Vector3d& ez_cam = s.ez_cam;
  const double n = s.n, cos_b = s.cos_b, sin_b = s.sin_b, x_C = s.x_C, y_B = s.y_B, e = s.e;
  const std::array<double, 5> c = quarticInXm(s, h, r_w);
  // Every real root has |x_M| <= r_w (x_M^2 = r_w^2 - n^2 d^2), which brackets them all.
  std::array<double, 4> roots{};
  double near_root = std::numeric_limits<double>::quiet_NaN();
  int num_roots = realQuarticRootsInInterval(c, -r_w, r_w, &roots, nullptr,
                                             include_near_roots ? &near_root : nullptr);
  const int num_exact = num_roots;
  if (std::isfinite(near_root) && num_roots < 4) roots[num_roots++] = near_root;

  // Camera-frame triad of I's in-plane direction P->R and its normal.
  const Eigen::Vector3d b_cam = ez_cam.cross(f_R);
  Eigen::Matrix3d A_cam;
  A_cam.col(0) = f_R;
  A_cam.col(1) = b_cam;
  A_cam.col(2) = ez_cam;

  int count = 0;
  for (int i = 0; i < num_roots; ++i) {
    const bool exact = i < num_exact;
    const double x_M = roots[i];
    const double x = x_M - x_C;
    // P is the second intersection of line B M' with k: P = B + t (M' - B) with
    // t = 1 + k_pow, k_pow = (B^2 - x^2) / |BM'|^2 (B^2 - x^2 is M's power w.r.t. k).
    const double bm_x = x_M - e;
    const double bm2 = bm_x * bm_x + y_B * y_B;
    if (!(bm2 > 1e-24 * s.B2)) continue;
    const double k_pow = (h * h + x_M * (2.0 * x_C - x_M)) / bm2;
    const double p_x = x_M + k_pow * bm_x;  // absolute x in I
    const double p_y = -k_pow * y_B;
    if (!(p_x > 0)) continue;  // P on the arc of k where L R subtends pi - alpha
    // M' must lie along +m', i.e. where r rotated by beta points (M in front of the camera).
    const double a_x = -p_x, a_y = h - p_y;  // P -> R
    const double a_norm = std::sqrt(a_x * a_x + a_y * a_y);
    const double mdir_x = cos_b * a_x - sin_b * a_y;
    const double mdir_y = sin_b * a_x + cos_b * a_y;
    const double pm_x = -k_pow * bm_x, pm_y = k_pow * y_B;  // P -> M'
    if (!(mdir_x * pm_x + mdir_y * pm_y > 0)) continue;
    // z_M from d(P, M') itself with signed gamma (docs/estimator-math.md item 2).
    const double d_pm = std::abs(k_pow) * std::sqrt(bm2);
    const double z_M = d_pm * n;
    const double r_M = std::sqrt(x_M * x_M + z_M * z_M);
    // Not a root of the real problem; a near root only has to be roughly on circle w.
    if (!(std::abs(r_M - r_w) <= (exact ? 1e-4 : 0.25) * r_w)) continue;
    // delta = atan2(z_M, x_M): the canonical frame is I rotated about y so M = (r_w, 0, 0).
    // R_camera_canonical = A_cam A_int^T R_can_int^T, with A_int the rotation about z_I that
    // takes x_I to P->R and R_can_int = [cd 0 sd; 0 1 0; -sd 0 cd]; the last two written out.
    const double ir = 1.0 / r_M, ia = 1.0 / a_norm;
    const double cd = x_M * ir, sd = z_M * ir;
    const double ux = a_x * ia, uy = a_y * ia;
    Eigen::Matrix3d M;
    M << ux * cd, uy, -ux * sd,  //
        -uy * cd, ux, uy * sd,   //
        sd, 0.0, cd;
    P3PSolution& out = (*solutions)[count++];
    out.R_camera_canonical.noalias() = A_cam * M;
    out.position_canonical_m = Eigen::Vector3d(p_x * cd, p_y, -p_x * sd);
    out.root = x;
    out.exact = exact;
  }
  return count;
}

}  // namespace pingpose
