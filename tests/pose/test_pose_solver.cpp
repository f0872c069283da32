#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <random>

#include "alloc_counter.hpp"
#include "pingpose/pose/pose_solver.hpp"
#include "pose_test_utils.hpp"

namespace pingpose {
namespace {

using test::OperatingRange;

// Pixel noise, y drawn before x: the order the x86-64 build has always had for
// Vector2d(noise(rng), noise(rng)), whose argument order is unspecified (GCC: last to first on
// x86-64, first to last on aarch64).
template <class Dist, class Rng>
Eigen::Vector2d noise2(Dist& noise, Rng& rng) {
  const double y = noise(rng);
  const double x = noise(rng);
  return Eigen::Vector2d(x, y);
}

double positionError(const PoseEstimate& e, const Eigen::Isometry3d& T_camera_pattern) {
  return (e.T_pattern_camera.translation() -
          T_camera_pattern.inverse(Eigen::Isometry).translation())
      .norm();
}

std::vector<Eigen::Isometry3d> samplePoses(int count, std::uint64_t seed,
                                           const CameraModel& cam = CameraModel::defaultVga(),
                                           const OperatingRange& range = OperatingRange{}) {
  std::mt19937_64 rng(seed);
  std::vector<Eigen::Isometry3d> out;
  const Pattern pattern;
  while (static_cast<int>(out.size()) < count) {
    Eigen::Isometry3d T_cp;
    if (test::samplePose(range, cam, pattern, &rng, &T_cp)) out.push_back(T_cp);
  }
  return out;
}

TEST(PoseConfig, ValidateNamesTheKey) {
  EXPECT_FALSE(PoseConfig{}.validate());
  PoseConfig c;
  c.sigma_px = 0;
  ASSERT_TRUE(c.validate());
  EXPECT_NE(c.validate()->find("sigma_px"), std::string::npos);
  c = PoseConfig{};
  c.refine_iterations = -1;
  EXPECT_NE(c.validate().value_or("").find("refine_iterations"), std::string::npos);
  c = PoseConfig{};
  c.reassign_above_px = NAN;
  EXPECT_NE(c.validate().value_or("").find("reassign_above_px"), std::string::npos);
}

TEST(PoseSolver, ExactInputIsRecoveredWithConfidenceOne) {
  const CameraModel cam = CameraModel::defaultVga();
  const Pattern pattern;
  const PoseSolver solver(cam, pattern, PoseConfig{});
  std::vector<double> err;
  int bad = 0;
  for (const auto& T_cp : samplePoses(5000, 1)) {
    const PoseEstimate e = solver.solve(test::projectMarkers(cam, pattern, T_cp));
    ASSERT_TRUE(e.valid) << e.reason;
    err.push_back(positionError(e, T_cp));
    bad += err.back() > 1e-6;
    EXPECT_GT(e.confidence, 0.999999);
    EXPECT_LT(e.reprojection_error_px, 1e-3);
    for (int m = 0; m < 4; ++m) EXPECT_EQ(e.assignment[m], m);
    EXPECT_FALSE(e.reassigned);
  }
  std::printf("[P4P exact] position error median %.3g p99.9 %.3g max %.3g m\n",
              test::quantile(err, 0.5), test::quantile(err, 0.999), test::quantile(err, 1.0));
  EXPECT_LE(bad, 1);
}

// The pattern frame is only a name: markers given in a frame rotated and shifted against
// the canonical one (LR along x here, not y) and the same images give the same pose in
// that frame, noisy or not.
TEST(PoseSolver, PatternFrameOtherThanTheCanonicalOneGivesThePoseInIt) {
  const CameraModel cam = CameraModel::defaultVga();
  const Pattern pattern;
  Eigen::Isometry3d T_other_pattern = Eigen::Isometry3d::Identity();
  T_other_pattern.linear() =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, -0.3, 1.0).normalized()).toRotationMatrix();
  T_other_pattern.translation() = Eigen::Vector3d(0.3, -1.2, 0.05);
  Pattern other = pattern;
  for (auto& m : other.markers_m) m = T_other_pattern * m;
  ASSERT_FALSE(other.validate());
  const PoseSolver solver(cam, pattern, PoseConfig{});
  const PoseSolver other_solver(cam, other, PoseConfig{});
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.3);
  int n = 0;
  for (const auto& T_cp : samplePoses(500, 6)) {
    auto px = test::projectMarkers(cam, pattern, T_cp);
    if (++n % 2 == 0)
      for (auto& p : px) p += noise2(noise, rng);
    const PoseEstimate a = solver.solve(px);
    const PoseEstimate b = other_solver.solve(px);
    ASSERT_TRUE(a.valid && b.valid) << a.reason << b.reason;
    const Eigen::Isometry3d expected = T_other_pattern * a.T_pattern_camera;
    EXPECT_LT((b.T_pattern_camera.translation() - expected.translation()).norm(), 1e-6);
    EXPECT_LT(test::rotationAngle(b.T_pattern_camera.linear(), expected.linear()), 1e-6);
    EXPECT_NEAR(b.reprojection_error_px, a.reprojection_error_px, 1e-6);
    const auto again = reprojectPattern(cam, other, b.T_pattern_camera);
    for (int m = 0; m < 4; ++m) EXPECT_LT((again[m] - b.reprojected_px[m]).norm(), 1e-9);
  }
}

