// Stage 3: the flood fill of a region and the circle test of its boundary pixels.
#include "regions.hpp"

#include <Eigen/Core>
#include <cmath>
#include <numbers>

#include "circle_fit.hpp"

// The fill's per-pixel steps are inlined into its loops (GCC otherwise outlines the run
// extension, a call per run).
#if defined(__GNUC__)
#define PINGPOSE_ALWAYS_INLINE __attribute__((always_inline))
#else
#define PINGPOSE_ALWAYS_INLINE
#endif

namespace pingpose::detector_detail {
namespace {

// splitmix64: tiny, seedable, good enough for picking contour triples.
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  int below(int n) { return static_cast<int>((next() >> 33) % static_cast<std::uint64_t>(n)); }
};

double dist2(double x0, double y0, double x1, double y1) {
  return (x0 - x1) * (x0 - x1) + (y0 - y1) * (y0 - y1);
}

// Randomized Hough Transform: circles through triples of well-spread boundary points vote
// in a merged accumulator (cells within tol in centre and radius, each the running mean of
// its votes). False when no triple gave a circle; else *best is the most voted cell.
bool houghBestCircle(std::span<const std::int32_t> pts, int extent, double tol,
                     const DetectorConfig& config, std::uint64_t seed, double* acc, Circle* best) {
  const int n = static_cast<int>(pts.size());
  // Triples of nearby points give wild circles; demand a spread of a quarter of the size.
  const double min_sep2 = std::pow(0.25 * extent, 2);
  const double max_r = 0.75 * extent + 2.0;
  SplitMix64 rng{seed};
  int cells = 0;
  // A cell holding four votes (a twelfth of the default draws) is the circle: on a ball
  // nearly every valid triple votes for it, and further draws only refine its mean, which
  // the least squares refinement does anyway; the support is measured on all boundary
  // points either way. A ragged blob whose votes scatter still takes all draws.
  const int early_votes = std::max(4, config.rht_iterations / 12);
  for (int it = 0; it < config.rht_iterations; ++it) {
    const std::uint32_t pa = static_cast<std::uint32_t>(pts[rng.below(n)]);
    const std::uint32_t pb = static_cast<std::uint32_t>(pts[rng.below(n)]);
    const std::uint32_t pc = static_cast<std::uint32_t>(pts[rng.below(n)]);
    const double ax = unpackX(pa), ay = unpackY(pa), bx = unpackX(pb), by = unpackY(pb);
    const double qx = unpackX(pc), qy = unpackY(pc);
    if (dist2(ax, ay, bx, by) < min_sep2 || dist2(ax, ay, qx, qy) < min_sep2 ||
        dist2(bx, by, qx, qy) < min_sep2)
      continue;
    const double den = 2.0 * (ax * (by - qy) + bx * (qy - ay) + qx * (ay - by));
    if (std::abs(den) < 1e-9) continue;
    const double a2 = ax * ax + ay * ay, b2 = bx * bx + by * by, q2 = qx * qx + qy * qy;
    const double ux = (a2 * (by - qy) + b2 * (qy - ay) + q2 * (ay - by)) / den;
    const double uy = (a2 * (qx - bx) + b2 * (ax - qx) + q2 * (bx - ax)) / den;
    const double r = std::sqrt(dist2(ux, uy, ax, ay));
    if (!(r <= max_r) || r < 1.0) continue;
    int cell = -1;
    for (int c = 0; c < cells; ++c) {
      const double* e = acc + 4 * c;
      if (std::abs(e[0] - ux) <= tol && std::abs(e[1] - uy) <= tol && std::abs(e[2] - r) <= tol) {
        cell = c;
        break;
      }
    }
    if (cell < 0) {
      double* e = acc + 4 * cells++;
      e[0] = ux, e[1] = uy, e[2] = r, e[3] = 1;
    } else {
      // Running mean keeps the cell centred on its votes.
      double* e = acc + 4 * cell;
      const double v = e[3] + 1;
      e[0] += (ux - e[0]) / v, e[1] += (uy - e[1]) / v, e[2] += (r - e[2]) / v, e[3] = v;
      if (v >= early_votes) break;
    }
  }
  if (cells == 0) return false;
  int b = 0;
  for (int c = 1; c < cells; ++c)
    if (acc[4 * c + 3] > acc[4 * b + 3]) b = c;
  best->cx = acc[4 * b], best->cy = acc[4 * b + 1], best->r = acc[4 * b + 2];
  return true;
}

// The best cell is the running mean of a few noisy triples, easily half a pixel off on a
// ragged (noisy, demosaiced) edge, which then pushes good boundary points out of the band:
// two algebraic least-squares passes on the points within 2 tol of it.
void refineCircle(std::span<const std::int32_t> pts, double tol, Circle* c) {
  const int n = static_cast<int>(pts.size());
  double cx = c->cx, cy = c->cy, r = c->r;
  for (int pass = 0; pass < 2; ++pass) {
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, sxz = 0, syz = 0, sz = 0;
    int m = 0;
    // |distance - r| <= 2 tol, on squares (no square root per point).
    const double lo = std::max(0.0, r - 2 * tol), hi = r + 2 * tol;
    const double lo2 = lo * lo, hi2 = hi * hi;
    for (int i = 0; i < n; ++i) {
      const std::uint32_t p = static_cast<std::uint32_t>(pts[i]);
      const double x = unpackX(p) - cx, y = unpackY(p) - cy;
      const double z = x * x + y * y;
      if (z < lo2 || z > hi2) continue;
      sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y, sxz += x * z, syz += y * z,
          sz += z, ++m;
    }
    if (m < 6) break;
    Eigen::Vector3d sol;
    if (!solveSym3({sxx, sxy, sx, syy, sy, static_cast<double>(m)}, -Eigen::Vector3d(sxz, syz, sz),
                   &sol))
      break;
    const double a = -0.5 * sol[0], b = -0.5 * sol[1], rr = a * a + b * b - sol[2];
    if (!(rr > 1.0)) break;
    cx += a, cy += b, r = std::sqrt(rr);
  }
  c->cx = cx, c->cy = cy, c->r = r;
}

// Fraction of the points within tol of the circle (on squares).
double supportOf(std::span<const std::int32_t> pts, double tol, const Circle& c) {
  const int n = static_cast<int>(pts.size());
  int inliers = 0;
  const double in_lo = std::max(0.0, c.r - tol), in_hi = c.r + tol;
  const double in_lo2 = in_lo * in_lo, in_hi2 = in_hi * in_hi;
  for (int i = 0; i < n; ++i) {
    const std::uint32_t p = static_cast<std::uint32_t>(pts[i]);
    const double dx = unpackX(p) - c.cx, dy = unpackY(p) - c.cy;
    const double d2 = dx * dx + dy * dy;
    inliers += d2 >= in_lo2 && d2 <= in_hi2;
  }
  return static_cast<double>(inliers) / n;
}

// A contour near a circle is not enough: small squares and blobs whose boundary wanders
// within the band pass that. The region must also fill the circle like a disc (boundary
// pixel centres lie half a pixel inside the edge, hence r + 0.5) and fill its box like one
// (pi/4; a square fills all of it).
bool fillsLikeADisc(const RegionInfo& info, double r, const DetectorConfig& config) {
  const int bw = info.x_max - info.x_min + 1, bh = info.y_max - info.y_min + 1;
  const double disc_ratio = info.pixel_count / (std::numbers::pi * (r + 0.5) * (r + 0.5));
  const double bbox_fill = static_cast<double>(info.pixel_count) / (bw * bh);
  return disc_ratio >= config.min_disc_area_ratio && disc_ratio <= config.max_disc_area_ratio &&
         bbox_fill <= config.max_bbox_fill;
}

}  // namespace

