#pragma once
// Stage 4, sub-pixel edges: where a circular region's edge crosses each of its rows and
// columns, from the coverages of a 4-pixel window across the anti-aliased (and
// demosaic-blurred) transition. Scan-line coordinates: first_in is the line's first region
// pixel on the measured side, dir the step outwards (-1: the outside is at lower
// coordinates), t the offset outwards from first_in.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "colour_sampler.hpp"
#include "pingpose/detector/detector.hpp"

namespace pingpose::detector_detail {

// Least contrast (8-bit levels) between the inside and outside levels of a measured edge.
inline constexpr double kMinContrast = 12.0;
// Weight in the circle fit of the edge points of raw lines without red sites (green alone
// has less contrast on an orange ball, so these points scatter more).
inline constexpr double kNoRedLineWeight = 0.4;

inline double clamp01(double a) {
  return a < 0 ? 0.0 : (a > 1 ? 1.0 : a);
}

// An edge's position along a scan line, in pixels outwards from the line's first region
// pixel, from the coverages cov[0..3] (1 inside, 0 outside) of the samples t = -1 .. 2: the
// sum of a window's coverages is the edge's distance from the window's inner end, exact for
// a straight edge. Along the line a box-filtered edge covers a sample partly only within
// (1 + tan theta) / 2 of it (theta between the edge normal and the line: 0.5 px across, 1 px
// at 45 degrees), so the samples further than 0.8 px from the first estimate are counted as
// fully in or out: their noise, and the bias of its clipping at 0 and 1, leave the sum,
// which then rests on the one or two samples the edge crosses. (Past 31 degrees this also
// cuts a little real coverage, zero on average over the edge's phase.)
inline double edgeFromCoverages(const double* cov) {
  constexpr double kSnapPx = 0.8;
  const double e0 = cov[0] + cov[1] + cov[2] + cov[3] - 1.5;
  double sum = 0;
  for (int t = -1; t <= 2; ++t)
    sum += t < e0 - kSnapPx ? 1.0 : (t > e0 + kSnapPx ? 0.0 : cov[t + 1]);
  return sum - 1.5;
}

// The edge on a line of scores (score(i) at coordinate i, linear in the coverage; BGR's
// orange score): inside level at the nearest fully covered sample (the next one when that
// has too little contrast and the run is long enough), outside level 3 px out. False
// without contrast or when the window leaves limit_lo .. limit_hi.
template <class Score>
bool edgeFromScores(const Score& score, int first_in, int last_in, int dir, int limit_lo,
                    int limit_hi, double* pos) {
  const int out = first_in + 3 * dir;
  if (out < limit_lo || out > limit_hi) return false;
  const double s_out = score(out);
  double s_in = score(first_in - dir);
  if ((last_in - first_in) * (-dir) >= 2 && s_in < s_out + kMinContrast)
    s_in = score(first_in - 2 * dir);
  if (s_in - s_out < kMinContrast) return false;
  const double inv = 1.0 / (s_in - s_out);
  double cov[4];
  for (int t = -1; t <= 2; ++t) cov[t + 1] = clamp01((score(first_in + t * dir) - s_out) * inv);
  *pos = first_in + dir * edgeFromCoverages(cov);
  return true;
}

// The edge on a raw Bayer line: raw(t, s) is the sample t pixels outwards from first_in and
// s (-1, 0, 1) across the line; green_par the parity of t on the line's green sites. Each
// sample is normalised by the local levels of its own channel, so the coverage is measured
// at every pixel (a demosaiced colour sees the red edge only at 2-px spacing). A shaded ball
// darkens towards its limb, steeply on the side away from the light, so even the nearest
// fully covered sample is brighter than the ball at the edge, and a level taken there puts
// the edge too far in. The inside level of each channel is therefore a line through its two
// nearest samples (t = -1, -3 and -2, -4; flat when the run is too short), held at its value
// at t = -0.5 for the samples beyond (half a pixel inside the first region pixel: not
// extrapolated further than the shading stays linear). The outside levels are flat (the
// board), so they average two samples of each channel (t = 3, 5 and 4, 6; one near the
// image border, where the edge is still measured) against noise.
template <class Raw>
bool edgeFromRaw(const Raw& raw, int green_par, int first_in, int last_in, int dir, int limit_lo,
                 int limit_hi, double* pos) {
  const auto inside = [&](int t) {
    const int i = first_in + t * dir;
    return i >= limit_lo && i <= limit_hi;
  };
  if (!inside(4)) return false;
  const bool avg_out = inside(6);
  const int run = (last_in - first_in) * (-dir);
  if (run < 3) return false;
  double fg[2], slope[2], bg[2];
  bool ok[2];
  for (int par = 0; par < 2; ++par) {
    const int t_in = par ? -1 : -2, t_out = par ? 3 : 4;
    bg[par] = avg_out ? 0.5 * (raw(t_out, 0) + raw(t_out + 2, 0)) : raw(t_out, 0);
    fg[par] = raw(t_in, 0);
    slope[par] = run >= 2 - t_in ? 0.5 * (fg[par] - raw(t_in - 2, 0)) : 0.0;
    ok[par] = std::abs(fg[par] - bg[par]) >= kMinContrast;
  }
  if (!ok[0] && !ok[1]) return false;
  // The shading scales both channels alike (the ball's colour times the light falling on
  // it; a power-law gamma keeps the ratio), so each channel's slope relative to its level
  // measures the same thing. On a line with both in contrast (red and green; blue and
  // green on a bright board), both take their mean weighted by level (shot noise: a relative
  // slope's variance goes as 1 / level), Sum slope / Sum level. The slopes are kept
  // multiplied by that sum of levels, `scale`, whose division the coverage's own absorbs.
  double scale = 1;
  if (ok[0] && ok[1] && run >= 4 && fg[0] + fg[1] > 0) {
    scale = fg[0] + fg[1];
    const double s = slope[0] + slope[1];
    slope[0] = s * fg[0], slope[1] = s * fg[1];
  }
  // Coverage of the sample at t against its channel's levels; the extrapolated inside
  // level may not come closer to the outside one than half the measured contrast (a
  // noisy slope must not blow the coverage up). c is the level contrast times scale.
  const auto coverage = [&](double v, int par, int t) {
    const double t_in = par ? -1.0 : -2.0;
    const double c0 = fg[par] - bg[par], c0s = c0 * scale;
    double c = c0s + slope[par] * (std::min(t + 0.0, -0.5) - t_in);
    if (c * c0 < 0.5 * c0 * c0s) c = 0.5 * c0s;
    return clamp01((v - bg[par]) * scale / c);
  };
  const int other_par = green_par ^ 1;
  const auto alphaAt = [&](int t) {
    const int par = t & 1;
    if (ok[par]) return coverage(raw(t, 0), par, t);
    // A red or blue site without contrast (blue on a dark board, every other line)
    // takes the green sites above and below it across the scan line: for a straight
    // edge, their mean is at its distance from the edge to first order. (The green sites
    // along the line are a pixel nearer and further, so their mean is the coverage at 2-px
    // spacing: up to 0.5 px off, with the edge's phase.)
    if (par == other_par && ok[green_par])
      return coverage(0.5 * (raw(t, -1) + raw(t, 1)), green_par, t);
    return -1.0;
  };
  // t = -2 .. 3; the outer two only stand in for a missing sample next to them.
  double alpha[6];
  for (int t = -1; t <= 2; ++t) alpha[t + 2] = alphaAt(t);
  alpha[0] = alpha[1] < 0 ? alphaAt(-2) : 0.0;
  alpha[5] = alpha[4] < 0 ? alphaAt(3) : 0.0;
  double cov[4];
  for (int t = -1; t <= 2; ++t) {
    const double a = alpha[t + 2];
    cov[t + 1] = a < 0 ? 0.5 * (alpha[t + 1] + alpha[t + 3]) : a;
  }
  *pos = first_in + dir * edgeFromCoverages(cov);
  return true;
}

// The region whose edges are measured: its label in the label image (width x height of
// the sampler's image), its bounding box and the circle test's circle (cx0, cy0, r0).
struct EdgeRegion {
  const std::uint32_t* labels = nullptr;
  std::uint32_t label = 0;
  const RegionInfo* info = nullptr;
  double cx0 = 0, cy0 = 0, r0 = 0;
};

// The region's sub-pixel edge points, on rows and columns whose edge normal is within 57
// degrees of the line (edge at least 0.55 r0 from the centre along it). xs, ys hold
// capacity points (4 (width + height) is enough: two per row and column). Returns the
// number of points; the first *n_full of them weigh 1 in the circle fit, the others (raw
// lines without red sites) kNoRedLineWeight.
int collectEdgePoints(const ColourSampler& sampler, const EdgeRegion& region, double* xs,
                      double* ys, int capacity, int* n_full);

}  // namespace pingpose::detector_detail