// Sum of squared reprojection errors: what the refinement minimises.
double squaredError(const PoseEstimate& e) {
  double sse = 0;
  for (int i = 0; i < 4; ++i) sse += (e.reprojected_px[i] - e.image_px[i]).squaredNorm();
  return sse;
}

TEST(PoseSolver, NoisyPixelsGiveSmallErrorsAndRefinementLowersEps) {
  const CameraModel cam = CameraModel::defaultVga();
  const Pattern pattern;
  PoseConfig raw_cfg;
  raw_cfg.refine = false;
  const PoseSolver refined(cam, pattern, PoseConfig{});
  const PoseSolver raw(cam, pattern, raw_cfg);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<double> err_ref, err_raw, rot_ref, eps_ref, eps_raw;
  int refined_count = 0;
  for (const auto& T_cp : samplePoses(3000, 2)) {
    auto px = test::projectMarkers(cam, pattern, T_cp);
    for (auto& p : px) p += noise2(noise, rng);
    const PoseEstimate a = refined.solve(px);
    const PoseEstimate b = raw.solve(px);
    ASSERT_TRUE(a.valid && b.valid) << a.reason << b.reason;
    EXPECT_LE(squaredError(a), squaredError(b) + 1e-12);
    refined_count += a.refined;
    err_ref.push_back(positionError(a, T_cp));
    err_raw.push_back(positionError(b, T_cp));
    rot_ref.push_back(
        test::rotationAngle(a.T_pattern_camera.linear(), T_cp.inverse(Eigen::Isometry).linear()));
    eps_ref.push_back(a.reprojection_error_px);
    eps_raw.push_back(b.reprojection_error_px);
  }
  std::printf(
      "[P4P noise 0.3 px] refined: position median %.2f p95 %.2f mm, rotation median %.3f deg, "
      "eps median %.2f px; unrefined: position median %.2f p95 %.2f mm, eps median %.2f px; "
      "refinement kept in %d of %zu\n",
      1e3 * test::quantile(err_ref, 0.5), 1e3 * test::quantile(err_ref, 0.95),
      radToDeg(test::quantile(rot_ref, 0.5)), test::quantile(eps_ref, 0.5),
      1e3 * test::quantile(err_raw, 0.5), 1e3 * test::quantile(err_raw, 0.95),
      test::quantile(eps_raw, 0.5), refined_count, err_ref.size());
  // The camera position in P swings with the pattern's poorly observed tilt (a 0.4 m pattern
  // at up to 3.5 m): centimetres are inherent, OpenCV's solvers do the same (see below).
  EXPECT_LT(test::quantile(eps_ref, 0.5), 0.95 * test::quantile(eps_raw, 0.5));
  EXPECT_GT(refined_count, 0.4 * err_ref.size());
  EXPECT_LT(test::quantile(err_ref, 0.5), 0.15);
  EXPECT_LT(test::quantile(err_ref, 0.95), 1.0);
  EXPECT_LT(test::quantile(err_ref, 0.5), 0.9 * test::quantile(err_raw, 0.5));
}

// Independent reference for the early stops of the refinement (the give-up of a candidate
// whose model cannot win, the stop of one that reached a basin already refined, the
// convergence tests): a plain Levenberg-Marquardt on the squared pixel error with a
// numerical Jacobian, run to a tight optimum.
double sseOf(const CameraModel& cam, const Pattern& pattern, const Eigen::Isometry3d& T_cp,
             const std::array<Eigen::Vector2d, 4>& px) {
  double sse = 0;
  for (int i = 0; i < 4; ++i) {
    Eigen::Vector2d uv;
    if (!cam.project(T_cp * pattern.markers_m[i], &uv)) return 1e300;
    sse += (uv - px[i]).squaredNorm();
  }
  return sse;
}

