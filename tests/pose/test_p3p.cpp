#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "pingpose/pose/p3p.hpp"
#include "pose_test_utils.hpp"

namespace pingpose {
namespace {

using test::OperatingRange;

struct Problem {
  std::array<Eigen::Vector3d, 4> f;  // unit bearings to L, M, R, S in the camera frame
  Eigen::Isometry3d T_pattern_camera;
};

Problem makeProblem(const Pattern& pattern, const Eigen::Isometry3d& T_camera_pattern) {
  Problem p;
  for (int i = 0; i < 4; ++i) p.f[i] = (T_camera_pattern * pattern.markers_m[i]).normalized();
  p.T_pattern_camera = T_camera_pattern.inverse(Eigen::Isometry);
  return p;
}

// Largest angle between a solution's rays to L, M, R and the given bearings.
double bearingMismatchRad(const P3PSolution& s, const Pattern& pattern, const Problem& p) {
  double worst = 0;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d to_marker =
        s.R_camera_canonical * (pattern.markers_m[i] - s.position_canonical_m);
    worst = std::max(worst, std::acos(std::clamp(to_marker.normalized().dot(p.f[i]), -1.0, 1.0)));
  }
  return worst;
}

// The robust rule: the solution whose ray to S matches S's bearing best.
int bestByS(const std::array<P3PSolution, 4>& sol, int n, const Pattern& pattern,
            const Problem& p) {
  int best = -1;
  double best_cos = -2;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d to_s =
        sol[k].R_camera_canonical * (pattern.markers_m[3] - sol[k].position_canonical_m);
    const double c = to_s.normalized().dot(p.f[3]);
    if (c > best_cos) {
      best_cos = c;
      best = k;
    }
  }
  return best;
}

double evalPoly(const std::array<double, 5>& c, double x, double* magnitude) {
  double v = 0, m = 0;
  for (int i = 4; i >= 0; --i) {
    v = v * x + c[i];
    m = m * std::abs(x) + std::abs(c[i]);
  }
  *magnitude = m;
  return v;
}

TEST(P3PQuartic, CorrectedCoefficientsVanishAtTheTrueFootAndThePrintedOnesDoNot) {
  const CameraModel cam = CameraModel::defaultVga();
  const Pattern pattern;
  const double h = 0.20, r_w = 0.15;
  std::mt19937_64 rng(21);
  int checked = 0, typo_fails = 0, tan2_fails = 0;
  while (checked < 2000) {
    Eigen::Isometry3d T_cp;
    if (!test::samplePose(OperatingRange{}, cam, pattern, &rng, &T_cp)) continue;
    const Problem p = makeProblem(pattern, T_cp);
    const P3PQuartic q = p3pQuartic(p.f[0], p.f[1], p.f[2], h, r_w);
    ASSERT_TRUE(q.valid);
    // The intermediate x axis is the camera position's direction with its y removed.
    const Eigen::Vector3d c = p.T_pattern_camera.translation();
    const double x_M = r_w * c.x() / std::hypot(c.x(), c.z());
    double mag_paper, mag_solved;
    const double v_paper = evalPoly(q.paper_x, x_M - q.x_C_m, &mag_paper);
    const double v_solved = evalPoly(q.solved_x_M, x_M, &mag_solved);
    EXPECT_LT(std::abs(v_paper), 1e-11 * mag_paper);
    // The solved form's roots are near 0, so scale its residual by its terms at |x| = r_w.
    mag_solved = 0;
    for (int i = 4; i >= 0; --i) mag_solved = mag_solved * r_w + std::abs(q.solved_x_M[i]);
    EXPECT_LT(std::abs(v_solved), 1e-12 * mag_solved);
    // The same polynomial: paper_x(y - x_C) == solved_x_M(y).
    for (double y : {-0.15, -0.05, 0.02, 0.11}) {
      double m1, m2;
      const double a = evalPoly(q.paper_x, y - q.x_C_m, &m1);
      const double b = evalPoly(q.solved_x_M, y, &m2);
      EXPECT_NEAR(a, b, 1e-9 * std::max(m1, m2));
    }
    // The paper prints c2 with (1 - 2 x_C^2) and n = tan^2 gamma; neither vanishes.
    const double B2 = q.x_C_m * q.x_C_m + h * h;
    const double n2 = q.paper_x[4] - 1.0;
    std::array<double, 5> typo = q.paper_x;
    typo[2] += 2.0 * (n2 - q.x_C_m * q.x_C_m) * B2;
    double mag;
    typo_fails += std::abs(evalPoly(typo, x_M - q.x_C_m, &mag)) > 1e-6 * mag;
    std::array<double, 5> tan2 = q.paper_x;  // n -> n^2 wherever n^2 appears
    const double v = q.x_C_m * q.x_C_m - r_w * r_w;
    tan2[4] = 1.0 + n2 * n2;
    tan2[2] = v + (1.0 - 2.0 * n2 * n2) * B2 + (q.paper_x[2] - v - (1.0 - 2.0 * n2) * B2);
    tan2[0] = v * B2 + n2 * n2 * B2 * B2;
    tan2_fails += std::abs(evalPoly(tan2, x_M - q.x_C_m, &mag)) > 1e-6 * mag;
    ++checked;
  }
  std::printf(
      "[P3P quartic] printed c2 fails at the true root in %d of %d poses, n = tan^2 "
      "gamma in %d (tan gamma is small, so that typo often hides)\n",
      typo_fails, checked, tan2_fails);
  EXPECT_GT(typo_fails, 0.99 * checked);
  EXPECT_GT(tan2_fails, 0.2 * checked);
}

