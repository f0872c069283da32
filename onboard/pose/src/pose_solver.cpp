#include "pingpose/pose/pose_solver.hpp"
#include "pingpose/pose/pose_fields.hpp"

#include <cassert>
#include <cmath>
#include <limits>

#include "pingpose/common/simd.hpp"
#include "pingpose/common/sym3.hpp"
#include "pingpose/pose/detail/lanes.hpp"
#include "pingpose/pose/p3p.hpp"

namespace pingpose {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Closer than this the two detections are one ball seen twice, or the pose is unusable.
constexpr double kMinSeparationPx = 0.5;
// All four within this of one line: the camera is (nearly) in the pattern plane.
constexpr double kCollinearPx = 0.5;
// Round trip of the undistortion; worse means the pixel has no preimage in front of the lens.
constexpr double kUndistortTolerancePx = 1e-3;
// A candidate is given up once, after its first step, its Gauss-Newton model predicts no
// squared error below kHopelessFactor * best + kHopelessPx2, best being the smallest of the
// candidates refined before it: it cannot win (docs/benchmarks.md has what it saves).
constexpr double kHopelessFactor = 1.5;
constexpr double kHopelessPx2 = 0.3;

using detail::distortWithJacobian;
using detail::Lanes;
using detail::laneSum;

// Inverse through the adjugate. False unless positive definite (Sylvester's criterion,
// judged relative to the largest diagonal entry).
[[gnu::always_inline]] inline bool invertSpd3(const Sym3& m, Sym3* inv) {
  double det;
  const Sym3 c = adjugate(m, &det);
  const double tiny = 1e-14 * std::max(m.xx, std::max(m.yy, m.zz));
  if (!(m.xx > tiny && c.zz > tiny * tiny && det > tiny * tiny * tiny)) return false;
  const double id = 1.0 / det;
  *inv = {c.xx * id, c.xy * id, c.xz * id, c.yy * id, c.yz * id, c.zz * id};
  return true;
}

// x = -H^-1 g for the symmetric positive definite H = [A B; B^T C] (upper triangle given),
// by elimination of the translation block C: (A - B C^-1 B^T) x_w = -g_w + B C^-1 g_t,
// x_t = -C^-1 (g_t + B^T x_w). Written out: Eigen's LLT/LDLT run their dynamic-size block
// code even for a fixed 6x6, and a 6x6 LDL^T is one long chain of dependent divisions.
[[gnu::always_inline]] inline bool solveNormalEquations(const double (&H)[6][6],
                                                        const double (&g)[6], double (&x)[6]) {
  Sym3 ci;
  if (!invertSpd3({H[3][3], H[3][4], H[3][5], H[4][4], H[4][5], H[5][5]}, &ci)) return false;
  const double C[3][3] = {{ci.xx, ci.xy, ci.xz}, {ci.xy, ci.yy, ci.yz}, {ci.xz, ci.yz, ci.zz}};
  double BC[3][3];  // B C^-1
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      BC[r][c] = H[r][3] * C[0][c] + H[r][4] * C[1][c] + H[r][5] * C[2][c];
  const auto schur = [&](int r, int c) {
    return H[r][c] - (BC[r][0] * H[c][3] + BC[r][1] * H[c][4] + BC[r][2] * H[c][5]);
  };
  Sym3 si;
  if (!invertSpd3({schur(0, 0), schur(0, 1), schur(0, 2), schur(1, 1), schur(1, 2), schur(2, 2)},
                  &si))
    return false;
  double rw[3];
  for (int r = 0; r < 3; ++r) rw[r] = -g[r] + BC[r][0] * g[3] + BC[r][1] * g[4] + BC[r][2] * g[5];
  x[0] = si.xx * rw[0] + si.xy * rw[1] + si.xz * rw[2];
  x[1] = si.xy * rw[0] + si.yy * rw[1] + si.yz * rw[2];
  x[2] = si.xz * rw[0] + si.yz * rw[1] + si.zz * rw[2];
  double rt[3];
  for (int r = 0; r < 3; ++r)
    rt[r] = g[3 + r] + H[0][3 + r] * x[0] + H[1][3 + r] * x[1] + H[2][3 + r] * x[2];
  bool finite = true;
  for (int r = 0; r < 3; ++r) {
    x[3 + r] = -(C[r][0] * rt[0] + C[r][1] * rt[1] + C[r][2] * rt[2]);
    finite = finite && std::isfinite(x[r]) && std::isfinite(x[3 + r]);
  }
  return finite;
}

// The rotation of the quaternion (w, x, y, z), which need not be of unit length.
[[gnu::always_inline]] inline Eigen::Matrix3d rotationOfQuaternion(double w, double x, double y,
                                                                   double z) {
  const double s = 2.0 / (w * w + x * x + y * y + z * z);
  Eigen::Matrix3d R;
  R << 1.0 - s * (y * y + z * z), s * (x * y - w * z), s * (x * z + w * y),  //
      s * (x * y + w * z), 1.0 - s * (x * x + z * z), s * (y * z - w * x),   //
      s * (x * z - w * y), s * (y * z + w * x), 1.0 - s * (x * x + y * y);
  return R;
}

// Squared distance of point p from the line through a and b, times |b - a|^2 (a != b).
double scaledSquaredDistanceFromLine(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                                     const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const Eigen::Vector2d q = p - a;
  const double cross = d.x() * q.y() - d.y() * q.x();
  return cross * cross;
}

}  // namespace