Eigen::Isometry3d perturbed(const Eigen::Isometry3d& T, const Eigen::Matrix<double, 6, 1>& d) {
  Eigen::Isometry3d out = T;
  const Eigen::Vector3d w = d.head<3>();
  if (w.norm() > 0) out.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()) * T.linear();
  out.translation() = T.translation() + d.tail<3>();
  return out;
}

double referenceOptimum(const CameraModel& cam, const Pattern& pattern, Eigen::Isometry3d T,
                        const std::array<Eigen::Vector2d, 4>& px,
                        Eigen::Isometry3d* out = nullptr) {
  double lambda = 1e-3;
  double sse = sseOf(cam, pattern, T, px);
  for (int it = 0; it < 200 && lambda < 1e12; ++it) {
    const auto residuals = [&](const Eigen::Isometry3d& P) {
      Eigen::Matrix<double, 8, 1> r;
      for (int i = 0; i < 4; ++i) {
        Eigen::Vector2d uv;
        if (!cam.project(P * pattern.markers_m[i], &uv)) uv.setConstant(1e6);  // behind
        r.segment<2>(2 * i) = uv - px[i];
      }
      return r;
    };
    const Eigen::Matrix<double, 8, 1> r = residuals(T);
    Eigen::Matrix<double, 8, 6> J;
    for (int k = 0; k < 6; ++k) {
      Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
      d[k] = 1e-7;
      J.col(k) = (residuals(perturbed(T, d)) - residuals(perturbed(T, -d))) / 2e-7;
    }
    Eigen::Matrix<double, 6, 6> H = J.transpose() * J;
    H.diagonal() *= 1.0 + lambda;
    const Eigen::Matrix<double, 6, 1> step = -H.ldlt().solve(J.transpose() * r);
    const Eigen::Isometry3d next = perturbed(T, step);
    const double next_sse = sseOf(cam, pattern, next, px);
    if (next_sse < sse) {
      const bool tiny = sse - next_sse < 1e-12 * (1.0 + sse);
      T = next;
      sse = next_sse;
      lambda *= 0.3;
      if (tiny) break;
    } else {
      lambda *= 10;
    }
  }
  if (out) *out = T;
  return sse;
}

TEST(PoseSolver, EarlyStopsOfTheRefinementDoNotLoseTheOptimum) {
  const CameraModel cam = CameraModel::defaultVga();
  const Pattern pattern;
  const PoseSolver solver(cam, pattern, PoseConfig{});
  std::mt19937_64 rng(41);
  std::normal_distribution<double> noise(0.0, 0.3);
  int lost_basin = 0, not_converged = 0, n = 0;
  for (const auto& T_cp : samplePoses(2000, 43)) {
    auto px = test::projectMarkers(cam, pattern, T_cp);
    for (auto& p : px) p += noise2(noise, rng);
    const PoseEstimate e = solver.solve(px);
    ASSERT_TRUE(e.valid) << e.reason;
    ++n;
    const double ours = squaredError(e);
    const double tol = 1e-3 + 2e-3 * ours;
    // The pose and the reprojections it reports belong together.
    const auto again = reprojectPattern(cam, pattern, e.T_pattern_camera);
    for (int m = 0; m < 4; ++m) ASSERT_LT((again[m] - e.reprojected_px[m]).norm(), 1e-9);
    // The optimum the solver's answer converges to: it stopped close to it (the tolerance
    // of its stopping rule; the remaining convergence along the flat tilt direction is
    // linear and moves the pose within its noise).
    Eigen::Isometry3d T_own;
    const double own = referenceOptimum(cam, pattern, e.T_pattern_camera.inverse(), px, &T_own);
    not_converged += ours > own + tol;
    // That optimum is the truth's (the one a candidate started at the right P3P root is
    // after) or a better one.
    lost_basin += own > referenceOptimum(cam, pattern, T_cp, px) + tol;
  }
  std::printf(
      "[early stops] of %d noisy solves: %d not within tolerance of their optimum, "
      "%d in a worse basin than the truth's\n",
      n, not_converged, lost_basin);
  EXPECT_LE(not_converged, n / 100);
  EXPECT_LE(lost_basin, n / 500);
}

