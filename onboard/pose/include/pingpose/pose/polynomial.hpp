#pragma once
// Real roots of the P3P quartic by Newton's method (the paper's choice), exposed for tests.
#include <array>

namespace pingpose {

struct QuarticRootStats {
  int newton_iterations = 0;   // lock-step Newton iterations (both runs at once)
  bool used_fallback = false;  // true when Newton-with-deflation did not converge
};

// Real roots of c[4] x^4 + c[3] x^3 + c[2] x^2 + c[1] x + c[0] (c[4] != 0) that lie in
// [lo, hi], sorted descending, written to roots; returns their number (0..4). A double root
// counts once or twice depending on rounding.
//
// Newton's method from above the largest root (hi, tightened by Kioustelidis' bound) and
// from below the smallest finds two roots, both are divided out, the remaining quadratic is
// solved in closed form and its roots are polished by Newton on the original quartic. When
// a Newton run does not converge (no real root, or a double root), a Newton-bisection
// search over the intervals between the roots of the derivatives takes over; it needs no
// convergence luck and is only slower. No heap allocation.
int realQuarticRootsInInterval(const std::array<double, 5>& c, double lo, double hi,
                               std::array<double, 4>* roots, QuarticRootStats* stats = nullptr);

}  // namespace pingpose