std::optional<std::string> PoseConfig::validate() const {
  return checkRanges(*this);
}

struct PoseSolver::Candidate {
  bool found = false;
  bool refined = false;
  Eigen::Isometry3d T_camera_pattern;  // read only when found (no fill per candidate)
  double eps = kInf;
  double sse = kInf;  // sum of squared reprojection errors, px^2
  std::array<Eigen::Vector2d, 4> reprojected;
};

bool distinctPoses(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  if ((a.translation() - b.translation()).squaredNorm() >= kDistinctPoseM * kDistinctPoseM)
    return true;
  // cos(angle) = (trace(Ra^T Rb) - 1) / 2.
  const double c = 0.5 * ((a.linear().transpose() * b.linear()).trace() - 1.0);
  return c <= std::cos(kDistinctPoseRad);
}

PoseSolver::PoseSolver(const CameraModel& camera, const Pattern& pattern, const PoseConfig& config)
    : camera_(camera), pattern_(pattern), config_(config) {
  assert(!camera_.validate());
  assert(!pattern_.validate());
  assert(!config_.validate());
  distorted_ = camera_.hasDistortion();
  sort_order_ = pattern_.sortOrder();
  T_canonical_pattern_ = pattern_.T_pattern_canonical().inverse(Eigen::Isometry);
  canonical_is_pattern_ = T_canonical_pattern_.linear() == Eigen::Matrix3d::Identity();
  half_base_m_ = 0.5 * (pattern_.marker(MarkerId::R) - pattern_.marker(MarkerId::L)).norm();
  // validate() keeps M within 0.5 mm of the bisector; refinement absorbs the rest.
  offset_m_ = (T_canonical_pattern_ * pattern_.marker(MarkerId::M)).x();
}

void PoseSolver::setConfig(const PoseConfig& c) {
  assert(!c.validate());
  config_ = c;
}

bool PoseSolver::project(const Eigen::Vector3d& X, Eigen::Vector2d* uv) const {
  if (distorted_) return camera_.project(X, uv);
  if (!(X.z() > 1e-9)) return false;
  const double iz = 1.0 / X.z();
  *uv = camera_.pixelOfNormalized(Eigen::Vector2d(X.x() * iz, X.y() * iz));
  return true;
}

double PoseSolver::reprojectionError(const Eigen::Isometry3d& T_camera_pattern,
                                     const std::array<Eigen::Vector2d, 4>& image_px,
                                     std::array<Eigen::Vector2d, 4>* reprojected,
                                     bool* in_front) const {
  double eps = 0;
  *in_front = true;
  for (int i = 0; i < 4; ++i) {
    Eigen::Vector2d& uv = (*reprojected)[i];
    if (!project(T_camera_pattern * pattern_.markers_m[i], &uv)) {
      *in_front = false;
      return kInf;
    }
    eps += (uv - image_px[i]).norm();
  }
  return eps;
}