// refinePose alone: from a perturbed start on exact projections (pinhole and distorted) it
// reaches the truth, and its stats describe the run and its options' stops.
TEST(RefinePose, ConvergesFromAPerturbedStartAndItsStatsDescribeTheRun) {
  CameraModel distorted = CameraModel::defaultVga();
  distorted.distortion = {-0.25, 0.08, 0.001, -0.002, 0.0, 0.0, 0.0, 0.0};
  distorted.num_distortion = 5;
  const Pattern pattern;
  std::mt19937_64 rng(17);
  std::normal_distribution<double> small(0.0, 1.0);
  for (const CameraModel& cam : {CameraModel::defaultVga(), distorted}) {
    int n = 0;
    for (const auto& T_cp : samplePoses(200, 19, cam)) {
      const auto px = test::projectMarkers(cam, pattern, T_cp);
      Eigen::Isometry3d start = T_cp;  // 0.3 deg and 5 mm off
      start.linear() =
          Eigen::AngleAxisd(degToRad(0.3),
                            Eigen::Vector3d(small(rng), small(rng), small(rng)).normalized()) *
          T_cp.linear();
      start.translation() += 0.005 * Eigen::Vector3d(small(rng), small(rng), small(rng));

      Eigen::Isometry3d T = start;
      std::array<Eigen::Vector2d, 4> reprojected;
      const RefineStats stats =
          refinePose(cam, pattern.markers_m, px, RefineOptions{}, &T, &reprojected);
      EXPECT_TRUE(stats.improved);
      EXPECT_GE(stats.iterations, 1);
      EXPECT_LE(stats.iterations, RefineOptions{}.max_iterations);
      EXPECT_LT(stats.sse_px2, 1e-3 * stats.initial_sse_px2);
      EXPECT_LT((T.translation() - T_cp.translation()).norm(), 1e-4);
      double eps = 0;
      for (int m = 0; m < 4; ++m) {
        Eigen::Vector2d uv;
        ASSERT_TRUE(cam.project(T * pattern.markers_m[m], &uv));
        EXPECT_LT((uv - reprojected[m]).norm(), 1e-9);
        eps += (reprojected[m] - px[m]).norm();
      }
      EXPECT_NEAR(stats.eps_px, eps, 1e-12);

      // No steps: the start scored, nothing improved.
      RefineOptions none;
      none.max_iterations = 0;
      T = start;
      const RefineStats still = refinePose(cam, pattern.markers_m, px, none, &T, &reprojected);
      EXPECT_EQ(still.iterations, 0);
      EXPECT_FALSE(still.improved);
      EXPECT_FALSE(still.converged);
      EXPECT_EQ(still.sse_px2, still.initial_sse_px2);
      EXPECT_EQ(still.initial_sse_px2, stats.initial_sse_px2);

      // A bound no pose can get below: given up after the first step.
      RefineOptions hopeless;
      hopeless.give_up_above_sse_px2 = -1.0;
      T = start;
      const RefineStats given_up =
          refinePose(cam, pattern.markers_m, px, hopeless, &T, &reprojected);
      EXPECT_EQ(given_up.iterations, 1);
      EXPECT_FALSE(given_up.converged);

      // Already at a known optimum: stopped at once, before any step.
      RefineOptions known;
      const std::array<const std::array<Eigen::Vector2d, 4>*, 1> optima{&px};
      known.known_optima = optima;
      T = T_cp;
      const RefineStats visited = refinePose(cam, pattern.markers_m, px, known, &T, &reprojected);
      EXPECT_EQ(visited.iterations, 0);
      EXPECT_FALSE(visited.converged);
      ++n;
    }
    EXPECT_EQ(n, 200);
  }
}

TEST(PoseSolver, AWrongMarkerGivesLowConfidence) {
  const CameraModel cam = CameraModel::defaultVga();
  const Pattern pattern;
  const PoseSolver solver(cam, pattern, PoseConfig{});
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * kPi);
  std::vector<double> conf;
  int k = 0, low = 0;
  for (const auto& T_cp : samplePoses(1000, 3)) {
    auto px = test::projectMarkers(cam, pattern, T_cp);
    const double a = angle(rng);
    px[k++ % 4] += 30.0 * Eigen::Vector2d(std::cos(a), std::sin(a));
    const PoseEstimate e = solver.solve(px);
    conf.push_back(e.valid ? e.confidence : 0.0);
    low += conf.back() < 0.5;
  }
  // Part of a displacement can always be absorbed by the pose (8 residuals, 6 DOF), so a few
  // directions stay hidden; most are not.
  std::printf(
      "[P4P wrong marker 30 px] confidence median %.3g p95 %.3g max %.3g; below 0.5 in "
      "%d of %zu\n",
      test::quantile(conf, 0.5), test::quantile(conf, 0.95), test::quantile(conf, 1.0), low,
      conf.size());
  EXPECT_LT(test::quantile(conf, 0.5), 0.2);
  EXPECT_GT(low, 0.75 * conf.size());
}

