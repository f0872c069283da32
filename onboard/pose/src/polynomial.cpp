#include "pingpose/pose/polynomial.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pingpose {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr int kMaxNewtonIterations = 40;
constexpr int kMaxBracketIterations = 100;

// x^N + a[N-1] x^(N-1) + ... + a[0].
template <int N>
struct Monic {
  std::array<double, N> a;

  // Value, derivative and a bound on the rounding error of the value (Horner).
  void eval(double x, double* f, double* df, double* noise) const {
    double p = 1.0, dp = 0.0, e = 1.0;
    const double ax = std::abs(x);
    for (int i = N - 1; i >= 0; --i) {
      dp = dp * x + p;
      p = p * x + a[i];
      e = e * ax + std::abs(a[i]);
    }
    *f = p;
    *df = dp;
    *noise = 4.0 * N * kEps * e;
  }
};

// Newton from x0 and from x1 at once: the two runs are independent, so advancing them in
// lock-step lets their dependency chains overlap (docs/benchmarks.md has what it saves). A run
// succeeds when its iterate reaches the rounding noise of p or its step becomes relatively
// tiny (the error is then the square of that); it fails when it leaves a generous
// neighbourhood of [lo, hi], meets a zero slope, or does not settle.
bool newtonPair(const Monic<4>& p, double x0, double x1, double lo, double hi, double* r0,
                double* r1, int* iterations) {
  const double width = hi - lo;
  const double scale = std::abs(lo) + std::abs(hi) + width;
  const auto& a = p.a;
  double x[2] = {x0, x1};
  bool done[2] = {false, false};
  for (int it = 0; it < kMaxNewtonIterations; ++it) {
    double f[2], df[2], noise[2];
    for (int k = 0; k < 2; ++k) {
      // Estrin's scheme: half of Horner's chain of dependent operations.
      const double v = x[k], av = std::abs(v), v2 = v * v;
      f[k] = (a[0] + a[1] * v) + v2 * ((a[2] + a[3] * v) + v2);
      df[k] = (a[1] + 2.0 * a[2] * v) + v2 * (3.0 * a[3] + 4.0 * v);
      noise[k] = 16.0 * kEps *
                 ((((av + std::abs(a[3])) * av + std::abs(a[2])) * av + std::abs(a[1])) * av +
                  std::abs(a[0]));
    }
    ++*iterations;
    for (int k = 0; k < 2; ++k) {
      if (done[k]) continue;
      if (std::abs(f[k]) <= noise[k]) {
        done[k] = true;
        continue;
      }
      const double step = f[k] / df[k];
      if (!std::isfinite(step)) return false;
      x[k] -= step;
      if (std::abs(step) <= 1e-10 * scale) {
        done[k] = true;
        continue;
      }
      if (!(x[k] > lo - width && x[k] < hi + width)) return false;
    }
    if (done[0] && done[1]) {
      *r0 = x[0];
      *r1 = x[1];
      return true;
    }
  }
  return false;
}

// A few Newton steps on the full quartic; keeps the better of start and result so a step
// next to a double root cannot throw the root away.
double polish(const Monic<4>& p, double x, double scale) {
  double f, df, noise;
  p.eval(x, &f, &df, &noise);
  for (int it = 0; it < 4; ++it) {
    if (std::abs(f) <= noise) break;
    const double step = f / df;
    if (!std::isfinite(step)) break;
    const double xn = x - step;
    double fn, dfn, noisen;
    p.eval(xn, &fn, &dfn, &noisen);
    if (!(std::abs(fn) < std::abs(f))) break;
    x = xn;
    f = fn;
    df = dfn;
    noise = noisen;
    if (std::abs(step) <= 4.0 * kEps * scale) break;
  }
  return x;
}

