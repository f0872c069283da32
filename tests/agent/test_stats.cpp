#include <gtest/gtest.h>

#include "pingpose/agent/stats.hpp"

namespace pingpose::agent {
namespace {

TEST(RunningStats, QuantilesWithinBinWidth) {
  RunningStats s;
  for (int i = 1; i <= 1000; ++i) s.add(i);
  EXPECT_EQ(s.count(), 1000u);
  EXPECT_NEAR(s.mean(), 500.5, 1e-9);
  EXPECT_NEAR(s.quantile(0.5), 500, 500 * 0.025);
  EXPECT_NEAR(s.quantile(0.99), 990, 990 * 0.025);
  EXPECT_DOUBLE_EQ(s.max(), 1000);
  s.add(std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(s.count(), 1000u);
}

TEST(RunningStats, MergeEqualsAddingBoth) {
  RunningStats a, b, both;
  for (int i = 0; i < 100; ++i) {
    a.add(i);
    both.add(i);
    b.add(1000 + i);
    both.add(1000 + i);
  }
  a.merge(b);
  EXPECT_EQ(a.count(), both.count());
  EXPECT_DOUBLE_EQ(a.quantile(0.9), both.quantile(0.9));
}

}  // namespace
}  // namespace pingpose::agent
