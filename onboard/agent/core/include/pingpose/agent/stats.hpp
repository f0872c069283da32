#pragma once
// Running statistics of a timing series: count, mean, max and quantiles from a fixed
// log-spaced histogram (no allocation per sample, bounded memory for any run length).
#include <array>
#include <cstdint>

namespace pingpose::agent {

class RunningStats {
 public:
  void add(double value_us);
  void reset() { *this = RunningStats{}; }
  void merge(const RunningStats& other);
  std::uint64_t count() const { return count_; }
  double mean() const { return count_ ? sum_ / count_ : 0.0; }
  double max() const { return max_; }
  // Quantile q in [0, 1], accurate to the histogram's 2 % bin width.
  double quantile(double q) const;

 private:
  // Bins cover 0.01 us .. ~10 s at 2 % per bin.
  static constexpr int kBins = 1100;
  static int binOf(double v);
  static double binValue(int bin);
  std::array<std::uint32_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  double sum_ = 0, max_ = 0;
};

}  // namespace pingpose::agent
