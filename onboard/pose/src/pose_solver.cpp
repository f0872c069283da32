#include "pingpose/pose/pose_solver.hpp"

#include <cassert>
#include <cmath>
#include <limits>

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

// Distorted pixel of normalised coordinates (x, y) and its 2x2 Jacobian, OpenCV's model
// as in CameraModel::distortNormalized().
void distortWithJacobian(const CameraModel& c, bool distorted, double x, double y,
                         Eigen::Vector2d* uv, Eigen::Matrix2d* J) {
  if (!distorted) {
    *uv = Eigen::Vector2d(c.fx_px * x + c.cx_px, c.fy_px * y + c.cy_px);
    *J << c.fx_px, 0.0, 0.0, c.fy_px;
    return;
  }
  const auto& k = c.distortion;
  const double r2 = x * x + y * y;
  const double num = 1.0 + r2 * (k[0] + r2 * (k[1] + r2 * k[4]));
  const double den = 1.0 + r2 * (k[5] + r2 * (k[6] + r2 * k[7]));
  const double dnum = k[0] + r2 * (2.0 * k[1] + 3.0 * r2 * k[4]);
  const double dden = k[5] + r2 * (2.0 * k[6] + 3.0 * r2 * k[7]);
  const double radial = num / den;
  const double dradial = (dnum * den - num * dden) / (den * den);  // d radial / d r2
  const double p1 = k[2], p2 = k[3];
  const double xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
  const double yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
  const double dxd_dx = radial + 2.0 * x * x * dradial + 2.0 * p1 * y + 6.0 * p2 * x;
  const double dxd_dy = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y;
  const double dyd_dx = 2.0 * x * y * dradial + 2.0 * p1 * x + 2.0 * p2 * y;
  const double dyd_dy = radial + 2.0 * y * y * dradial + 6.0 * p1 * y + 2.0 * p2 * x;
  *uv = Eigen::Vector2d(c.fx_px * xd + c.cx_px, c.fy_px * yd + c.cy_px);
  *J << c.fx_px * dxd_dx, c.fx_px * dxd_dy, c.fy_px * dyd_dx, c.fy_px * dyd_dy;
}

// x = -H^-1 g for symmetric positive definite H (LDL^T, no pivoting). Written out: Eigen's
// LLT/LDLT run their dynamic-size block code even for a fixed 6x6 and cost several times more.
bool solveCholesky6(const Eigen::Matrix<double, 6, 6>& H, const Eigen::Matrix<double, 6, 1>& g,
                    Eigen::Matrix<double, 6, 1>* x) {
  double L[6][6];  // only the strict lower triangle is written and read
  double d[6], inv_d[6];
  const double tiny = 1e-14 * H.diagonal().cwiseAbs().maxCoeff();
  for (int j = 0; j < 6; ++j) {
    double dj = H(j, j);
    for (int k = 0; k < j; ++k) dj -= L[j][k] * L[j][k] * d[k];
    if (!(dj > tiny)) return false;
    d[j] = dj;
    inv_d[j] = 1.0 / dj;
    for (int i = j + 1; i < 6; ++i) {
      double v = H(i, j);
      for (int k = 0; k < j; ++k) v -= L[i][k] * L[j][k] * d[k];
      L[i][j] = v * inv_d[j];
    }
  }
  double y[6];
  for (int i = 0; i < 6; ++i) {
    double v = -g[i];
    for (int k = 0; k < i; ++k) v -= L[i][k] * y[k];
    y[i] = v;
  }
  for (int i = 5; i >= 0; --i) {
    double v = y[i] * inv_d[i];
    for (int k = i + 1; k < 6; ++k) v -= L[k][i] * (*x)[k];
    (*x)[i] = v;
  }
  return x->allFinite();
}

// Rodrigues' formula; the series below 1e-2 rad (all later Gauss-Newton steps) is exact to
// rounding and saves the sin/cos.
Eigen::Matrix3d expSo3(const Eigen::Vector3d& w) {
  const double t2 = w.squaredNorm();
  double a, b;  // sin(t) / t and (1 - cos(t)) / t^2
  if (t2 < 1e-4) {
    a = 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0);
    b = 0.5 - t2 / 24.0 * (1.0 - t2 / 30.0);
  } else {
    const double t = std::sqrt(t2);
    a = std::sin(t) / t;
    b = (1.0 - std::cos(t)) / t2;
  }
  Eigen::Matrix3d W;
  W << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return Eigen::Matrix3d::Identity() + a * W + b * (W * W);
}