TEST(PoseSolver, ShuffledInputGivesTheSamePose) {
  const CameraModel cam = CameraModel::defaultVga();
  const Pattern pattern;
  const PoseSolver solver(cam, pattern, PoseConfig{});
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.3);
  for (const auto& T_cp : samplePoses(50, 4)) {
    auto px = test::projectMarkers(cam, pattern, T_cp);
    for (auto& p : px) p += noise2(noise, rng);
    const PoseEstimate ref = solver.solve(px);
    ASSERT_TRUE(ref.valid);
    std::array<int, 4> perm{0, 1, 2, 3};
    do {
      std::array<Eigen::Vector2d, 4> shuffled;
      for (int i = 0; i < 4; ++i) shuffled[i] = px[perm[i]];
      const PoseEstimate e = solver.solve(shuffled);
      ASSERT_TRUE(e.valid);
      EXPECT_TRUE(e.T_pattern_camera.isApprox(ref.T_pattern_camera, 1e-9));
      for (int m = 0; m < 4; ++m) {
        EXPECT_EQ(perm[e.assignment[m]], m);
        EXPECT_EQ(e.image_px[m], px[m]);
      }
    } while (std::next_permutation(perm.begin(), perm.end()));
  }
}

TEST(PoseSolver, ReassignmentRescuesARollThatSwapsTwoMarkersInSortOrder) {
  const CameraModel cam = CameraModel::defaultVga();
  const Pattern pattern;
  PoseConfig no_reassign;
  no_reassign.try_other_assignments = false;
  const PoseSolver solver(cam, pattern, PoseConfig{});
  const PoseSolver plain(cam, pattern, no_reassign);
  // Roll the vehicle at the hover point until image v no longer sorts L, M, R, S.
  int rescued = 0, swapped = 0;
  for (double roll_deg = -60; roll_deg <= 60; roll_deg += 1.0) {
    const Eigen::Isometry3d T_world_camera =
        makeT_world_body({1.6, 0.1, 0.8}, degToRad(roll_deg), 0.0, kPi + 0.1) *
        CameraMount{}.T_body_camera();
    const Eigen::Isometry3d T_cp =
        T_world_camera.inverse(Eigen::Isometry) * PatternPlacement{}.T_world_pattern();
    const auto px = test::projectMarkers(cam, pattern, T_cp);
    bool inside = true;
    for (const auto& p : px) inside &= test::insideImage(cam, p);
    if (!inside) continue;
    bool sorted = true;
    for (int i = 0; i < 3; ++i) sorted &= px[i].y() < px[i + 1].y();
    if (sorted) continue;
    ++swapped;
    const PoseEstimate e = solver.solve(px);
    const PoseEstimate p = plain.solve(px);
    ASSERT_TRUE(e.valid) << e.reason;
    EXPECT_TRUE(e.reassigned) << roll_deg;
    EXPECT_LT(positionError(e, T_cp), 1e-6) << roll_deg;
    EXPECT_GT(e.confidence, 0.999);
    EXPECT_TRUE(!p.valid || p.confidence < 0.5 || positionError(p, T_cp) > 0.05) << roll_deg;
    rescued += positionError(e, T_cp) < 1e-6;
  }
  std::printf("[P4P reassignment] %d rolls swap the sort order, %d rescued\n", swapped, rescued);
  EXPECT_GT(swapped, 3);
  EXPECT_EQ(rescued, swapped);
}

