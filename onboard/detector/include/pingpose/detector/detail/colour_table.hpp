#pragma once
// Detector stage 1, the colour table (src/colour_table.cpp). In the public header's
// directory only because MarkerDetector holds one by value; not part of the API.
#include <array>
#include <cstddef>
#include <cstdint>

namespace pingpose {

struct ColourThresholds;

namespace detector_detail {

// HSV classification of one colour (channels 0..255) against the thresholds.
bool classifyHsv(double b, double g, double r, const ColourThresholds& t);

// Linear bounds every marker colour of the table satisfies (the vector scan's pre-test):
// R >= r_min, G <= (R * g_slope >> 8) + g_offset, B <= (R * b_slope >> 8) + b_offset and
// B <= G + bg_offset. Slopes lie in 0 .. 256 (R * slope fits in 16 bits), offsets in
// -256 .. 255 and r_min in 0 .. 256 (256: no colour passes).
struct PretestBounds {
  int r_min = 256, g_slope = 256, g_offset = 255, b_slope = 256, b_offset = 255, bg_offset = 255;
};

// The 32x32x32 table of quantised (B, G, R) colours that count as marker colour, with the
// projections and bounds the grid scan tests first.
class ColourTable {
 public:
  // Each cell is classified at its centre colour; invalid thresholds accept no colour.
  void build(const ColourThresholds& t);

  static int index(std::uint8_t b, std::uint8_t g, std::uint8_t r) {
    return ((b >> 3) << 10) | ((g >> 3) << 5) | (r >> 3);
  }
  bool bit(int i) const { return (bits_[static_cast<std::size_t>(i) >> 6] >> (i & 63)) & 1u; }
  bool accepts(std::uint8_t b, std::uint8_t g, std::uint8_t r) const { return bit(index(b, g, r)); }
  // (R >> 3, G >> 3) -> some B makes the colour marker colour.
  bool acceptsRg(int r, int g) const { return rg_any_[((r >> 3) << 5) | (g >> 3)] != 0; }
  const std::uint8_t* rgAny() const { return rg_any_.data(); }
  // No accepted cell has R below this; 256 when the table accepts nothing.
  int rMin() const { return bounds_.r_min; }
  const PretestBounds& bounds() const { return bounds_; }

 private:
  // As bits (4 KB: stays in L1 during the flood fill).
  std::array<std::uint64_t, 32 * 32 * 32 / 64> bits_{};
  std::array<std::uint8_t, 32 * 32> rg_any_{};
  PretestBounds bounds_;
};

}  // namespace detector_detail
}  // namespace pingpose
