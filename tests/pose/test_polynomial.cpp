#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "pingpose/pose/polynomial.hpp"

namespace pingpose {
namespace {

// (x - r0)(x - r1)(x^2 + b x + c) scaled by k, as c[0..4].
std::array<double, 5> fromFactors(double k, double r0, double r1, double b, double c) {
  const double s = r0 + r1, p = r0 * r1;
  // (x^2 - s x + p)(x^2 + b x + c)
  return {k * p * c, k * (p * b - s * c), k * (c - s * b + p), k * (b - s), k};
}

TEST(QuarticRoots, FourSeparatedRealRoots) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.15, 0.15);
  for (int trial = 0; trial < 2000; ++trial) {
    std::array<double, 4> truth{u(rng), u(rng), u(rng), u(rng)};
    std::sort(truth.begin(), truth.end(), std::greater<>());
    bool separated = true;
    for (int i = 0; i < 3; ++i) separated &= truth[i] - truth[i + 1] > 1e-3;
    if (!separated) continue;
    const double s = truth[2] + truth[3], p = truth[2] * truth[3];
    const auto c = fromFactors(1.3, truth[0], truth[1], -s, p);
    std::array<double, 4> roots{};
    ASSERT_EQ(realQuarticRootsInInterval(c, -0.15, 0.15, &roots), 4) << trial;
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(roots[i], truth[i], 1e-11) << trial;
  }
}

TEST(QuarticRoots, ComplexPairAndRootsOutsideTheIntervalAreNotReported) {
  std::array<double, 4> roots{};
  // Real roots 0.05 and -0.02, complex pair -0.01 +- 0.1i.
  EXPECT_EQ(
      realQuarticRootsInInterval(fromFactors(1.0, 0.05, -0.02, 0.02, 0.0101), -0.15, 0.15, &roots),
      2);
  EXPECT_NEAR(roots[0], 0.05, 1e-13);
  EXPECT_NEAR(roots[1], -0.02, 1e-13);
  // Real roots 0.5 and 0.05 with 0.5 outside [-0.15, 0.15]; no real root from the pair.
  EXPECT_EQ(realQuarticRootsInInterval(fromFactors(2.0, 0.5, 0.05, 0.0, 1.0), -0.15, 0.15, &roots),
            1);
  EXPECT_NEAR(roots[0], 0.05, 1e-13);
  // x^2 (x^2 + 1): a double root at 0; (x^2 + 1)^2: no real root.
  ASSERT_GE(realQuarticRootsInInterval(fromFactors(1.0, 0.0, 0.0, 0.0, 1.0), -0.15, 0.15, &roots),
            1);
  EXPECT_NEAR(roots[0], 0.0, 1e-7);
  EXPECT_EQ(realQuarticRootsInInterval({1.0, 0.0, 2.0, 0.0, 1.0}, -0.15, 0.15, &roots), 0);
}

TEST(QuarticRoots, ComplexPairAboveTheRealRootsFallsBackAndStillFindsThem) {
  // Newton from the top meets the complex pair 0.1 +- 0.001i before any real root.
  const auto c = fromFactors(1.0, -0.12, -0.1, -0.2, 0.010001);
  std::array<double, 4> roots{};
  QuarticRootStats stats;
  ASSERT_EQ(realQuarticRootsInInterval(c, -0.15, 0.15, &roots, &stats), 2);
  EXPECT_TRUE(stats.used_fallback);
  EXPECT_NEAR(roots[0], -0.1, 1e-12);
  EXPECT_NEAR(roots[1], -0.12, 1e-12);
}

TEST(QuarticRoots, DoubleRootIsFound) {
  // (x - 0.03)^2 (x + 0.1)(x - 0.12)
  const auto c = fromFactors(1.0, -0.1, 0.12, -0.06, 0.0009);
  std::array<double, 4> roots{};
  const int n = realQuarticRootsInInterval(c, -0.15, 0.15, &roots);
  ASSERT_GE(n, 3);
  EXPECT_NEAR(roots[0], 0.12, 1e-12);
  EXPECT_NEAR(roots[1], 0.03, 1e-7);
  EXPECT_NEAR(roots[n - 1], -0.1, 1e-12);
}

TEST(QuarticRoots, AgreesWithCompanionMatrixOnRandomQuartics) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  int compared = 0, fallback = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::array<double, 5> c{g(rng), g(rng), g(rng), g(rng), g(rng)};
    if (std::abs(c[4]) < 0.1) continue;
    Eigen::Matrix4d companion = Eigen::Matrix4d::Zero();
    for (int i = 0; i < 4; ++i) companion(i, 3) = -c[i] / c[4];
    for (int i = 1; i < 4; ++i) companion(i, i - 1) = 1.0;
    const Eigen::Vector4cd ev = Eigen::EigenSolver<Eigen::Matrix4d>(companion).eigenvalues();
    std::vector<double> truth;
    bool ambiguous = false;
    for (int i = 0; i < 4; ++i) {
      if (std::abs(ev[i].imag()) < 1e-9 && std::abs(ev[i].real()) < 2.0)
        truth.push_back(ev[i].real());
      else if (std::abs(ev[i].imag()) < 1e-3 || std::abs(std::abs(ev[i].real()) - 2.0) < 1e-3)
        ambiguous = true;
    }
    for (std::size_t i = 0; i < truth.size(); ++i)
      for (std::size_t j = i + 1; j < truth.size(); ++j)
        ambiguous |= std::abs(truth[i] - truth[j]) < 1e-4;
    if (ambiguous) continue;
    std::sort(truth.begin(), truth.end(), std::greater<>());
    std::array<double, 4> roots{};
    QuarticRootStats stats;
    const int n = realQuarticRootsInInterval(c, -2.0, 2.0, &roots, &stats);
    fallback += stats.used_fallback;
    ASSERT_EQ(n, static_cast<int>(truth.size())) << trial;
    for (int i = 0; i < n; ++i) EXPECT_NEAR(roots[i], truth[i], 1e-8) << trial;
    ++compared;
  }
  EXPECT_GT(compared, 1900);
  RecordProperty("fallback_count", fallback);
}

TEST(QuarticRoots, RejectsNonFiniteAndZeroLeadingCoefficient) {
  std::array<double, 4> roots{};
  EXPECT_EQ(realQuarticRootsInInterval({1, 2, 3, 4, 0}, -1, 1, &roots), 0);
  EXPECT_EQ(realQuarticRootsInInterval({1, NAN, 3, 4, 1}, -1, 1, &roots), 0);
  EXPECT_EQ(realQuarticRootsInInterval({-1, 0, 0, 0, 1}, 1, -1, &roots), 0);
}

}  // namespace
}  // namespace pingpose
