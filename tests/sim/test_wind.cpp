#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "pingpose/sim/wind.hpp"

namespace pingpose::sim {
namespace {

TEST(WindParams, DefaultsValidateAndErrorsNameTheKey) {
  EXPECT_FALSE(WindParams{}.validate());
  WindParams w;
  w.turbulence_tau_s = 0;
  ASSERT_TRUE(w.validate());
  EXPECT_NE(w.validate()->find("turbulence_tau_s: must be > 0"), std::string::npos);
  w = WindParams{};
  w.gust_max_duration_s = 0.5;
  ASSERT_TRUE(w.validate());
  EXPECT_NE(w.validate()->find("gust_max_duration_s: must be >= gust_min_duration_s"),
            std::string::npos);
}

TEST(Wind, TurbulenceHasTheConfiguredSigmaAndCorrelationTime) {
  WindParams p;
  p.gust_rate_hz = 0;
  Wind wind(p, 2024);
  const double dt = 0.05;
  const int n = 200000;  // 10000 s = 5000 correlation times
  const int lag = static_cast<int>(std::round(p.turbulence_tau_s / dt));
  std::vector<Eigen::Vector3d> v(n);
  for (int k = 0; k < n; ++k) {
    wind.step(dt);
    v[k] = wind.velocity_world_m_s();
  }
  for (int axis = 0; axis < 3; ++axis) {
    double mean = 0, var = 0, cov = 0;
    for (int k = 0; k < n; ++k) mean += v[k][axis];
    mean /= n;
    for (int k = 0; k < n; ++k) var += (v[k][axis] - mean) * (v[k][axis] - mean);
    var /= n;
    for (int k = 0; k + lag < n; ++k) cov += (v[k][axis] - mean) * (v[k + lag][axis] - mean);
    cov /= (n - lag);
    EXPECT_NEAR(std::sqrt(var), 0.3, 0.3 * 0.05) << "axis " << axis;
    // Autocorrelation at lag tau is exp(-1) for a Gauss-Markov process.
    EXPECT_NEAR(cov / var, std::exp(-1.0), 0.05) << "axis " << axis;
    EXPECT_NEAR(mean, 0.0, 0.03) << "axis " << axis;
  }
}

TEST(Wind, GustsAreBoundedHorizontalAndAsFrequentAsConfigured) {
  WindParams p = WindParams::calm();
  p.gust_rate_hz = 0.1;
  Wind wind(p, 7);
  const double dt = 0.01;
  int starts = 0;
  bool was_zero = true;
  double max_speed = 0;
  for (int k = 0; k < 200000; ++k) {  // 2000 s
    wind.step(dt);
    const Eigen::Vector3d v = wind.velocity_world_m_s();
    EXPECT_DOUBLE_EQ(v.z(), 0.0);
    const double s = v.norm();
    max_speed = std::max(max_speed, s);
    const bool zero = s == 0.0;
    if (was_zero && !zero) ++starts;
    was_zero = zero;
  }
  // Overlapping gusts can sum; single gusts peak below gust_max_m_s.
  EXPECT_GT(max_speed, 0.7);
  EXPECT_LT(max_speed, 2.0);
  // ~200 expected (Poisson, sd ~14); overlaps merge a few.
  EXPECT_GT(starts, 150);
  EXPECT_LT(starts, 240);
}

TEST(Wind, SameSeedGivesTheSameWindAndAnotherSeedDoesNot) {
  Wind a(WindParams{}, 5), b(WindParams{}, 5), c(WindParams{}, 6);
  for (int k = 0; k < 5000; ++k) {
    a.step(0.01);
    b.step(0.01);
    c.step(0.01);
    ASSERT_EQ(a.velocity_world_m_s(), b.velocity_world_m_s());
  }
  EXPECT_NE(a.velocity_world_m_s(), c.velocity_world_m_s());
}

TEST(Wind, CalmIsTheMeanWind) {
  WindParams p = WindParams::calm();
  p.mean_world_m_s = Eigen::Vector3d(0.5, -0.2, 0);
  Wind w(p, 1);
  for (int k = 0; k < 100; ++k) w.step(0.1);
  EXPECT_EQ(w.velocity_world_m_s(), p.mean_world_m_s);
}

}  // namespace
}  // namespace pingpose::sim