TEST(P3P, ExactCorrespondencesOverTheOperatingRangeRobustSelection) {
  const CameraModel cam = CameraModel::defaultVga();
  const Pattern pattern;
  std::mt19937_64 rng(2024);
  constexpr int kPoses = 100000;
  std::vector<double> pos_err, rot_err;
  pos_err.reserve(kPoses);
  int within = 0, none = 0, nonphysical = 0, imprecise = 0, sampled = 0;
  std::array<P3PSolution, 4> sol;
  while (static_cast<int>(pos_err.size()) < kPoses) {
    Eigen::Isometry3d T_cp;
    ++sampled;
    if (!test::samplePose(OperatingRange{}, cam, pattern, &rng, &T_cp)) continue;
    const Problem p = makeProblem(pattern, T_cp);
    const int n = solveP3P(p.f[0], p.f[1], p.f[2], 0.20, 0.15, &sol);
    for (int k = 0; k < n; ++k) {
      // Off by more than a milliradian would be a wrong branch (M behind, P on the wrong arc);
      // between 1e-6 and 1e-3 a near-double root that rounding made approximate.
      const double mismatch = bearingMismatchRad(sol[k], pattern, p);
      nonphysical += mismatch > 1e-3;
      imprecise += mismatch > 1e-6 && mismatch <= 1e-3;
    }
    const int b = bestByS(sol, n, pattern, p);
    if (b < 0) {
      ++none;
      pos_err.push_back(1e9);
      continue;
    }
    const double e = (sol[b].position_canonical_m - p.T_pattern_camera.translation()).norm();
    pos_err.push_back(e);
    rot_err.push_back(
        test::rotationAngle(sol[b].R_camera_canonical.transpose(), p.T_pattern_camera.linear()));
    within += e <= 1e-6;
  }
  const double pct = 100.0 * within / kPoses;
  std::printf(
      "[P3P robust] %d poses (%d sampled): %.4f %% within 1e-6 m; position error median %.3g "
      "p99 %.3g p99.9 %.3g p99.99 %.3g max %.3g m; rotation p99.99 %.3g rad; no solution %d; "
      "non-physical solutions returned %d, imprecise (near-double root) %d\n",
      kPoses, sampled, pct, test::quantile(pos_err, 0.5), test::quantile(pos_err, 0.99),
      test::quantile(pos_err, 0.999), test::quantile(pos_err, 0.9999), test::quantile(pos_err, 1.0),
      test::quantile(rot_err, 0.9999), none, nonphysical, imprecise);
  RecordProperty("within_1e-6_percent", std::to_string(pct));
  EXPECT_GE(within, 0.9999 * kPoses);
  EXPECT_EQ(nonphysical, 0);
  EXPECT_LT(test::quantile(rot_err, 0.9999), 1e-6);
}

// docs/estimator-math.md item 4: the paper's largest root is right on M's side of the LR line
// (pattern-frame camera x > 0) and wrong on the far side.
TEST(P3P, PaperLargestRootRuleHoldsOnlyOnMsSide) {
  const CameraModel cam = CameraModel::defaultVga();
  const Pattern pattern;
  std::mt19937_64 rng(77);
  OperatingRange range;
  range.height_max_m = 2.2;  // reach well above the pattern line (at 1.0 m) too
  int near_total = 0, near_right = 0, edge_total = 0, edge_right = 0;
  int far_total = 0, far_right = 0, mid_total = 0, mid_right = 0;
  std::array<P3PSolution, 4> sol;
  while (near_total < 20000 || far_total < 5000) {
    Eigen::Isometry3d T_cp;
    if (!test::samplePose(range, cam, pattern, &rng, &T_cp)) continue;
    const Problem p = makeProblem(pattern, T_cp);
    const double p_x = p.T_pattern_camera.translation().x();
    const int n = solveP3P(p.f[0], p.f[1], p.f[2], 0.20, 0.15, &sol);
    const bool right =
        n > 0 && (sol[0].position_canonical_m - p.T_pattern_camera.translation()).norm() < 1e-6;
    if (p_x > 0.1) {
      ++near_total;
      near_right += right;
    } else if (p_x > 0) {
      ++edge_total;
      edge_right += right;
    } else if (p_x < -0.5) {
      ++far_total;
      far_right += right;
    } else {
      ++mid_total;
      mid_right += right;
    }
  }
  std::printf(
      "[P3P paper rule] camera on M's side (p_x > 0.1 m): largest root right in %.2f %% of %d; "
      "0 < p_x <= 0.1 m: %.2f %% of %d; far side -0.5 <= p_x <= 0: %.2f %% of %d; "
      "p_x < -0.5 m: %.2f %% of %d\n",
      100.0 * near_right / near_total, near_total, 100.0 * edge_right / std::max(1, edge_total),
      edge_total, 100.0 * mid_right / std::max(1, mid_total), mid_total,
      100.0 * far_right / far_total, far_total);
  EXPECT_GE(near_right, 0.99 * near_total);
  EXPECT_LT(far_right, 0.5 * far_total);
  EXPECT_LT(mid_right, 0.5 * mid_total);
}

