#pragma once
// The command-line tools' shared argument handling: one wording of usage errors (exit status
// 2), whole-string integers, and the value after an option.
#include <cstdlib>
#include <iostream>
#include <string>

namespace pingpose::tools {

// "TOOL: msg" and the usage on stderr; returns the usage-error exit status, 2.
inline int usageError(const char* tool, const char* usage, const std::string& msg) {
  std::cerr << tool << ": " << msg << "\n" << usage;
  return 2;
}

// s as a whole base-10 integer within [lo, hi] into *out; false (and *out untouched) otherwise.
template <class Int>
bool parseInt(const std::string& s, long long lo, long long hi, Int* out) {
  char* end = nullptr;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (end == s.c_str() || *end != '\0' || v < lo || v > hi) return false;
  *out = static_cast<Int>(v);
  return true;
}

// The value after argv[*i] into *out, advancing *i past it; false when argv[*i] is the last.
inline bool nextArg(int argc, char** argv, int* i, std::string* out) {
  if (*i + 1 >= argc) return false;
  *out = argv[++*i];
  return true;
}

}  // namespace pingpose::tools