int floodFill(const FillBuffers& buf, const ColourSampler& sampler, const ColourTable& table,
              std::uint32_t not_marker, int seed_x, int seed_y, std::uint32_t label,
              int contour_begin, RegionInfo* info) {
  const int w = buf.width, h = buf.height;
  std::int32_t* runs = buf.runs;  // pairs: packXy(x_left, y), x_right
  std::uint32_t* labels = buf.labels;
  const auto claim = [&](int x, std::uint32_t* lrow, int y) PINGPOSE_ALWAYS_INLINE {
    std::uint32_t& l = lrow[x];
    // Any other label of this frame is "not marker colour" or this region: a 4-connected
    // region is complete when its fill ends, so no other region can touch it.
    if (l >= not_marker) return false;
    if (sampler.isMarkerPixel(table, x, y)) {
      l = label;
      return true;
    }
    l = not_marker;
    return false;
  };
  int count = 0, x_min = seed_x, x_max = seed_x, y_min = seed_y, y_max = seed_y;
  int num_runs = 0;
  // Extends the run through (x, y), which is claimed already, and records it.
  const auto addRun = [&](int x, int y) PINGPOSE_ALWAYS_INLINE {
    std::uint32_t* lrow = labels + static_cast<std::size_t>(y) * w;
    int a = x, b = x;
    while (a > 0 && claim(a - 1, lrow, y)) --a;
    while (b < w - 1 && claim(b + 1, lrow, y)) ++b;
    runs[2 * num_runs] = static_cast<std::int32_t>(packXy(a, y));
    runs[2 * num_runs + 1] = b;
    ++num_runs;
    count += b - a + 1;
    x_min = std::min(x_min, a), x_max = std::max(x_max, b);
    y_min = std::min(y_min, y), y_max = std::max(y_max, y);
    return b;
  };
  labels[static_cast<std::size_t>(seed_y) * w + seed_x] = label;
  addRun(seed_x, seed_y);
  for (int k = 0; k < num_runs; ++k) {
    const std::uint32_t p = static_cast<std::uint32_t>(runs[2 * k]);
    const int xl = unpackX(p), y = unpackY(p), xr = runs[2 * k + 1];
    for (int ny = y - 1; ny <= y + 1; ny += 2) {
      if (ny < 0 || ny >= h) continue;
      std::uint32_t* lrow = labels + static_cast<std::size_t>(ny) * w;
      for (int x = xl; x <= xr; ++x)
        if (claim(x, lrow, ny)) x = addRun(x, ny) + 1;
    }
  }
  int contour_end = contour_begin;
  std::int32_t* contour = buf.contour;
  for (int k = 0; k < num_runs; ++k) {
    const std::uint32_t p = static_cast<std::uint32_t>(runs[2 * k]);
    const int xl = unpackX(p), y = unpackY(p), xr = runs[2 * k + 1];
    const std::uint32_t* up = y > 0 ? labels + static_cast<std::size_t>(y - 1) * w : nullptr;
    const std::uint32_t* dn = y < h - 1 ? labels + static_cast<std::size_t>(y + 1) * w : nullptr;
    for (int x = xl; x <= xr; ++x) {
      const bool boundary =
          x == xl || x == xr || up == nullptr || dn == nullptr || up[x] != label || dn[x] != label;
      if (boundary) contour[contour_end++] = static_cast<std::int32_t>(packXy(x, y));
    }
  }
  info->pixel_count = count;
  info->x_min = x_min, info->x_max = x_max, info->y_min = y_min, info->y_max = y_max;
  info->contour_pixels = contour_end - contour_begin;
  return contour_end;
}

bool circleTest(std::span<const std::int32_t> contour, const RegionInfo& info,
                const DetectorConfig& config, std::uint64_t seed, double* rht_acc, Circle* circle,
                double* support) {
  *support = 0;
  if (contour.size() < 6) return false;
  const int extent = std::max(info.x_max - info.x_min, info.y_max - info.y_min) + 1;
  const double tol =
      std::max(config.rht_tolerance_px, config.rht_relative_tolerance * 0.5 * extent);
  Circle c;
  if (!houghBestCircle(contour, extent, tol, config, seed, rht_acc, &c)) return false;
  refineCircle(contour, tol, &c);
  *support = supportOf(contour, tol, c);
  *circle = c;
  if (*support < config.min_circle_support) return false;
  return fillsLikeADisc(info, c.r, config);
}

}  // namespace pingpose::detector_detail