TEST(P3P, ScaledPatternAndGeneralPosesAreRecovered) {
  // Half base 0.5 m, offset 0.3 m, camera anywhere in front with any orientation.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Pattern pattern;
  pattern.markers_m = {Eigen::Vector3d(0, -0.5, 0), Eigen::Vector3d(0.3, 0, 0),
                       Eigen::Vector3d(0, 0.5, 0), Eigen::Vector3d(0.3, 0.7, 0)};
  int ok = 0;
  const int kTrials = 5000;
  std::array<P3PSolution, 4> sol;
  for (int t = 0; t < kTrials; ++t) {
    const Eigen::Vector3d c(2.0 * u(rng), 2.0 * u(rng), 1.0 + 2.0 * (u(rng) + 1.0));
    Eigen::Isometry3d T_pc = Eigen::Isometry3d::Identity();
    T_pc.linear() = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    T_pc.translation() = c;
    const Problem p = makeProblem(pattern, T_pc.inverse(Eigen::Isometry));
    const int n = solveP3P(p.f[0], p.f[1], p.f[2], 0.5, 0.3, &sol);
    for (int k = 0; k < n; ++k) EXPECT_LT(bearingMismatchRad(sol[k], pattern, p), 1e-6);
    for (int k = 0; k + 1 < n; ++k) EXPECT_GE(sol[k].root, sol[k + 1].root);
    const int b = bestByS(sol, n, pattern, p);
    ok += b >= 0 && (sol[b].position_canonical_m - c).norm() < 1e-6;
  }
  EXPECT_GE(ok, 0.999 * kTrials);
}

TEST(P3P, DegenerateBearingsGiveNoSolution) {
  std::array<P3PSolution, 4> sol;
  const Eigen::Vector3d a = Eigen::Vector3d(0.1, 0.0, 1.0).normalized();
  const Eigen::Vector3d b = Eigen::Vector3d(0.0, 0.1, 1.0).normalized();
  EXPECT_EQ(solveP3P(a, b, a, 0.2, 0.15, &sol), 0);  // l parallel to r
  const Eigen::Vector3d normal = a.cross(Eigen::Vector3d(-0.1, 0.0, 1.0).normalized()).normalized();
  EXPECT_EQ(solveP3P(a, normal, Eigen::Vector3d(-0.1, 0.0, 1.0).normalized(), 0.2, 0.15, &sol),
            0);  // m perpendicular to the plane of l and r
  const Eigen::Vector3d nan(NAN, 0.0, 1.0);
  EXPECT_EQ(solveP3P(a, nan, b, 0.2, 0.15, &sol), 0);
  EXPECT_EQ(solveP3P(a, b, nan, 0.2, 0.15, &sol), 0);
  EXPECT_EQ(solveP3P(a, b, Eigen::Vector3d(0, 0, 1), 0.0, 0.15, &sol), 0);
  EXPECT_EQ(solveP3P(a, b, Eigen::Vector3d(0, 0, 1), 0.2, -0.15, &sol), 0);
}

TEST(P3P, RootsThatPutMBehindTheCameraAreRejected) {
  // With f_M reversed the true configuration has M behind the camera; whatever is returned
  // must still reproduce all three bearings with positive depth.
  const CameraModel cam = CameraModel::defaultVga();
  const Pattern pattern;
  std::mt19937_64 rng(9);
  int poses = 0, returned = 0;
  std::array<P3PSolution, 4> sol;
  while (poses < 2000) {
    Eigen::Isometry3d T_cp;
    if (!test::samplePose(OperatingRange{}, cam, pattern, &rng, &T_cp)) continue;
    Problem p = makeProblem(pattern, T_cp);
    p.f[1] = -p.f[1];
    const int n = solveP3P(p.f[0], p.f[1], p.f[2], 0.20, 0.15, &sol);
    for (int k = 0; k < n; ++k) {
      EXPECT_LT(bearingMismatchRad(sol[k], pattern, p), 1e-6);
      EXPECT_GT((sol[k].position_canonical_m - p.T_pattern_camera.translation()).norm(), 1e-3);
    }
    returned += n;
    ++poses;
  }
  RecordProperty("solutions_for_reversed_m", returned);
}

}  // namespace
}  // namespace pingpose