// Distance of point p from the line through a and b (a != b).
double distanceFromLine(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const Eigen::Vector2d q = p - a;
  return std::abs(d.x() * q.y() - d.y() * q.x()) / d.norm();
}

}  // namespace

std::optional<std::string> PoseConfig::validate() const {
  if (!(std::isfinite(sigma_px) && sigma_px > 0))
    return std::string("pose.sigma_px: must be positive and finite");
  if (refine_iterations < 0 || refine_iterations > 100)
    return std::string("pose.refine_iterations: must be in 0..100");
  if (!(std::isfinite(reassign_above_px) && reassign_above_px >= 0))
    return std::string("pose.reassign_above_px: must be >= 0 and finite");
  return std::nullopt;
}

struct PoseSolver::Candidate {
  bool found = false;
  bool refined = false;
  Eigen::Isometry3d T_camera_pattern = Eigen::Isometry3d::Identity();
  double eps = kInf;
  std::array<Eigen::Vector2d, 4> reprojected{};
  int num_solutions = 0;
};

PoseSolver::PoseSolver(const CameraModel& camera, const Pattern& pattern, const PoseConfig& config)
    : camera_(camera), pattern_(pattern), config_(config) {
  assert(!camera_.validate());
  assert(!pattern_.validate());
  assert(!config_.validate());
  T_pattern_canonical_ = pattern_.T_pattern_canonical();
  sort_order_ = pattern_.sortOrder();
  const Eigen::Isometry3d T_canonical_pattern = T_pattern_canonical_.inverse();
  half_base_m_ = 0.5 * (pattern_.marker(MarkerId::R) - pattern_.marker(MarkerId::L)).norm();
  // validate() keeps M within 0.5 mm of the bisector; refinement absorbs the rest.
  offset_m_ = (T_canonical_pattern * pattern_.marker(MarkerId::M)).x();
}

void PoseSolver::setConfig(const PoseConfig& c) {
  assert(!c.validate());
  config_ = c;
}

double PoseSolver::reprojectionError(const Eigen::Isometry3d& T_camera_pattern,
                                     const std::array<Eigen::Vector2d, 4>& image_px,
                                     std::array<Eigen::Vector2d, 4>* reprojected,
                                     bool* in_front) const {
  double eps = 0;
  *in_front = true;
  for (int i = 0; i < 4; ++i) {
    if (!camera_.project(T_camera_pattern * pattern_.markers_m[i], &(*reprojected)[i])) {
      *in_front = false;
      return kInf;
    }
    eps += ((*reprojected)[i] - image_px[i]).norm();
  }
  return eps;
}

