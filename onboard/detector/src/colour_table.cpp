// Stage 1: the colour table and the scan's pre-test bounds fitted to it.
#include "pingpose/detector/detail/colour_table.hpp"

#include <algorithm>
#include <limits>

#include "pingpose/detector/detector.hpp"

namespace pingpose::detector_detail {
namespace {

bool hueInRange(double h, double lo, double hi) {
  for (double k : {-360.0, 0.0, 360.0})
    if (h + k >= lo && h + k <= hi) return true;
  return false;
}

using Projection = std::array<std::uint8_t, 32 * 32>;

// The tightest line C <= (a R >> 8) + offset above every accepted cell's worst corner
// (lowest R, highest C of the cell), judged at a bright orange's R of 160; r_any holds
// (R >> 3, C >> 3) pairs of accepted cells. Leaves slope 256, offset 255 when none is.
void fitEnvelope(const Projection& r_any, int* slope, int* offset) {
  int best_cost = std::numeric_limits<int>::max();
  *slope = 256, *offset = 255;
  for (int a = 0; a <= 256; a += 4) {
    int off = std::numeric_limits<int>::min();
    for (int ri = 0; ri < 32; ++ri)
      for (int ci = 0; ci < 32; ++ci)
        if (r_any[static_cast<std::size_t>((ri << 5) | ci)])
          off = std::max(off, 8 * ci + 7 - ((a * 8 * ri) >> 8));
    if (off == std::numeric_limits<int>::min()) return;  // no colour accepted
    const int cost = ((a * 160) >> 8) + off;
    if (cost < best_cost) best_cost = cost, *slope = a, *offset = off;
  }
}

// B <= G + offset over every accepted cell (orange has G >= B; rejects pinks and purples).
int fitBlueGreenOffset(const Projection& gb_any) {
  int bg = std::numeric_limits<int>::min();
  for (int gi = 0; gi < 32; ++gi)
    for (int bi = 0; bi < 32; ++bi)
      if (gb_any[static_cast<std::size_t>((gi << 5) | bi)]) bg = std::max(bg, 8 * bi + 7 - 8 * gi);
  return bg != std::numeric_limits<int>::min() ? bg : 255;
}

}  // namespace

bool classifyHsv(double b, double g, double r, const ColourThresholds& t) {
  const double mx = std::max({b, g, r}), mn = std::min({b, g, r});
  if (mx <= 0.0) return false;
  const double v = mx / 255.0, s = (mx - mn) / mx;
  if (v < t.min_value || s < t.min_saturation) return false;
  const double d = mx - mn;
  if (d <= 0.0) return false;
  double h;
  if (mx == r)
    h = 60.0 * (g - b) / d;
  else if (mx == g)
    h = 60.0 * (2.0 + (b - r) / d);
  else
    h = 60.0 * (4.0 + (r - g) / d);
  if (h < 0) h += 360.0;
  return hueInRange(h, t.hue_min_deg, t.hue_max_deg);
}

void ColourTable::build(const ColourThresholds& t) {
  const bool valid = !t.validate().has_value();
  bits_.fill(0);
  rg_any_.fill(0);
  bounds_ = PretestBounds{};
  // The other two projections of the table, for the pre-test's bounds.
  Projection rb_any{}, gb_any{};
  for (int bi = 0; bi < 32; ++bi)
    for (int gi = 0; gi < 32; ++gi)
      for (int ri = 0; ri < 32; ++ri) {
        // Each cell stands for the 8x8x8 colours around its centre.
        if (!valid || !classifyHsv(bi * 8 + 3.5, gi * 8 + 3.5, ri * 8 + 3.5, t)) continue;
        const int i = index(static_cast<std::uint8_t>(bi << 3), static_cast<std::uint8_t>(gi << 3),
                            static_cast<std::uint8_t>(ri << 3));
        bits_[static_cast<std::size_t>(i) >> 6] |= std::uint64_t{1} << (i & 63);
        bounds_.r_min = std::min(bounds_.r_min, ri * 8);
        rg_any_[static_cast<std::size_t>((ri << 5) | gi)] = 1;
        rb_any[static_cast<std::size_t>((ri << 5) | bi)] = 1;
        gb_any[static_cast<std::size_t>((gi << 5) | bi)] = 1;
      }
  fitEnvelope(rg_any_, &bounds_.g_slope, &bounds_.g_offset);
  fitEnvelope(rb_any, &bounds_.b_slope, &bounds_.b_offset);
  bounds_.bg_offset = fitBlueGreenOffset(gb_any);
}

}  // namespace pingpose::detector_detail
