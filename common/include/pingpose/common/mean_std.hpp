#pragma once
// The one mean and standard deviation of the paper's Tables 1-3, for the scenario report, the
// session export report and the ground station's statistics: the sample standard deviation
// (n - 1), as the paper's tables report it. Welford's update, so long flights do not lose
// precision to a sum of squares.
#include <cmath>

namespace pingpose {

struct MeanStd {
  double mean = 0, stddev = 0;  // stddev 0 below two samples
  int count = 0;
};

class MeanStdAccumulator {
 public:
  void add(double x) {
    ++n_;
    const double d = x - mean_;
    mean_ += d / n_;
    m2_ += d * (x - mean_);
  }
  int count() const { return n_; }
  MeanStd result() const { return {mean_, n_ > 1 ? std::sqrt(m2_ / (n_ - 1)) : 0.0, n_}; }

 private:
  double mean_ = 0, m2_ = 0;
  int n_ = 0;
};

}  // namespace pingpose