bool PoseSolver::evaluateAssignment(const std::array<Eigen::Vector2d, 4>& image_px,
                                    const std::array<Eigen::Vector3d, 4>& bearings,
                                    double give_up_s_px, Candidate* best, int* num_exact,
                                    double* alternative_sse) const {
  const bool robust = config_.root_policy == RootPolicy::kRobust;
  std::array<P3PSolution, 4> solutions;
  const int n = solveP3P(bearings[0], bearings[1], bearings[2], half_base_m_, offset_m_, &solutions,
                         /*include_near_roots=*/robust);
  int exact = 0;
  for (int k = 0; k < n; ++k) exact += solutions[k].exact;
  const int considered = robust ? n : std::min(exact, 1);
  best->found = false;
  *num_exact = exact;
  *alternative_sse = kInf;
  // Every solution's pose and its reprojection; L, M and R reproject exactly for an exact
  // P3P solution, so S tells them apart.
  std::array<Candidate, 4> cands;
  std::array<double, 4> s2_px;  // squared S error (squared eps for a near solution)
  int num = 0;
  double best_s2_px = kInf;
  for (int k = 0; k < considered; ++k) {
    // T_camera_pattern = T_canonical_camera^-1 T_canonical_pattern.
    const Eigen::Matrix3d& Rcc = solutions[k].R_camera_canonical;
    Candidate& c = cands[num];
    if (canonical_is_pattern_)
      c.T_camera_pattern.linear() = Rcc;
    else
      c.T_camera_pattern.linear().noalias() = Rcc * T_canonical_pattern_.linear();
    c.T_camera_pattern.translation().noalias() =
        Rcc * (T_canonical_pattern_.translation() - solutions[k].position_canonical_m);
    // An exact solution needs only S here (the refinement or the pick below reprojects all
    // four); a near one is judged on all four.
    bool in_front = true;
    for (int i = 0; i < 4; ++i)
      in_front = in_front && c.T_camera_pattern.linear().row(2).dot(pattern_.markers_m[i]) +
                                     c.T_camera_pattern.translation().z() >
                                 1e-9;
    if (!in_front) continue;
    // (A distortion model can have a pole in front of the camera, so with distortion all
    // four are reprojected here.)
    if (solutions[k].exact && !distorted_) {
      Eigen::Vector2d s;
      if (!project(c.T_camera_pattern * pattern_.markers_m[3], &s)) continue;
      s2_px[num] = (s - image_px[3]).squaredNorm();
      c.eps = kInf;  // not reprojected yet
    } else {
      c.eps = reprojectionError(c.T_camera_pattern, image_px, &c.reprojected, &in_front);
      if (!std::isfinite(c.eps)) continue;
      s2_px[num] =
          solutions[k].exact ? (c.reprojected[3] - image_px[3]).squaredNorm() : c.eps * c.eps;
    }
    if (!std::isfinite(s2_px[num])) continue;
    c.found = true;
    best_s2_px = std::min(best_s2_px, s2_px[num]);
    ++num;
  }
  if (num == 0 || !(best_s2_px <= give_up_s_px * give_up_s_px)) return false;
  const bool refining = config_.refine && config_.refine_iterations > 0;
  // Under pixel noise two solutions can reproject S almost equally well (a small planar
  // pattern seen from afar), and a near solution is no exact P3P solution at all: refine
  // every plausible candidate on all four markers and keep the smallest squared error.
  // Best S first (the likeliest winner, docs/benchmarks.md), so the later ones can be given
  // up early.
  std::array<int, 4> order{0, 1, 2, 3};
  for (int i = 1; i < num; ++i)
    for (int j = i; j > 0 && s2_px[order[j]] < s2_px[order[j - 1]]; --j)
      std::swap(order[j], order[j - 1]);
  // Refined are those with S error <= 3 best + 3 px.
  const double plausible_s_px = 3.0 * std::sqrt(best_s2_px) + 3.0;
  const double plausible_s2_px = plausible_s_px * plausible_s_px;
  double best_sse = kInf;
  std::array<const std::array<Eigen::Vector2d, 4>*, 4> optima{};
  int num_optima = 0;
  RefineOptions options;
  options.max_iterations = config_.refine_iterations;
  std::array<int, 4> scored{};
  int num_scored = 0;
  for (int o = 0; o < num; ++o) {
    const int k = order[o];
    Candidate& c = cands[k];
    if (refining && robust && !(s2_px[k] <= plausible_s2_px)) continue;
    if (!refining && s2_px[k] > best_s2_px) continue;
    double sse = 0;
    if (refining) {
      options.give_up_above_sse_px2 = kHopelessFactor * best_sse + kHopelessPx2;
      options.known_optima = {optima.data(), static_cast<std::size_t>(num_optima)};
      const RefineStats stats = refine(image_px, options, &c.T_camera_pattern, &c.reprojected);
      c.refined = stats.improved;
      c.eps = stats.eps_px;
      sse = stats.sse_px2;
      if (stats.converged) optima[num_optima++] = &c.reprojected;
    } else {
      bool in_front = false;
      if (!std::isfinite(c.eps))
        c.eps = reprojectionError(c.T_camera_pattern, image_px, &c.reprojected, &in_front);
      for (int i = 0; i < 4; ++i) sse += (c.reprojected[i] - image_px[i]).squaredNorm();
    }
    if (!std::isfinite(sse)) continue;
    c.sse = sse;
    scored[num_scored++] = k;
    if (sse < best_sse) {
      best_sse = sse;
      *best = c;
    }
  }
  // A candidate given up early reports the best squared error it visited, an upper bound of
  // its basin's optimum.
  for (int o = 0; o < num_scored; ++o) {
    const Candidate& c = cands[scored[o]];
    if (c.sse < *alternative_sse && distinctPoses(c.T_camera_pattern, best->T_camera_pattern))
      *alternative_sse = c.sse;
  }
  return best->found;
}

