#pragma once
// The one wording of an argument out of its range, as commands are refused on the link and by
// the flight manager (protocol/PROTOCOL.md 4.4): "WHAT: NAME = VALUE outside [LO, HI]",
// "WHAT: NAME is NaN", "WHAT: NAME is not finite"; numbers as %g.
#include <optional>
#include <string>

namespace pingpose {

// Empty when v is finite and in [lo, hi]; else the refusal text.
std::optional<std::string> rangeError(const char* what, const char* name, double v, double lo,
                                      double hi);

}  // namespace pingpose