bool PoseSolver::evaluateAssignment(const std::array<Eigen::Vector2d, 4>& image_px,
                                    const std::array<Eigen::Vector3d, 4>& bearings,
                                    Candidate* best) const {
  const bool robust = config_.root_policy == RootPolicy::kRobust;
  std::array<P3PSolution, 4> solutions;
  const int n = solveP3P(bearings[0], bearings[1], bearings[2], half_base_m_, offset_m_, &solutions,
                         /*include_near_roots=*/robust);
  int exact = 0;
  for (int k = 0; k < n; ++k) exact += solutions[k].exact;
  const int considered = robust ? n : std::min(exact, 1);
  best->found = false;
  best->num_solutions = exact;
  // Every solution's pose and its reprojection; L, M and R reproject exactly for an exact
  // P3P solution, so S tells them apart.
  std::array<Candidate, 4> cands;
  std::array<double, 4> s_px;
  int num = 0;
  double best_s_px = kInf;
  for (int k = 0; k < considered; ++k) {
    Eigen::Isometry3d T_canonical_camera = Eigen::Isometry3d::Identity();
    T_canonical_camera.linear() = solutions[k].R_canonical_camera;
    T_canonical_camera.translation() = solutions[k].position_canonical_m;
    Candidate& c = cands[num];
    c.T_camera_pattern = (T_pattern_canonical_ * T_canonical_camera).inverse(Eigen::Isometry);
    bool in_front = false;
    c.eps = reprojectionError(c.T_camera_pattern, image_px, &c.reprojected, &in_front);
    if (!in_front || !std::isfinite(c.eps)) continue;
    c.found = true;
    s_px[num] = solutions[k].exact ? (c.reprojected[3] - image_px[3]).norm() : c.eps;
    best_s_px = std::min(best_s_px, s_px[num]);
    ++num;
  }
  if (num == 0) return false;
  const bool refining = config_.refine && config_.refine_iterations > 0;
  // Under pixel noise two solutions can reproject S almost equally well (a small planar
  // pattern seen from afar), and a near solution is no exact P3P solution at all: refine
  // every plausible candidate on all four markers and keep the smallest squared error.
  double best_sse = kInf;
  for (int k = 0; k < num; ++k) {
    Candidate& c = cands[k];
    if (refining && robust && !(s_px[k] <= 3.0 * best_s_px + 3.0)) continue;
    if (!refining && s_px[k] > best_s_px) continue;
    if (refining) c.refined = refine(image_px, &c.T_camera_pattern, &c.eps, &c.reprojected);
    double sse = 0;
    for (int i = 0; i < 4; ++i) sse += (c.reprojected[i] - image_px[i]).squaredNorm();
    if (sse < best_sse) {
      best_sse = sse;
      const int num_solutions = best->num_solutions;
      *best = c;
      best->num_solutions = num_solutions;
    }
  }
  return best->found;
}

bool PoseSolver::refine(const std::array<Eigen::Vector2d, 4>& image_px,
                        Eigen::Isometry3d* T_camera_pattern, double* eps,
                        std::array<Eigen::Vector2d, 4>* reprojected) const {
  Eigen::Matrix3d R = T_camera_pattern->linear();
  Eigen::Vector3d t = T_camera_pattern->translation();
  double start_sse = 0;
  for (int i = 0; i < 4; ++i) start_sse += ((*reprojected)[i] - image_px[i]).squaredNorm();
  double best_sse = start_sse, best_eps = *eps, prev_sse = kInf;
  Eigen::Matrix3d best_R = R;
  Eigen::Vector3d best_t = t;
  std::array<Eigen::Vector2d, 4> best_reprojected = *reprojected;
  const bool distorted = camera_.hasDistortion();
  // Left perturbation X_c -> exp(w) X_c + d on the camera-frame points; the last pass only
  // scores the last update.
  for (int it = 0; it <= config_.refine_iterations; ++it) {
    // The 8x6 Jacobian row by row, then one fixed-size product for the normal equations.
    Eigen::Matrix<double, 8, 6> J;
    Eigen::Matrix<double, 8, 1> res;
    std::array<Eigen::Vector2d, 4> uv;
    std::array<double, 4> r2s;
    double sse = 0;
    bool ok = true;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d X = R * pattern_.markers_m[i] + t;
      if (!(X.z() > 1e-9)) {
        ok = false;
        break;
      }
      const double iz = 1.0 / X.z();
      const double xn = X.x() * iz, yn = X.y() * iz;
      Eigen::Matrix2d Jd;
      distortWithJacobian(camera_, distorted, xn, yn, &uv[i], &Jd);
      const Eigen::Vector2d r = uv[i] - image_px[i];
      const double r2 = r.squaredNorm();
      r2s[i] = r2;
      sse += r2;
      for (int k = 0; k < 2; ++k) {
        // d uv_k / d X_c, then d X_c / d(w, d) = [-[X_c]x | I].
        const double a0 = Jd(k, 0) * iz, a1 = Jd(k, 1) * iz;
        const double a2 = -(a0 * xn + a1 * yn);
        const int row = 2 * i + k;
        J(row, 0) = a2 * X.y() - a1 * X.z();
        J(row, 1) = a0 * X.z() - a2 * X.x();
        J(row, 2) = a1 * X.x() - a0 * X.y();
        J(row, 3) = a0;
        J(row, 4) = a1;
        J(row, 5) = a2;
        res[2 * i + k] = r[k];
      }
    }
    if (!ok || !std::isfinite(sse)) break;
    // Gauss-Newton minimises the squared error, the maximum-likelihood criterion for
    // Gaussian pixel noise; eps (a sum of distances) is only reported.
    if (sse < best_sse) {
      best_sse = sse;
      best_eps = std::sqrt(r2s[0]) + std::sqrt(r2s[1]) + std::sqrt(r2s[2]) + std::sqrt(r2s[3]);
      best_R = R;
      best_t = t;
      best_reprojected = uv;
    }
    // Stop once the last step
    // gained less than 1e-3 of the squared error: the flat tilt direction of a small planar
    // pattern makes the remaining convergence linear and the rest is far below the noise.
    if (sse >= prev_sse * (1.0 - 1e-3) || it == config_.refine_iterations) break;
    prev_sse = sse;
    // lazyProduct: the default picks the blocked GEMM kernel at this size, 3x slower.
    const Eigen::Matrix<double, 6, 6> H = J.transpose().lazyProduct(J);
    const Eigen::Matrix<double, 6, 1> g = J.transpose().lazyProduct(res);
    Eigen::Matrix<double, 6, 1> delta;
    if (!solveCholesky6(H, g, &delta)) break;
    // The linear model predicts a gain of g^T H^-1 g = -g.delta; below the stopping
    // threshold the step is not worth a pass to score it.
    if (-g.dot(delta) < 1e-3 * sse) break;
    const Eigen::Matrix3d dR = expSo3(delta.head<3>());
    R = dR * R;
    t = dR * t + delta.tail<3>();
    // Converged (1e-9 rad / 1e-9 m); the last update is not worth another pass.
    if (delta.squaredNorm() < 1e-18) break;
  }
  if (!(best_sse < start_sse)) return false;
  T_camera_pattern->linear() = best_R;
  T_camera_pattern->translation() = best_t;
  *eps = best_eps;
  *reprojected = best_reprojected;
  return true;
}