TEST(PoseSolver, DegenerateInputIsInvalidWithAReason) {
  const CameraModel cam = CameraModel::defaultVga();
  const Pattern pattern;
  const PoseSolver solver(cam, pattern, PoseConfig{});
  auto expectInvalid = [&](const std::array<Eigen::Vector2d, 4>& px, const char* word) {
    const PoseEstimate e = solver.solve(px);
    EXPECT_FALSE(e.valid);
    EXPECT_NE(std::string(e.reason).find(word), std::string::npos) << e.reason;
    EXPECT_TRUE(e.T_pattern_camera.matrix().allFinite());
  };
  const Eigen::Vector2d a(300, 200), b(320, 240), c(310, 260), d(330, 280);
  expectInvalid({a, b, Eigen::Vector2d(NAN, 3.0), d}, "finite");
  expectInvalid({a, b, c, Eigen::Vector2d(INFINITY, 3.0)}, "finite");
  expectInvalid({a, a, a, a}, "coincide");
  expectInvalid({a, b, b, d}, "coincide");
  expectInvalid({Eigen::Vector2d(100, 100), Eigen::Vector2d(150, 120), Eigen::Vector2d(200, 140),
                 Eigen::Vector2d(300, 180)},
                "collinear");
  // Barrel distortion k1 = -0.25 folds over at r = 0.77 normalised: farther pixels are
  // images of no ray in front of the camera.
  CameraModel barrel = cam;
  barrel.distortion[0] = -0.25;
  barrel.num_distortion = 5;
  const PoseSolver barrel_solver(barrel, pattern, PoseConfig{});
  const PoseEstimate e = barrel_solver.solve(
      {Eigen::Vector2d(-400, 240), Eigen::Vector2d(320, 200), Eigen::Vector2d(330, 240), d});
  EXPECT_FALSE(e.valid);
  EXPECT_NE(std::string(e.reason).find("no ray in front"), std::string::npos) << e.reason;
}

TEST(PoseSolver, NoPhysicalSolutionIsInvalid) {
  // Four points no pose of the pattern produces (a tight triangle L M R with M far off the
  // LR bisector, seen as if the pattern were bent): whatever comes out is either invalid
  // with a reason or valid with a finite pose; never NaN.
  const CameraModel cam = CameraModel::defaultVga();
  const PoseSolver solver(cam, Pattern{}, PoseConfig{});
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int invalid = 0;
  for (int t = 0; t < 2000; ++t) {
    std::array<Eigen::Vector2d, 4> px;
    for (auto& p : px) {
      const double v = 480 * u(rng), u_px = 640 * u(rng);  // the x86-64 order, as noise2
      p = Eigen::Vector2d(u_px, v);
    }
    const PoseEstimate e = solver.solve(px);
    EXPECT_TRUE(e.T_pattern_camera.matrix().allFinite());
    if (!e.valid) {
      ++invalid;
      EXPECT_GT(std::string(e.reason).size(), 5u);
    } else {
      EXPECT_TRUE(std::isfinite(e.reprojection_error_px));
    }
  }
  RecordProperty("invalid_of_2000_random", invalid);
}

TEST(PoseSolver, DistortedCameraIsRecoveredExactly) {
  CameraModel cam = CameraModel::defaultVga();
  cam.distortion[0] = -0.25;
  cam.num_distortion = 5;
  const Pattern pattern;
  const PoseSolver solver(cam, pattern, PoseConfig{});
  int bad = 0, n = 0;
  for (const auto& T_cp : samplePoses(2000, 7, cam)) {
    const PoseEstimate e = solver.solve(test::projectMarkers(cam, pattern, T_cp));
    ASSERT_TRUE(e.valid) << e.reason;
    bad += positionError(e, T_cp) > 1e-6;
    EXPECT_GT(e.confidence, 0.999999);
    ++n;
  }
  EXPECT_LE(bad, 1);
}

TEST(PoseSolver, RefinementThroughDistortionLowersEpsUnderNoise) {
  CameraModel cam = CameraModel::defaultVga();
  cam.distortion = {-0.25, 0.08, 0.001, -0.002, 0.0, 0.0, 0.0, 0.0};
  cam.num_distortion = 5;
  const Pattern pattern;
  PoseConfig raw_cfg;
  raw_cfg.refine = false;
  const PoseSolver refined(cam, pattern, PoseConfig{});
  const PoseSolver raw(cam, pattern, raw_cfg);
  std::mt19937_64 rng(8);
  std::normal_distribution<double> noise(0.0, 0.3);
  double sum_ref = 0, sum_raw = 0;
  for (const auto& T_cp : samplePoses(500, 9, cam)) {
    auto px = test::projectMarkers(cam, pattern, T_cp);
    for (auto& p : px) p += noise2(noise, rng);
    const PoseEstimate a = refined.solve(px), b = raw.solve(px);
    ASSERT_TRUE(a.valid && b.valid);
    EXPECT_LE(squaredError(a), squaredError(b) + 1e-12);
    sum_ref += squaredError(a);
    sum_raw += squaredError(b);
  }
  EXPECT_LT(sum_ref, 0.97 * sum_raw);
}

