#include "pingpose/common/range_check.hpp"

#include <cmath>
#include <cstdio>

namespace pingpose {
namespace {
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}
}  // namespace

std::optional<std::string> rangeError(const char* what, const char* name, double v, double lo,
                                      double hi) {
  if (std::isnan(v)) return std::string(what) + ": " + name + " is NaN";
  if (!std::isfinite(v)) return std::string(what) + ": " + name + " is not finite";
  if (v < lo || v > hi)
    return std::string(what) + ": " + name + " = " + num(v) + " outside [" + num(lo) + ", " +
           num(hi) + "]";
  return std::nullopt;
}

}  // namespace pingpose
