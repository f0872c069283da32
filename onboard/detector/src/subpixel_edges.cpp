// Stage 4: the sub-pixel edge points of a circular region.
#include "subpixel_edges.hpp"

#include <algorithm>

namespace pingpose::detector_detail {

namespace {

// An edge lies within -1.5 .. 2.5 px outwards of the line's first region pixel (the 4-pixel
// coverage window), in practice within kMaxEdgeShift, so a line whose first pixel is nearer
// the centre than min_off - kMaxEdgeShift is not measured at all.
constexpr double kMaxEdgeShift = 2.0;

// Edge points go to the front of xs, ys (full weight) or, for raw lines without red
// sites, to the back (rest); gather() then moves the rest behind the others.
struct PointSink {
  double* xs;
  double* ys;
  int capacity;
  int n = 0, n_rest = 0;
  void add(bool rest, double x, double y) {
    const int i = rest ? capacity - 1 - n_rest++ : n++;
    xs[i] = x, ys[i] = y;
  }
  int gather() {
    std::copy(xs + capacity - n_rest, xs + capacity, xs + n);
    std::copy(ys + capacity - n_rest, ys + capacity, ys + n);
    return n + n_rest;
  }
};

struct EdgeContext {
  const ColourSampler& sampler;
  const EdgeRegion& region;
  bool bayer;
  // Lines whose edge normal is within 57 degrees of the scan direction: past 45 degrees a
  // boundary pixel is measured along both axes, for more points on the circle fit.
  double min_off;
  // A raw line holding neither site a nor site b as red (cell positions).
  bool noRed(int site_a, int site_b) const {
    return bayer && sampler.bayer_channel[site_a] != 2 && sampler.bayer_channel[site_b] != 2;
  }
};

// Both edges of each row of the region.
void rowEdges(const EdgeContext& ctx, PointSink* sink) {
  const ColourSampler& s = ctx.sampler;
  const RegionInfo& info = *ctx.region.info;
  const std::uint32_t lbl = ctx.region.label;
  const int w = s.width;
  const double cx0 = ctx.region.cx0;
  for (int y = info.y_min; y <= info.y_max; ++y) {
    const std::uint32_t* row = ctx.region.labels + static_cast<std::size_t>(y) * w;
    int xl = info.x_min;
    while (xl <= info.x_max && row[xl] != lbl) ++xl;
    if (xl > info.x_max) continue;
    int xr = info.x_max;
    while (row[xr] != lbl) --xr;
    if (xr - xl < 1) continue;
    // The lines across mirror at the image border (the mirrored line has the same sites).
    const std::uint8_t* rows[3] = {s.image.row(y > 0 ? y - 1 : y + 1), s.image.row(y),
                                   s.image.row(y < s.height - 1 ? y + 1 : y - 1)};
    const auto score = [&](int x) { return s.scoreAt(x, y); };
    const bool rest = ctx.noRed((y & 1) << 1, ((y & 1) << 1) | 1);
    double e;
    for (int side = 0; side < 2; ++side) {
      const int first = side == 0 ? xl : xr, last = side == 0 ? xr : xl, dir = side == 0 ? -1 : 1;
      if (std::abs(first - cx0) + kMaxEdgeShift < ctx.min_off) continue;  // could only be dropped
      const auto raw = [&](int t, int si) {
        return static_cast<double>(rows[si + 1][first + t * dir]);
      };
      const int green_par = s.bayer_channel[((y & 1) << 1) | (first & 1)] == 1 ? 0 : 1;
      const bool got = ctx.bayer ? edgeFromRaw(raw, green_par, first, last, dir, 0, w - 1, &e)
                                 : edgeFromScores(score, first, last, dir, 0, w - 1, &e);
      if (got && std::abs(e - cx0) >= ctx.min_off) sink->add(rest, e, y);
    }
  }
}

// Both edges of each column of the region.
void columnEdges(const EdgeContext& ctx, PointSink* sink) {
  const ColourSampler& s = ctx.sampler;
  const RegionInfo& info = *ctx.region.info;
  const std::uint32_t lbl = ctx.region.label;
  const std::uint32_t* labels = ctx.region.labels;
  const int w = s.width;
  const double cy0 = ctx.region.cy0;
  for (int x = info.x_min; x <= info.x_max; ++x) {
    int yt = info.y_min;
    while (yt <= info.y_max && labels[static_cast<std::size_t>(yt) * w + x] != lbl) ++yt;
    if (yt > info.y_max) continue;
    int yb = info.y_max;
    while (labels[static_cast<std::size_t>(yb) * w + x] != lbl) --yb;
    if (yb - yt < 1) continue;
    const int cols[3] = {x > 0 ? x - 1 : x + 1, x, x < w - 1 ? x + 1 : x - 1};
    const auto score = [&](int y) { return s.scoreAt(x, y); };
    const bool rest = ctx.noRed(x & 1, 2 | (x & 1));
    double e;
    for (int side = 0; side < 2; ++side) {
      const int first = side == 0 ? yt : yb, last = side == 0 ? yb : yt, dir = side == 0 ? -1 : 1;
      if (std::abs(first - cy0) + kMaxEdgeShift < ctx.min_off) continue;
      const auto raw = [&](int t, int si) {
        return static_cast<double>(s.image.row(first + t * dir)[cols[si + 1]]);
      };
      const int green_par = s.bayer_channel[((first & 1) << 1) | (x & 1)] == 1 ? 0 : 1;
      const bool got = ctx.bayer
                           ? edgeFromRaw(raw, green_par, first, last, dir, 0, s.height - 1, &e)
                           : edgeFromScores(score, first, last, dir, 0, s.height - 1, &e);
      if (got && std::abs(e - cy0) >= ctx.min_off) sink->add(rest, x, e);
    }
  }
}

}  // namespace

int collectEdgePoints(const ColourSampler& sampler, const EdgeRegion& region, double* xs,
                      double* ys, int capacity, int* n_full) {
  const EdgeContext ctx{sampler, region, isBayer(sampler.image.format), 0.55 * region.r0};
  PointSink sink{xs, ys, capacity};
  rowEdges(ctx, &sink);
  columnEdges(ctx, &sink);
  *n_full = sink.n;
  return sink.gather();
}

}  // namespace pingpose::detector_detail
