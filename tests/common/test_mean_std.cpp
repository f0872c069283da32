#include "pingpose/common/mean_std.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace pingpose {
namespace {

TEST(MeanStd, SampleStandardDeviation) {
  MeanStdAccumulator a;
  for (double x : {2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0}) a.add(x);
  const MeanStd m = a.result();
  EXPECT_EQ(m.count, 8);
  EXPECT_DOUBLE_EQ(m.mean, 5.0);
  // Sum of squared deviations 32 over n - 1 = 7 (the population one would be 2).
  EXPECT_DOUBLE_EQ(m.stddev, std::sqrt(32.0 / 7.0));
}

TEST(MeanStd, FewerThanTwoSamplesHaveNoSpread) {
  MeanStdAccumulator a;
  EXPECT_EQ(a.result().count, 0);
  EXPECT_EQ(a.result().stddev, 0.0);
  a.add(3.5);
  EXPECT_EQ(a.result().mean, 3.5);
  EXPECT_EQ(a.result().stddev, 0.0);
}

}  // namespace
}  // namespace pingpose