// Root in (u, w) where p(u) and p(w) have opposite signs: Newton, falling back to bisection
// whenever the Newton step leaves the bracket. Always converges.
template <int N>
double bracketedNewton(const Monic<N>& p, double u, double w, double fu, double scale) {
  double x = 0.5 * (u + w);
  for (int it = 0; it < kMaxBracketIterations; ++it) {
    double f, df, noise;
    p.eval(x, &f, &df, &noise);
    if (std::abs(f) <= noise) return x;
    if ((f > 0) == (fu > 0)) {
      u = x;
    } else {
      w = x;
    }
    double xn = x - f / df;
    if (!(xn > u && xn < w)) xn = 0.5 * (u + w);  // also catches df == 0 (inf/NaN)
    if (std::abs(xn - x) <= 4.0 * kEps * scale || w - u <= 4.0 * kEps * scale) return xn;
    x = xn;
  }
  return x;
}

// Roots of p in [knots[0], knots[k-1]] where the knots include every critical point of p
// in that interval, so p is monotone between neighbouring knots. A knot where p touches
// zero within rounding (a double root) counts as a root.
template <int N>
int rootsBetweenKnots(const Monic<N>& p, const double* knots, int num_knots, double scale,
                      double* out) {
  int n = 0;
  std::array<double, 6> f{};
  std::array<bool, 6> zero{};
  for (int i = 0; i < num_knots; ++i) {
    double df, noise;
    p.eval(knots[i], &f[i], &df, &noise);
    zero[i] = std::abs(f[i]) <= 8.0 * noise;
  }
  for (int i = 0; i < num_knots; ++i) {
    if (zero[i]) {
      if (n == 0 || std::abs(out[n - 1] - knots[i]) > 4.0 * kEps * scale) out[n++] = knots[i];
      continue;
    }
    if (i + 1 < num_knots && !zero[i + 1] && (f[i] > 0) != (f[i + 1] > 0))
      out[n++] = bracketedNewton(p, knots[i], knots[i + 1], f[i], scale);
  }
  return n;
}

// Real roots of x^2 + b x + c in (lo, hi), ascending.
int quadraticRootsInside(double b, double c, double lo, double hi, double* out) {
  const double disc = b * b - 4.0 * c;
  if (disc < 0) return 0;
  const double t = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  double r0 = t, r1 = t != 0.0 ? c / t : 0.0;
  if (r0 > r1) std::swap(r0, r1);
  int n = 0;
  if (r0 > lo && r0 < hi) out[n++] = r0;
  if (r1 > lo && r1 < hi && r1 != r0) out[n++] = r1;
  return n;
}

// The fallback: roots of p'' in closed form, then roots of p' between them, then roots of p
// between those, each by bracketed Newton. Ascending.
int derivativeCascade(const Monic<4>& p, double lo, double hi, double scale, double* out) {
  const auto& a = p.a;
  std::array<double, 6> knots{};
  knots[0] = lo;
  int k = 1 + quadraticRootsInside(0.5 * a[3], a[2] / 6.0, lo, hi, &knots[1]);  // p'' / 12
  knots[k++] = hi;
  const Monic<3> dp{{0.25 * a[1], 0.5 * a[2], 0.75 * a[3]}};  // p' / 4
  std::array<double, 4> crit{};
  const int nc = rootsBetweenKnots(dp, knots.data(), k, scale, crit.data());
  std::array<double, 6> knots2{};
  int k2 = 0;
  knots2[k2++] = lo;
  for (int i = 0; i < nc; ++i)
    if (crit[i] > lo && crit[i] < hi) knots2[k2++] = crit[i];
  knots2[k2++] = hi;
  return rootsBetweenKnots(p, knots2.data(), k2, scale, out);
}

// min(limit, Kioustelidis' bound): every positive root of x^4 + a3 x^3 + ... + a0 is below
// 2 max over the negative a_i of |a_i|^(1 / (4 - i)) (0 when no coefficient is negative).
// A term's root is taken only when it can raise the maximum, and none once the maximum
// reaches limit / 2: the roots (a cube root among them) are the bound's whole cost.
[[gnu::always_inline]] inline double positiveRootBound(double a3, double a2, double a1, double a0,
                                                       double limit) {
  const double half = 0.5 * limit;
  double m = a3 < 0 ? -a3 : 0.0;
  if (m >= half) return limit;
  if (a2 < 0 && -a2 > m * m) m = std::sqrt(-a2);
  if (m >= half) return limit;
  if (a0 < 0 && -a0 > (m * m) * (m * m)) m = std::sqrt(std::sqrt(-a0));
  if (m >= half) return limit;
  if (a1 < 0 && -a1 > m * m * m) m = std::cbrt(-a1);
  return std::min(limit, 2.0 * m);
}

}  // namespace