TEST(PoseSolver, NonDefaultPatternPlacementGivesThePoseInItsFrame) {
  const CameraModel cam = CameraModel::defaultVga();
  const Pattern canonical;
  // The same physical pattern described in a rotated and shifted frame Q.
  Eigen::Isometry3d T_q_p = Eigen::Isometry3d::Identity();
  T_q_p.linear() = (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())).matrix();
  T_q_p.translation() = Eigen::Vector3d(0.3, -1.2, 0.5);
  Pattern moved = canonical;
  for (auto& m : moved.markers_m) m = T_q_p * m;
  ASSERT_FALSE(moved.validate());
  const PoseSolver solver(cam, moved, PoseConfig{});
  for (const auto& T_cp : samplePoses(500, 10)) {
    const PoseEstimate e = solver.solve(test::projectMarkers(cam, canonical, T_cp));
    ASSERT_TRUE(e.valid) << e.reason;
    const Eigen::Isometry3d truth = T_q_p * T_cp.inverse(Eigen::Isometry);
    EXPECT_LT((e.T_pattern_camera.translation() - truth.translation()).norm(), 1e-6);
    EXPECT_LT(test::rotationAngle(e.T_pattern_camera.linear(), truth.linear()), 1e-6);
    const auto rp = reprojectPattern(cam, moved, e.T_pattern_camera);
    for (int m = 0; m < 4; ++m) EXPECT_LT((rp[m] - e.reprojected_px[m]).norm(), 1e-9);
  }
}

TEST(PoseSolver, PaperPolicyMatchesRobustOnMsSideAndFailsAboveThePattern) {
  const CameraModel cam = CameraModel::defaultVga();
  const Pattern pattern;
  PoseConfig paper_cfg;
  paper_cfg.root_policy = RootPolicy::kPaper;
  paper_cfg.try_other_assignments = false;
  const PoseSolver paper(cam, pattern, paper_cfg);
  OperatingRange below;
  below.height_max_m = 0.85;
  int right = 0, n = 0;
  for (const auto& T_cp : samplePoses(2000, 11, cam, below)) {
    const PoseEstimate e = paper.solve(test::projectMarkers(cam, pattern, T_cp));
    right += e.valid && positionError(e, T_cp) < 1e-6;
    ++n;
  }
  EXPECT_GE(right, 0.99 * n);
  OperatingRange above;
  above.height_min_m = 1.5;
  above.height_max_m = 2.2;
  int wrong_paper = 0, right_robust = 0, m = 0;
  const PoseSolver robust(cam, pattern, PoseConfig{});
  for (const auto& T_cp : samplePoses(500, 12, cam, above)) {
    const auto px = test::projectMarkers(cam, pattern, T_cp);
    const PoseEstimate e = paper.solve(px);
    wrong_paper += !e.valid || positionError(e, T_cp) > 1e-3;
    right_robust += positionError(robust.solve(px), T_cp) < 1e-6;
    ++m;
  }
  std::printf(
      "[P4P policies] paper right in %d of %d below the pattern; above it paper wrong in "
      "%d of %d, robust right in %d\n",
      right, n, wrong_paper, m, right_robust);
  EXPECT_GT(wrong_paper, m / 2);
  EXPECT_GE(right_robust, m - 1);
}

TEST(PoseSolver, ReprojectPatternMatchesTheCamera) {
  const CameraModel cam = CameraModel::defaultVga();
  const Pattern pattern;
  const auto T_cp = samplePoses(1, 13)[0];
  const auto rp = reprojectPattern(cam, pattern, T_cp.inverse(Eigen::Isometry));
  const auto px = test::projectMarkers(cam, pattern, T_cp);
  for (int m = 0; m < 4; ++m) EXPECT_LT((rp[m] - px[m]).norm(), 1e-9);
  Eigen::Isometry3d behind = Eigen::Isometry3d::Identity();  // camera at P's origin, looking +z
  behind.translation() = Eigen::Vector3d(0, 0, 1.0);
  EXPECT_TRUE(std::isnan(reprojectPattern(cam, pattern, behind)[0].x()));
}