PoseEstimate PoseSolver::solve(const std::array<Eigen::Vector2d, 4>& points_px) const {
  PoseEstimate est;
  for (const auto& p : points_px) {
    if (!p.allFinite()) {
      est.reason = "a marker position is not finite";
      return est;
    }
  }
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j)
      if ((points_px[i] - points_px[j]).norm() < kMinSeparationPx) {
        est.reason = "two marker positions coincide";
        return est;
      }

  // Undistorted normalised coordinates; a pixel the lens model cannot reach (beyond the
  // fold of a strong barrel distortion, say) corresponds to no ray in front of the camera.
  std::array<Eigen::Vector2d, 4> xy;
  std::array<Eigen::Vector3d, 4> bearing_in;
  const bool distorted = camera_.hasDistortion();
  for (int i = 0; i < 4; ++i) {
    xy[i] = camera_.undistortPixel(points_px[i]);
    if (!xy[i].allFinite() ||
        (distorted &&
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
    double off = 0;
    for (int i = 0; i < 4; ++i)
      if (i != ia && i != ib) off = std::max(off, distanceFromLine(xy[i], xy[ia], xy[ib]));
    if (off * camera_.fx_px < kCollinearPx) {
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
                      Candidate* cand) {
    std::array<Eigen::Vector2d, 4> image;
    std::array<Eigen::Vector3d, 4> bearings;
    for (int k = 0; k < 4; ++k) {
      const int marker = sort_order_[k];
      (*assignment)[marker] = sequence[k];
      image[marker] = points_px[sequence[k]];
      bearings[marker] = bearing_in[sequence[k]];
    }
    return evaluateAssignment(image, bearings, cand);
  };

  Candidate best;
  std::array<int, 4> best_assignment{};
  const bool found = evaluate(sorted, &best_assignment, &best);
  int num_solutions = best.num_solutions;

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
      if (evaluate(seq, &assignment, &cand) && (!best.found || cand.eps < best.eps)) {
        best = cand;
        best_assignment = assignment;
        num_solutions = cand.num_solutions;
        est.reassigned = true;
      }
    }
  }
  if (!best.found) {
    est.reason = num_solutions == 0
                     ? "the P3P has no physical solution"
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