int realQuarticRootsInInterval(const std::array<double, 5>& c, double lo, double hi,
                               std::array<double, 4>* roots, QuarticRootStats* stats,
                               double* near_root) {
  if (near_root) *near_root = std::numeric_limits<double>::quiet_NaN();
  QuarticRootStats local;
  QuarticRootStats& st = stats ? *stats : local;
  st = QuarticRootStats{};
  for (double ci : c)
    if (!std::isfinite(ci)) return 0;
  if (!(c[4] != 0.0) || !(lo <= hi) || !std::isfinite(lo) || !std::isfinite(hi)) return 0;
  const double inv = 1.0 / c[4];
  const Monic<4> p{{c[0] * inv, c[1] * inv, c[2] * inv, c[3] * inv}};
  const auto& a = p.a;
  const double scale = std::abs(lo) + std::abs(hi) + (hi - lo);
  const double margin = 1e-6 * (hi - lo) + 4.0 * kEps * scale;

  // Newton from above the largest and from below the smallest real root (start points
  // tightened by root bounds), then divide out both and solve the quadratic left over.
  // (A bound on the negative roots is one on the positive roots of p(-x).)
  const double start_hi = hi > 0 ? positiveRootBound(a[3], a[2], a[1], a[0], hi) : hi;
  const double start_lo = lo < 0 ? -positiveRootBound(-a[3], a[2], -a[1], a[0], -lo) : lo;
  std::array<double, 4> r{};
  int n = 0;
  bool converged = false;
  double r_hi = 0, r_lo = 0;
  if (newtonPair(p, start_hi, start_lo, lo, hi, &r_hi, &r_lo, &st.newton_iterations) &&
      std::abs(r_hi - r_lo) > 1e-9 * scale) {
    converged = true;
    r[n++] = r_hi;
    r[n++] = r_lo;
    // p = (x^2 - S x + P)(x^2 + q1 x + q0).
    const double S = r_hi + r_lo, P = r_hi * r_lo;
    const double q1 = a[3] + S;
    const double q0 = a[2] + S * q1 - P;
    double disc = 0.25 * q1 * q1 - q0;
    // A slightly negative discriminant is a double root lost to rounding (two P3P
    // solutions merging); keep it, the P3P's consistency checks reject it if it is not one.
    if (disc < 0 && disc > -1e-10 * (0.25 * q1 * q1 + std::abs(q0))) disc = 0;
    if (disc >= 0) {
      const double t = -0.5 * q1 - std::copysign(std::sqrt(disc), q1);
      r[n++] = polish(p, t, scale);
      if (t != 0.0) r[n++] = polish(p, q0 / t, scale);
    } else if (near_root && -0.5 * q1 >= lo && -0.5 * q1 <= hi) {
      *near_root = -0.5 * q1;
    }
  }
  if (!converged) {
    st.used_fallback = true;
    double out[6];
    const int m = derivativeCascade(p, lo, hi, scale, out);
    n = 0;
    for (int i = 0; i < m && n < 4; ++i) r[n++] = polish(p, out[i], scale);
  }

  std::sort(r.begin(), r.begin() + n, [](double x, double y) { return x > y; });
  int m = 0;
  for (int i = 0; i < n; ++i) {
    if (!(r[i] >= lo - margin && r[i] <= hi + margin)) continue;
    if (m > 0 && std::abs((*roots)[m - 1] - r[i]) <= 16.0 * kEps * scale) continue;
    (*roots)[m++] = r[i];
  }
  return m;
}

}  // namespace pingpose