namespace {

// refinePose() for a camera with (kDistorted) or without distortion: perturbations of the
// camera-frame points about their centroid (below); eps, a sum of distances, is only
// reported. Returns stats->improved.
template <bool kDistorted>
PINGPOSE_TARGET_CLONES("avx2", "default")
bool gaussNewton(const CameraModel& cam, const std::array<Eigen::Vector3d, 4>& markers,
                 const std::array<Eigen::Vector2d, 4>& image_px, const RefineOptions& options,
                 Eigen::Isometry3d* T_camera_pattern, std::array<Eigen::Vector2d, 4>* reprojected,
                 RefineStats* stats) {
  // The options in locals: the outputs written through pointers could alias them.
  const int iterations = options.max_iterations;
  const double min_gain = options.min_relative_gain;
  const double min_step2 = options.min_step_squared;
  const double hopeless_sse = options.give_up_above_sse_px2;
  const double same_basin_px2 = options.same_basin_px2;
  const Lanes mx = {markers[0].x(), markers[1].x(), markers[2].x(), markers[3].x()};
  const Lanes my = {markers[0].y(), markers[1].y(), markers[2].y(), markers[3].y()};
  const Lanes mz = {markers[0].z(), markers[1].z(), markers[2].z(), markers[3].z()};
  const Lanes ix = {image_px[0].x(), image_px[1].x(), image_px[2].x(), image_px[3].x()};
  const Lanes iy = {image_px[0].y(), image_px[1].y(), image_px[2].y(), image_px[3].y()};
  // The state: the markers' camera-frame positions, moved by each step, and the rotation
  // since the start as an unnormalised quaternion (cheaper per step than a rotation matrix
  // and a translation; the pose is built once, at the end).
  const Eigen::Matrix3d& R0 = T_camera_pattern->linear();
  const Eigen::Vector3d& t0 = T_camera_pattern->translation();
  Lanes X = R0(0, 0) * mx + R0(0, 1) * my + R0(0, 2) * mz + t0.x();
  Lanes Y = R0(1, 0) * mx + R0(1, 1) * my + R0(1, 2) * mz + t0.y();
  Lanes Z = R0(2, 0) * mx + R0(2, 1) * my + R0(2, 2) * mz + t0.z();
  double qw = 1, qx = 0, qy = 0, qz = 0;
  double start_sse = kInf, best_sse = kInf, prev_sse = kInf;
  double prev_gain = 0, last_gain = 0;  // predicted gains of the last two steps
  double best_q[4] = {1, 0, 0, 0};
  Lanes best_X{}, best_Y{}, best_Z{};
  Lanes best_u{}, best_v{}, best_r2{};
  Lanes opt_u[3], opt_v[3];
  const int num_optima = static_cast<int>(std::min<std::size_t>(options.known_optima.size(), 3));
  for (int j = 0; j < num_optima; ++j) {
    const auto& o = *options.known_optima[j];
    opt_u[j] = Lanes{o[0].x(), o[1].x(), o[2].x(), o[3].x()};
    opt_v[j] = Lanes{o[0].y(), o[1].y(), o[2].y(), o[3].y()};
  }
  bool converged = false;
  int steps = 0;
  // Each pass scores the pose first and builds the normal equations only when it goes on.
  for (int it = 0; it <= iterations; ++it) {
    if (!(Z[0] > 1e-9 && Z[1] > 1e-9 && Z[2] > 1e-9 && Z[3] > 1e-9)) break;
    const Lanes iz = 1.0 / Z;
    const Lanes xn = X * iz, yn = Y * iz;
    Lanes u, v, j00, j01, j10, j11;
    if constexpr (kDistorted) {
      distortWithJacobian(cam, xn, yn, &u, &v, &j00, &j01, &j10, &j11);
    } else {
      u = cam.fx_px * xn + cam.cx_px;
      v = cam.fy_px * yn + cam.cy_px;
    }
    const Lanes ru = u - ix, rv = v - iy;
    const Lanes r2 = ru * ru + rv * rv;
    const double sse = laneSum(r2);
    if (!std::isfinite(sse)) break;
    if (it == 0) start_sse = sse;
    if (sse < best_sse) {
      best_sse = sse;
      best_q[0] = qw, best_q[1] = qx, best_q[2] = qy, best_q[3] = qz;
      best_X = X, best_Y = Y, best_Z = Z;
      best_u = u, best_v = v, best_r2 = r2;
    }
    // Stop once the last step gained less than min_gain of the squared error.
    // (A step that raised the error overshot: the best point, the one before, is then no
    // minimum, and a later candidate passing it must not be stopped as in a known basin.)
    if (sse >= prev_sse * (1.0 - min_gain)) {
      converged = sse <= prev_sse;
      break;
    }
    if (it == iterations) break;
    bool visited = false;
    for (int j = 0; j < num_optima; ++j) {
      const Lanes du = u - opt_u[j], dv = v - opt_v[j];
      visited = visited || laneSum(du * du + dv * dv) < same_basin_px2;
    }
    if (visited) break;
    // Gains shrink geometrically (linear convergence): two steps with gains G0, G1 predict
    // a next gain of G1^2 / G0; below the threshold it would not be taken, so neither is
    // the pass that builds it.
    if (prev_gain > 0 && last_gain * last_gain < min_gain * sse * prev_gain) {
      converged = true;
      break;
    }
    prev_sse = sse;
    // Jacobian rows d uv_k / d(w, d) = (d uv_k / d X_c) [-[X_c - c]x | I] for a rotation
    // about the markers' centroid c (about the camera centre, rotation and translation
    // would be nearly the same motion of a distant pattern); the pinhole's
    // d u / d X_c = fx / Z (1, 0, -xn), d v / d X_c = fy / Z (0, 1, -yn).
    const Eigen::Vector3d c(0.25 * laneSum(X), 0.25 * laneSum(Y), 0.25 * laneSum(Z));
    const Lanes Xc = X - c.x(), Yc = Y - c.y(), Zc = Z - c.z();
    // Normal equations, upper triangle only.
    double H[6][6], g[6];
    if constexpr (kDistorted) {
      // a0..a2 = d u / d X_c, b0..b2 = d v / d X_c.
      const Lanes a0 = j00 * iz, a1 = j01 * iz, b0 = j10 * iz, b1 = j11 * iz;
      const Lanes a2 = -(a0 * xn + a1 * yn), b2 = -(b0 * xn + b1 * yn);
      const Lanes ju[6] = {a2 * Yc - a1 * Zc, a0 * Zc - a2 * Xc, a1 * Xc - a0 * Yc, a0, a1, a2};
      const Lanes jv[6] = {b2 * Yc - b1 * Zc, b0 * Zc - b2 * Xc, b1 * Xc - b0 * Yc, b0, b1, b2};
      for (int a = 0; a < 6; ++a) {
        g[a] = laneSum(ju[a] * ru + jv[a] * rv);
        for (int b = a; b < 6; ++b) H[a][b] = laneSum(ju[a] * ju[b] + jv[a] * jv[b]);
      }
    } else {
      // The pinhole's rows with their common factors taken out, ju = fx/Z p and
      // jv = fy/Z q: p = (-xn Yc, Zc + xn Xc, -Yc, 1, 0, -xn), q = (-yn Yc - Zc, yn Xc, Xc,
      // 0, 1, -yn). Their zeros and ones are left out below (a product with a zero is no
      // zero in IEEE arithmetic, so the compiler would not drop it).
      const Lanes su = cam.fx_px * iz, sv = cam.fy_px * iz;
      const Lanes A = su * su, B = sv * sv;
      const Lanes pu = su * ru, pv = sv * rv;                   // weighted residuals
      const Lanes p[4] = {-(xn * Yc), Zc + xn * Xc, -Yc, -xn};  // components 0, 1, 2, 5
      const Lanes q[4] = {-(yn * Yc) - Zc, yn * Xc, Xc, -yn};
      constexpr int kIdx[4] = {0, 1, 2, 5};
      Lanes Ap[4], Bq[4];
      for (int a = 0; a < 4; ++a) {
        Ap[a] = A * p[a];
        Bq[a] = B * q[a];
      }
      for (int a = 0; a < 4; ++a) {
        const int ia = kIdx[a];
        g[ia] = laneSum(pu * p[a] + pv * q[a]);
        for (int b = a; b < 4; ++b) H[ia][kIdx[b]] = laneSum(Ap[a] * p[b] + Bq[a] * q[b]);
        if (ia < 3) {
          H[ia][3] = laneSum(Ap[a]);
          H[ia][4] = laneSum(Bq[a]);
        }
      }
      g[3] = laneSum(pu);
      g[4] = laneSum(pv);
      H[3][3] = laneSum(A);
      H[3][4] = 0.0;
      H[4][4] = laneSum(B);
      H[3][5] = laneSum(Ap[3]);
      H[4][5] = laneSum(Bq[3]);
    }
    double delta[6];
    if (!solveNormalEquations(H, g, delta)) break;
    // The linear model predicts a gain of g^T H^-1 g = -g.delta; below the stopping
    // threshold the step is not worth a pass to score it.
    double gain = 0;
    for (int a = 0; a < 6; ++a) gain -= g[a] * delta[a];
    if (gain < min_gain * sse) {
      converged = true;
      break;
    }
    prev_gain = last_gain;
    last_gain = gain;
    // After the first step the model is good enough to give up a basin that cannot win.
    if (it >= 1 && sse - gain > hopeless_sse) break;
    // X_c -> dR (X_c - c) + c + d, dR the rotation of the quaternion (1, w / 2): exp(w) to
    // second order and no trigonometry (a Gauss-Newton step needs a retraction, not the
    // exponential itself).
    const double hx = 0.5 * delta[0], hy = 0.5 * delta[1], hz = 0.5 * delta[2];
    const Eigen::Matrix3d dR = rotationOfQuaternion(1.0, hx, hy, hz);
    const double ex = c.x() + delta[3], ey = c.y() + delta[4], ez = c.z() + delta[5];
    X = dR(0, 0) * Xc + dR(0, 1) * Yc + dR(0, 2) * Zc + ex;
    Y = dR(1, 0) * Xc + dR(1, 1) * Yc + dR(1, 2) * Zc + ey;
    Z = dR(2, 0) * Xc + dR(2, 1) * Yc + dR(2, 2) * Zc + ez;
    // q -> (1, h) q.
    const double nw = qw - (hx * qx + hy * qy + hz * qz);
    const double nx = qx + qw * hx + (hy * qz - hz * qy);
    const double ny = qy + qw * hy + (hz * qx - hx * qz);
    const double nz = qz + qw * hz + (hx * qy - hy * qx);
    qw = nw, qx = nx, qy = ny, qz = nz;
    ++steps;
    // Converged; the last update is not worth another pass.
    double step2 = 0;
    for (double d : delta) step2 += d * d;
    if (step2 < min_step2) {
      converged = true;
      break;
    }
  }
  stats->iterations = steps;
  stats->initial_sse_px2 = start_sse;
  stats->sse_px2 = best_sse;
  stats->converged = converged;
  stats->improved = best_sse < start_sse;
  if (!(best_sse < kInf)) return false;
  // R = dR_total R0; t from the markers' centroid, c_camera = R c_pattern + t.
  const Eigen::Matrix3d R = rotationOfQuaternion(best_q[0], best_q[1], best_q[2], best_q[3]) * R0;
  const Eigen::Vector3d c_camera(0.25 * laneSum(best_X), 0.25 * laneSum(best_Y),
                                 0.25 * laneSum(best_Z));
  const Eigen::Vector3d c_pattern(0.25 * laneSum(mx), 0.25 * laneSum(my), 0.25 * laneSum(mz));
  T_camera_pattern->translation() = c_camera - R * c_pattern;
  T_camera_pattern->linear() = R;
  double eps = 0;
  for (int i = 0; i < 4; ++i) {
    (*reprojected)[i] = Eigen::Vector2d(best_u[i], best_v[i]);
    eps += std::sqrt(best_r2[i]);
  }
  stats->eps_px = eps;
  return stats->improved;
}

}  // namespace

