#include "pingpose/common/config_range.hpp"

#include <charconv>

namespace pingpose {

std::string formatLimit(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string Range::describe() const {
  const bool has_lo = std::isfinite(lo);
  const bool has_hi = std::isfinite(hi);
  if (has_lo && has_hi)
    return std::string("must be in ") + (lo_open ? "(" : "[") + formatLimit(lo) + ", " +
           formatLimit(hi) + (hi_open ? ")" : "]");
  if (has_lo) return std::string("must be ") + (lo_open ? "> " : ">= ") + formatLimit(lo);
  if (has_hi) return std::string("must be ") + (hi_open ? "< " : "<= ") + formatLimit(hi);
  return "must be finite";
}

std::string IntRange::describe() const {
  return "must be in " + std::to_string(lo) + ".." + std::to_string(hi);
}

}  // namespace pingpose
