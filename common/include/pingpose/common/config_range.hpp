#pragma once
// The allowed values of one configuration field, written once next to the field (in the
// struct's visitFields() list) and checked by both the YAML reader and validate().
#include <Eigen/Core>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace pingpose {

// An interval of doubles, each end open or closed. NaN is never inside; +-infinity is inside
// only when the range says so (allow_infinite), and the YAML reader refuses it anyway.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
  bool allow_infinite = false;

  static constexpr Range any() { return {}; }
  static constexpr Range atLeast(double v) { return {.lo = v}; }
  static constexpr Range above(double v) { return {.lo = v, .lo_open = true}; }
  static constexpr Range closed(double a, double b) { return {.lo = a, .hi = b}; }
  // [a, b)
  static constexpr Range closedOpen(double a, double b) {
    return {.lo = a, .hi = b, .hi_open = true};
  }
  // (a, b]
  static constexpr Range openClosed(double a, double b) {
    return {.lo = a, .hi = b, .lo_open = true};
  }
  static constexpr Range open(double a, double b) {
    return {.lo = a, .hi = b, .lo_open = true, .hi_open = true};
  }
  constexpr Range orInfinite() const {
    Range r = *this;
    r.allow_infinite = true;
    return r;
  }

  bool contains(double v) const {
    if (std::isnan(v) || (!allow_infinite && !std::isfinite(v))) return false;
    if (lo_open ? !(v > lo) : !(v >= lo)) return false;
    if (hi_open ? !(v < hi) : !(v <= hi)) return false;
    return true;
  }
  // "must be >= 0", "must be > 0", "must be in [0, 1)", "must be finite".
  std::string describe() const;
};

// An inclusive range of integers.
struct IntRange {
  long long lo;
  long long hi;
  constexpr bool contains(long long v) const { return v >= lo && v <= hi; }
  std::string describe() const;  // "must be in 1..64"
};

// Shortest text that reads back to the same double ("0", "0.005", "1e-06").
std::string formatLimit(double v);

// Checks a struct's fields against the ranges its visitFields() list gives, and names the
// first bad one by its dotted key under `prefix` ("grid_step_px: must be in 1..64").
class RangeCheck {
 public:
  explicit RangeCheck(std::string prefix = "",
                      std::shared_ptr<std::optional<std::string>> error = nullptr)
      : prefix_(std::move(prefix)),
        error_(error ? std::move(error) : std::make_shared<std::optional<std::string>>()) {}

  RangeCheck child(const char* key) const { return RangeCheck(prefix_ + key + ".", error_); }
  void number(const char* key, const double& v, Range r = Range::any()) {
    if (!r.contains(v)) fail(key, r.describe());
  }
  void integer(const char* key, const int& v, IntRange r) {
    if (!r.contains(v)) fail(key, r.describe());
  }
  void vec3(const char* key, const Eigen::Vector3d& v, Range r = Range::any()) {
    for (int i = 0; i < 3; ++i)
      if (!r.contains(v[i])) return fail(key, "each element " + r.describe());
  }
  void integerList(const char* key, const std::vector<int>& v, IntRange r) {
    for (int x : v)
      if (!r.contains(x)) return fail(key, "each element " + r.describe());
  }
  template <class T>
  void u64(const char*, const T&) {}
  template <class T>
  void u32(const char*, const T&) {}
  void boolean(const char*, const bool&) {}
  void text(const char*, const std::string&) {}
  template <class E>
  void enumeration(const char*, const E&, std::initializer_list<std::pair<const char*, E>>) {}

  const std::optional<std::string>& error() const { return *error_; }

 private:
  void fail(const char* key, const std::string& what) {
    if (!*error_) *error_ = prefix_ + key + ": " + what;
  }
  std::string prefix_;
  std::shared_ptr<std::optional<std::string>> error_;
};

// The first field of `config` outside its range, named relative to the struct.
template <class T>
std::optional<std::string> checkRanges(const T& config) {
  RangeCheck check;
  T copy = config;  // visitFields() takes a mutable struct, for the reader
  visitFields(check, copy);
  return check.error();
}

}  // namespace pingpose