RefineStats refinePose(const CameraModel& camera, const std::array<Eigen::Vector3d, 4>& markers_m,
                       const std::array<Eigen::Vector2d, 4>& image_px, const RefineOptions& options,
                       Eigen::Isometry3d* T_camera_pattern,
                       std::array<Eigen::Vector2d, 4>* reprojected_px) {
  RefineStats stats;
  if (camera.hasDistortion())
    gaussNewton<true>(camera, markers_m, image_px, options, T_camera_pattern, reprojected_px,
                      &stats);
  else
    gaussNewton<false>(camera, markers_m, image_px, options, T_camera_pattern, reprojected_px,
                       &stats);
  return stats;
}

RefineStats PoseSolver::refine(const std::array<Eigen::Vector2d, 4>& image_px,
                               const RefineOptions& options, Eigen::Isometry3d* T_camera_pattern,
                               std::array<Eigen::Vector2d, 4>* reprojected) const {
  RefineStats stats;
  if (distorted_)
    gaussNewton<true>(camera_, pattern_.markers_m, image_px, options, T_camera_pattern, reprojected,
                      &stats);
  else
    gaussNewton<false>(camera_, pattern_.markers_m, image_px, options, T_camera_pattern,
                       reprojected, &stats);
  return stats;
}

PoseEstimate PoseSolver::solve(const std::array<Eigen::Vector2d, 4>& points_px,
                               double give_up_s_px) const {
  PoseEstimate est;
  for (const auto& p : points_px) {
    if (!p.allFinite()) {
      est.reason = "a marker position is not finite";
      return est;
    }
  }
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j)
      if ((points_px[i] - points_px[j]).squaredNorm() < kMinSeparationPx * kMinSeparationPx) {
        est.reason = "two marker positions coincide";
        return est;
      }

  // Undistorted normalised coordinates; a pixel the lens model cannot reach (beyond the
  // fold of a strong barrel distortion, say) corresponds to no ray in front of the camera.
  std::array<Eigen::Vector2d, 4> xy;
  std::array<Eigen::Vector3d, 4> bearing_in;
  for (int i = 0; i < 4; ++i) {
    xy[i] =
        distorted_ ? camera_.undistortPixel(points_px[i]) : camera_.normalizedOfPixel(points_px[i]);
    if (!xy[i].allFinite() ||
        (distorted_ &&
         !((camera_.distortNormalized(xy[i]) - points_px[i]).norm() <= kUndistortTolerancePx))) {
      est.reason =
          "a marker position maps to no ray in front of the camera (outside the lens model)";
      return est;
    }
    bearing_in[i] = Eigen::Vector3d(xy[i].x(), xy[i].y(), 1.0).normalized();
  }

  // Collinear images: the camera is in the pattern plane and the P3P is degenerate. Measured
  // in undistorted pixels from the line through the two points farthest apart.
  {
    int ia = 0, ib = 1;
    double dmax = -1;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) {
        const double d = (xy[i] - xy[j]).squaredNorm();
        if (d > dmax) {
          dmax = d;
          ia = i;
          ib = j;
        }
      }
    // max distance * fx < kCollinearPx, in squares (dmax = |xy[ib] - xy[ia]|^2).
    double off2 = 0;
    for (int i = 0; i < 4; ++i)
      if (i != ia && i != ib)
        off2 = std::max(off2, scaledSquaredDistanceFromLine(xy[i], xy[ia], xy[ib]));
    const double limit = kCollinearPx / camera_.fx_px;
    if (off2 < limit * limit * dmax) {
      est.reason = "the marker positions are collinear (camera in the pattern plane)";
      return est;
    }
  }

  // Sort along the configured axis (ascending key).
  const bool along_u =
      config_.sort_axis == SortAxis::kUAscending || config_.sort_axis == SortAxis::kUDescending;
  const double sign =
      config_.sort_axis == SortAxis::kUDescending || config_.sort_axis == SortAxis::kVDescending
          ? -1.0
          : 1.0;
  std::array<double, 4> key, across;
  for (int i = 0; i < 4; ++i) {
    key[i] = sign * (along_u ? xy[i].x() : xy[i].y());
    across[i] = along_u ? xy[i].y() : xy[i].x();
  }
  std::array<int, 4> sorted{0, 1, 2, 3};
  for (int i = 1; i < 4; ++i)
    for (int j = i; j > 0 && key[sorted[j]] < key[sorted[j - 1]]; --j)
      std::swap(sorted[j], sorted[j - 1]);

  // sequence[k] = input index at sort position k; marker sort_order_[k] takes it.
  auto evaluate = [&](const std::array<int, 4>& sequence, std::array<int, 4>* assignment,
                      Candidate* cand, int* num_exact, double* alternative_sse) {
    std::array<Eigen::Vector2d, 4> image;
    std::array<Eigen::Vector3d, 4> bearings;
    for (int k = 0; k < 4; ++k) {
      const int marker = sort_order_[k];
      (*assignment)[marker] = sequence[k];
      image[marker] = points_px[sequence[k]];
      bearings[marker] = bearing_in[sequence[k]];
    }
    return evaluateAssignment(image, bearings, give_up_s_px, cand, num_exact, alternative_sse);
  };

  Candidate best;
  std::array<int, 4> best_assignment{};
  int num_solutions = 0;          // exact P3P solutions of the assignment the pose comes from
  double alternative_sse = kInf;  // of the optima distinct from best's pose
  const bool found = evaluate(sorted, &best_assignment, &best, &num_solutions, &alternative_sse);

  if (config_.try_other_assignments && (!found || best.eps > config_.reassign_above_px)) {
    // A pair of sort neighbours whose separation is more across the sort axis than along it
    // swaps order under an in-plane rotation of less than 45 degrees beyond its current one.
    auto swappable = [&](int k) {
      const int a = sorted[k], b = sorted[k + 1];
      return std::abs(key[b] - key[a]) < std::abs(across[b] - across[a]);
    };
    const bool s01 = swappable(0), s12 = swappable(1), s23 = swappable(2);
    const std::array<std::array<int, 2>, 4> swaps{{{0, -1}, {1, -1}, {2, -1}, {0, 2}}};
    for (const auto& sw : swaps) {
      const bool allowed = sw[1] < 0 ? (sw[0] == 0 ? s01 : sw[0] == 1 ? s12 : s23) : (s01 && s23);
      if (!allowed) continue;
      std::array<int, 4> seq = sorted;
      std::swap(seq[sw[0]], seq[sw[0] + 1]);
      if (sw[1] >= 0) std::swap(seq[sw[1]], seq[sw[1] + 1]);
      Candidate cand;
      std::array<int, 4> assignment{};
      int num_exact = 0;
      double cand_alternative = kInf;
      if (!evaluate(seq, &assignment, &cand, &num_exact, &cand_alternative)) continue;
      const bool wins = !best.found || cand.eps < best.eps;
      // The loser's optimum and the winner's alternatives are alternatives when distinct.
      const Candidate& loser = wins ? best : cand;
      const Candidate& winner = wins ? cand : best;
      double alt = wins ? cand_alternative : alternative_sse;
      if (loser.found && loser.sse < alt &&
          distinctPoses(loser.T_camera_pattern, winner.T_camera_pattern))
        alt = loser.sse;
      if (wins) {
        best = cand;
        best_assignment = assignment;
        num_solutions = num_exact;
        est.reassigned = true;
      }
      alternative_sse = alt;
    }
  }
  if (!best.found) {
    est.reason = num_solutions == 0 ? "the P3P has no physical solution"
                 : std::isfinite(give_up_s_px)
                     ? "no P3P solution puts the fourth marker near its image"
                     : "no P3P solution puts all four markers in front of the camera";
    return est;
  }

  for (int m = 0; m < 4; ++m) est.image_px[m] = points_px[best_assignment[m]];
  est.refined = best.refined;

  const Eigen::Isometry3d T_pattern_camera = best.T_camera_pattern.inverse(Eigen::Isometry);
  if (!T_pattern_camera.matrix().allFinite() || !std::isfinite(best.eps)) {
    est.reason = "the pose is not finite";
    return est;
  }
  est.valid = true;
  est.T_pattern_camera = T_pattern_camera;
  est.reprojection_error_px = best.eps;
  est.confidence = std::exp(-(best.eps * best.eps) / (config_.sigma_px * config_.sigma_px));
  est.sse_px2 = best.sse;
  est.alternative_sse_px2 = alternative_sse;
  est.reprojected_px = best.reprojected;
  est.assignment = best_assignment;
  est.num_p3p_solutions = num_solutions;
  return est;
}

std::array<Eigen::Vector2d, 4> reprojectPattern(const CameraModel& camera, const Pattern& pattern,
                                                const Eigen::Isometry3d& T_pattern_camera) {
  const Eigen::Isometry3d T_camera_pattern = T_pattern_camera.inverse(Eigen::Isometry);
  std::array<Eigen::Vector2d, 4> out;
  for (int i = 0; i < 4; ++i)
    if (!camera.project(T_camera_pattern * pattern.markers_m[i], &out[i]))
      out[i] = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  return out;
}

}  // namespace pingpose