TEST(PoseSolver, SolveDoesNotAllocate) {
  CameraModel distorted = CameraModel::defaultVga();
  distorted.distortion[0] = -0.2;
  distorted.num_distortion = 5;
  const Pattern pattern;
  for (const CameraModel& cam : {CameraModel::defaultVga(), distorted}) {
    const PoseSolver solver(cam, pattern, PoseConfig{});
    std::vector<std::array<Eigen::Vector2d, 4>> inputs;
    std::mt19937_64 rng(14);
    std::normal_distribution<double> noise(0.0, 0.5);
    for (const auto& T_cp : samplePoses(200, 15, cam)) {
      auto px = test::projectMarkers(cam, pattern, T_cp);
      inputs.push_back(px);
      for (auto& p : px) p += noise2(noise, rng);
      inputs.push_back(px);
      px[2] += Eigen::Vector2d(25, -10);  // forces the reassignment search
      inputs.push_back(px);
    }
    inputs.push_back({Eigen::Vector2d(NAN, 0), Eigen::Vector2d(1, 1), Eigen::Vector2d(2, 3),
                      Eigen::Vector2d(5, 1)});
    inputs.push_back({Eigen::Vector2d(10, 10), Eigen::Vector2d(20, 20), Eigen::Vector2d(30, 30),
                      Eigen::Vector2d(40, 40)});
    int valid = 0;
    test::startCountingAllocations();
    for (const auto& px : inputs) valid += solver.solve(px).valid;
    EXPECT_EQ(test::stopCountingAllocations(), 0);
    EXPECT_GT(valid, 400);
  }
}

// Reference: OpenCV's SQPnP and IPPE on the same noisy points (reported, and ours must be
// at least as accurate as the better of them, within 20 %).
TEST(PoseSolver, ComparesWithOpenCvSolvePnP) {
  const CameraModel cam = CameraModel::defaultVga();
  const Pattern pattern;
  const PoseSolver solver(cam, pattern, PoseConfig{});
  const cv::Mat K =
      (cv::Mat_<double>(3, 3) << cam.fx_px, 0, cam.cx_px, 0, cam.fy_px, cam.cy_px, 0, 0, 1);
  std::vector<cv::Point3d> object;
  for (const auto& m : pattern.markers_m) object.emplace_back(m.x(), m.y(), m.z());
  std::mt19937_64 rng(16);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<double> ours, sqpnp, ippe;
  for (const auto& T_cp : samplePoses(1000, 17)) {
    auto px = test::projectMarkers(cam, pattern, T_cp);
    for (auto& p : px) p += noise2(noise, rng);
    const PoseEstimate e = solver.solve(px);
    ASSERT_TRUE(e.valid);
    ours.push_back(positionError(e, T_cp));
    std::vector<cv::Point2d> image;
    for (const auto& p : px) image.emplace_back(p.x(), p.y());
    const Eigen::Vector3d truth = T_cp.inverse(Eigen::Isometry).translation();
    for (auto [method, out] : {std::pair{cv::SOLVEPNP_SQPNP, &sqpnp}, {cv::SOLVEPNP_IPPE, &ippe}}) {
      cv::Mat rvec, tvec;
      if (!cv::solvePnP(object, image, K, cv::noArray(), rvec, tvec, false, method)) {
        out->push_back(1e3);
        continue;
      }
      cv::Mat Rm;
      cv::Rodrigues(rvec, Rm);
      Eigen::Matrix3d R;
      Eigen::Vector3d t;
      for (int i = 0; i < 3; ++i) {
        t[i] = tvec.at<double>(i);
        for (int j = 0; j < 3; ++j) R(i, j) = Rm.at<double>(i, j);
      }
      out->push_back((-R.transpose() * t - truth).norm());
    }
  }
  std::printf(
      "[vs OpenCV, 0.3 px noise] position error median / p95 in mm: ours %.2f / %.2f, SQPNP "
      "%.2f / %.2f, IPPE %.2f / %.2f\n",
      1e3 * test::quantile(ours, 0.5), 1e3 * test::quantile(ours, 0.95),
      1e3 * test::quantile(sqpnp, 0.5), 1e3 * test::quantile(sqpnp, 0.95),
      1e3 * test::quantile(ippe, 0.5), 1e3 * test::quantile(ippe, 0.95));
  const double best_median = std::min(test::quantile(sqpnp, 0.5), test::quantile(ippe, 0.5));
  EXPECT_LT(test::quantile(ours, 0.5), 1.2 * best_median);
}

}  // namespace
}  // namespace pingpose
