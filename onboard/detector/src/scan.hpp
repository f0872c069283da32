#pragma once
// Stage 2, the grid scan's colour tests. A grid point is tested cheapest first: R alone,
// then (R, G), then the whole table. On raw Bayer with step 4 a whole row of red sites can
// be pre-tested first against the table's linear bounds (PretestBounds); the pre-test
// passes every site the exact test passes, so the scan visits only its survivors and finds
// the same regions. pretestRow is the scalar reference; pretestRowSimd (scan_simd.cpp,
// Google Highway, dispatched at run time) gives the same flags byte for byte.
#include <cstdint>

#include "colour_sampler.hpp"
#include "pingpose/detector/detail/colour_table.hpp"

namespace pingpose::detector_detail {

// A row of the image and its neighbours above and below (mirrored at the image border).
struct RowTriple {
  const std::uint8_t* row;
  const std::uint8_t* up;
  const std::uint8_t* dn;
};

// The centred colour of a red site at x (1 <= x <= width - 2): R is the raw value, G and B
// the rounded means of colourAt().
inline int redSiteGreen(const RowTriple& t, int x) {
  return (t.row[x - 1] + t.row[x + 1] + t.up[x] + t.dn[x] + 2) >> 2;
}
inline int redSiteBlue(const RowTriple& t, int x) {
  return (t.up[x - 1] + t.up[x + 1] + t.dn[x - 1] + t.dn[x + 1] + 2) >> 2;
}

// The exact test of a red grid point away from the left and right border.
inline bool redSiteIsMarker(const ColourTable& table, const RowTriple& t, int x) {
  const int r = t.row[x];
  if (r < table.rMin()) return false;
  const int g = redSiteGreen(t, x);
  if (!table.acceptsRg(r, g)) return false;
  const int b = redSiteBlue(t, x);
  return table.accepts(static_cast<std::uint8_t>(b), static_cast<std::uint8_t>(g),
                       static_cast<std::uint8_t>(r));
}

// The exact test of a BGR pixel.
inline bool bgrIsMarker(const ColourTable& table, const std::uint8_t* p) {
  return p[2] >= table.rMin() && table.acceptsRg(p[2], p[1]) && table.accepts(p[0], p[1], p[2]);
}

// The pre-test of one colour: true when it may be marker colour (every colour the table
// accepts passes).
inline bool pretestPasses(int r, int g, int b, const PretestBounds& k) {
  return r >= k.r_min && g <= ((r * k.g_slope) >> 8) + k.g_offset &&
         b <= ((r * k.b_slope) >> 8) + k.b_offset && b <= g + k.bg_offset;
}

// Pre-test of n sites 4 px apart, the first at x0 (1 <= x0, the last at most width - 2):
// flags[k] = 1 when site x0 + 4 k may be marker colour, else 0. Reads columns x0 - 1 ..
// x0 + 4 n - 3 of the three rows.
void pretestRow(const RowTriple& t, int x0, int n, const PretestBounds& k, std::uint8_t* flags);

// The same flags from SIMD code. Reads columns x0 - 1 .. x0 + 4 n - 2 (one more than
// pretestRow: whole 4-byte groups), so the last site may be at most width - 3.
void pretestRowSimd(const RowTriple& t, int x0, int n, const PretestBounds& k, std::uint8_t* flags);

// The SIMD target that pretestRowSimd runs on this CPU (Highway's name, e.g. "AVX2", "NEON").
const char* pretestSimdTarget();
// False when only a scalar or emulated target was compiled or is available: the scan then
// tests every grid point itself, which is faster than an emulated pre-test.
bool pretestSimdAvailable();

}  // namespace pingpose::detector_detail
