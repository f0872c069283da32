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
//
// near_root (optional): when the quadratic left over has a complex pair, the pair's real
// part, if it lies in [lo, hi] (else NaN). Pixel noise turns two close real roots of a
// P3P into such a pair; the near root then seeds the refinement where the solution was.
int realQuarticRootsInInterval(const std::array<double, 5>& c, double lo, double hi,
                               std::array<double, 4>* roots, QuarticRootStats* stats = nullptr,
                               double* near_root = nullptr);

}  // namespace pingpose
