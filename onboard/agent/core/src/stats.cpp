#include "pingpose/agent/stats.hpp"

#include <algorithm>
#include <cmath>

namespace pingpose::agent {

namespace {
constexpr double kMin = 0.01;
const double kLogStep = std::log(1.02);
}  // namespace

int RunningStats::binOf(double v) {
  if (!(v > kMin)) return 0;
  const int b = 1 + static_cast<int>(std::log(v / kMin) / kLogStep);
  return std::min(b, kBins - 1);
}

double RunningStats::binValue(int bin) {
  if (bin == 0) return 0.0;
  return kMin * std::exp((bin - 0.5) * kLogStep);
}

void RunningStats::add(double v) {
  if (!std::isfinite(v)) return;
  ++bins_[binOf(v)];
  ++count_;
  sum_ += v;
  max_ = std::max(max_, v);
}

void RunningStats::merge(const RunningStats& o) {
  for (int b = 0; b < kBins; ++b) bins_[b] += o.bins_[b];
  count_ += o.count_;
  sum_ += o.sum_;
  max_ = std::max(max_, o.max_);
}

double RunningStats::quantile(double q) const {
  if (count_ == 0) return 0.0;
  const double target = std::clamp(q, 0.0, 1.0) * (count_ - 1);
  std::uint64_t seen = 0;
  for (int b = 0; b < kBins; ++b) {
    seen += bins_[b];
    if (seen > target) return std::min(binValue(b), max_);
  }
  return max_;
}

}  // namespace pingpose::agent
