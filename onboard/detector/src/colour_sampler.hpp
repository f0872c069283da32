#pragma once
// The colour of one pixel where it is tested: BGR as stored, raw Bayer as a centred 3x3
// bilinear estimate. There is no full demosaic; the scan, the fill and the edges all ask
// this.
#include <array>
#include <cstdint>

#include "pingpose/common/image.hpp"
#include "pingpose/detector/detail/colour_table.hpp"

namespace pingpose::detector_detail {

// Per 2x2 cell position: its own channel and, for green, where the red neighbours are.
enum class SiteKind : std::uint8_t { kRed, kBlue, kGreenRedBeside, kGreenRedAbove };

struct ColourSampler {
  ImageView image;
  int width = 0, height = 0;
  std::array<int, 4> bayer_channel{};  // channel (0 B, 1 G, 2 R) of cell position (y&1)*2+(x&1)
  std::array<SiteKind, 4> site_kind{};

  // Sets the image and, for Bayer, the channel and kind of the four cell positions.
  void reset(const ImageView& view) {
    image = view;
    width = view.width, height = view.height;
    if (!isBayer(view.format)) return;
    for (int c = 0; c < 4; ++c) bayer_channel[c] = bayerChannel(view.format, c & 1, c >> 1);
    for (int c = 0; c < 4; ++c) {
      const int own = bayer_channel[static_cast<std::size_t>(c)];
      const int beside = bayer_channel[static_cast<std::size_t>(c ^ 1)];  // left/right
      site_kind[static_cast<std::size_t>(c)] =
          own == 2   ? SiteKind::kRed
          : own == 0 ? SiteKind::kBlue
                     : (beside == 2 ? SiteKind::kGreenRedBeside : SiteKind::kGreenRedAbove);
    }
  }

  void colourAt(int x, int y, int* b, int* g, int* r) const {
    if (image.format == PixelFormat::kBgr) {
      const std::uint8_t* p = image.row(y) + 3 * x;
      *b = p[0], *g = p[1], *r = p[2];
      return;
    }
    // Centred, so the colour belongs to the pixel centre (a 2x2 window would shift
    // everything by half a pixel). Borders mirror by one pixel, which keeps the Bayer parity.
    const int xm = x > 0 ? x - 1 : x + 1, xp = x < width - 1 ? x + 1 : x - 1;
    const int ym = y > 0 ? y - 1 : y + 1, yp = y < height - 1 ? y + 1 : y - 1;
    const std::uint8_t* r0 = image.row(ym);
    const std::uint8_t* r1 = image.row(y);
    const std::uint8_t* r2 = image.row(yp);
    // All five estimates, then selects (conditional moves): the Bayer site alternates from
    // pixel to pixel in the flood fill, so a branch on it would be mispredicted half the
    // time, and a table pick from the estimates goes through memory.
    const int hs = r1[xm] + r1[xp], vs = r0[x] + r2[x];
    const int own = r1[x], h2 = (hs + 1) >> 1, v2 = (vs + 1) >> 1, cross = (hs + vs + 2) >> 2;
    const int diag = (r0[xm] + r0[xp] + r2[xm] + r2[xp] + 2) >> 2;
    const SiteKind kind = site_kind[((y & 1) << 1) | (x & 1)];
    const bool green = kind == SiteKind::kGreenRedBeside || kind == SiteKind::kGreenRedAbove;
    const bool red_beside = kind == SiteKind::kGreenRedBeside;
    const bool red = kind == SiteKind::kRed;
    *g = green ? own : cross;
    *r = green ? (red_beside ? h2 : v2) : (red ? own : diag);
    *b = green ? (red_beside ? v2 : h2) : (red ? diag : own);
  }

  bool isMarkerPixel(const ColourTable& table, int x, int y) const {
    int b, g, r;
    colourAt(x, y, &b, &g, &r);
    return table.accepts(static_cast<std::uint8_t>(b), static_cast<std::uint8_t>(g),
                         static_cast<std::uint8_t>(r));
  }

  // Orange-ness that mixes linearly with the background at anti-aliased edges.
  double scoreAt(int x, int y) const {
    int b, g, r;
    colourAt(x, y, &b, &g, &r);
    return r - 0.5 * (g + b);
  }
};

}  // namespace pingpose::detector_detail
