#include "pingpose/detector/detector.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>

#include "pingpose/common/sym3.hpp"
#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#define PINGPOSE_AVX2_SCAN 1
#endif

namespace pingpose {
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

std::uint32_t packXy(int x, int y) {
  return (static_cast<std::uint32_t>(y) << 16) | static_cast<std::uint32_t>(x);
}
int unpackX(std::uint32_t p) {
  return static_cast<int>(p & 0xFFFFu);
}
int unpackY(std::uint32_t p) {
  return static_cast<int>(p >> 16);
}

bool hueInRange(double h, double lo, double hi) {
  for (double k : {-360.0, 0.0, 360.0})
    if (h + k >= lo && h + k <= hi) return true;
  return false;
}

// HSV classification of one colour (channels 0..255).
bool classify(double b, double g, double r, const ColourThresholds& t) {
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

// x = A^-1 b for a symmetric 3x3 A (common/sym3.hpp); false when A is (nearly) singular.
bool solveSym3(const Sym3& A, const Eigen::Vector3d& b, Eigen::Vector3d* x) {
  double det;
  const Sym3 c = adjugate(A, &det);
  const double scale = std::max({std::abs(A.xx), std::abs(A.xy), std::abs(A.xz), std::abs(A.yy),
                                 std::abs(A.yz), std::abs(A.zz)});
  if (!(std::abs(det) > 1e-13 * scale * scale * scale)) return false;
  const double id = 1.0 / det;
  *x = Eigen::Vector3d(c.xx * b[0] + c.xy * b[1] + c.xz * b[2],
                       c.xy * b[0] + c.yy * b[1] + c.yz * b[2],
                       c.xz * b[0] + c.yz * b[1] + c.zz * b[2]) *
       id;
  return x->allFinite();
}

// Sums of a 3-parameter linear least-squares problem whose rows are (u, v, 1) with right-hand
// side w: the normal matrix [uu uv u; uv vv v; u v n] and the vector (uw, vw, w). The
// circle fit's algebraic start (u, v = x, y; w = x^2 + y^2) and its Gauss-Newton steps
// (u, v = the unit vector from the centre; w = the residual) are both of this form.
struct NormalSums {
  double uu = 0, uv = 0, vv = 0, u = 0, v = 0, uw = 0, vw = 0, w = 0, n = 0;
  void add(double pu, double pv, double pw) {
    uu += pu * pu, uv += pu * pv, vv += pv * pv, u += pu, v += pv;
    uw += pu * pw, vw += pv * pw, w += pw, n += 1;
  }
  // Solves the problem of these sums plus k times other's.
  bool solve(const NormalSums& o, double k, Eigen::Vector3d* x) const {
    return solveSym3(
        {uu + k * o.uu, uv + k * o.uv, u + k * o.u, vv + k * o.vv, v + k * o.v, n + k * o.n},
        Eigen::Vector3d(uw + k * o.uw, vw + k * o.vw, w + k * o.w), x);
  }
};

// Least-squares circle: algebraic (Kasa) start, then Gauss-Newton on geometric distances,
// once more without the points further than 1 px off (when there are any, or when the first
// pass has not converged). Points from n_full on weigh rest_weight in both (two sets of sums,
// so no product per point). Returns false when ill-posed.
bool fitCircle(const double* xs, const double* ys, int n, int n_full, double rest_weight,
               double* cx, double* cy, double* r) {
  if (n < 5) return false;
  double mx = 0, my = 0;
  for (int i = 0; i < n; ++i) mx += xs[i], my += ys[i];
  mx /= n, my /= n;
  // x^2 + y^2 + D x + E y + F = 0: (x, y, 1) . (D, E, F) = -(x^2 + y^2).
  NormalSums kasa_full, kasa_rest;
  for (int i = 0; i < n; ++i) {
    const double x = xs[i] - mx, y = ys[i] - my;
    (i < n_full ? kasa_full : kasa_rest).add(x, y, x * x + y * y);
  }
  Eigen::Vector3d sol;  // -(D, E, F)
  if (!kasa_full.solve(kasa_rest, rest_weight, &sol)) return false;
  double a = 0.5 * sol[0], b = 0.5 * sol[1];
  double rr = a * a + b * b + sol[2];
  if (!(rr > 0)) return false;
  double rad = std::sqrt(rr);
  bool beyond_gate = true;  // some point of the last iteration was more than 1 px off
  bool converged = false;   // the last pass ended on a small enough step (below)
  for (int pass = 0; pass < 2 && (beyond_gate || !converged); ++pass) {
    const double gate = pass == 0 ? std::numeric_limits<double>::infinity() : 1.0;
    converged = false;
    for (int it = 0; it < 4; ++it) {
      double max_res = 0;
      // J = -(ux, uy, 1) with u the unit vector from the centre.
      NormalSums full, rest;
      for (int i = 0; i < n; ++i) {
        const double dx = xs[i] - mx - a, dy = ys[i] - my - b;
        const double d = std::sqrt(dx * dx + dy * dy);
        if (d < 1e-9) continue;
        const double res = d - rad;
        max_res = std::max(max_res, std::abs(res));
        if (std::abs(res) > gate) continue;
        const double inv = 1.0 / d;
        (i < n_full ? full : rest).add(dx * inv, dy * inv, res);
      }
      beyond_gate = max_res > 1.0;
      if (full.n + rest.n < 5) return false;
      Eigen::Vector3d step;
      if (!full.solve(rest, rest_weight, &step)) return false;
      a += step[0], b += step[1], rad += step[2];
      // The next step is smaller by about the residual-to-radius ratio (Gauss-Newton's rate
      // on a fit this good: 0.005 near, 0.03 on a far ball's ragged edge), so after one below
      // 0.1 px it would move the centre by 0.003 px or less, far below the centre's noise
      // (about 0.05 px), and it is not taken when no point can have left the 1 px gate (the
      // Kasa start is usually that close: one iteration instead of two, 1.7 us a VGA frame;
      // the accuracy sweep's figures unchanged). Otherwise iterations stop below 0.01 px.
      const double step2 = step.squaredNorm();
      if ((step2 < 0.01 && max_res + 2 * std::sqrt(step2) < 1.0) || step2 < 1e-4) {
        converged = true;
        break;
      }
    }
  }
  if (!(rad > 0.5) || !std::isfinite(a) || !std::isfinite(b)) return false;
  *cx = a + mx, *cy = b + my, *r = rad;
  return true;
}

// An edge's position along a scan line, in pixels outwards from the line's first region
// pixel, from the coverages cov[0..3] (1 inside, 0 outside) of the samples t = -1 .. 2: the
// sum of a window's coverages is the edge's distance from the window's inner end, exact for
// a straight edge. Along the line a box-filtered edge covers a sample partly only within
// (1 + tan theta) / 2 of it (theta between the edge normal and the line: 0.5 px across, 1 px
// at 45 degrees), so the samples further than 0.8 px from the first estimate are counted as
// fully in or out: their noise, and the bias of its clipping at 0 and 1, leave the sum,
// which then rests on the one or two samples the edge crosses. On lines past 31 degrees
// this also cuts a little real coverage, up to about 0.05 px per point and zero on average
// over the edge's phase; a margin of max(0.8, (1 + tan theta) / 2) did worse in z (0.92 /
// 0.96 cm). (pingpose-accuracy, seeds 7 / 12345, without the snapping: raw z 1.09 / 1.09 cm
// instead of 0.90 / 0.95, BGR 0.62 / 0.64 instead of 0.58 / 0.58; fixed margins of 0.6 and
// 1.0 px did worse. A wider, motion-blurred edge loses tails on both sides, which pull
// opposite ways: mean centre errors under 4 and 8 times the simulator's blur 0.36 -> 0.35
// and 0.42 -> 0.44 px.)
double edgeFromCoverages(const double* cov) {
  constexpr double kSnapPx = 0.8;
  const double e0 = cov[0] + cov[1] + cov[2] + cov[3] - 1.5;
  double sum = 0;
  for (int t = -1; t <= 2; ++t)
    sum += t < e0 - kSnapPx ? 1.0 : (t > e0 + kSnapPx ? 0.0 : cov[t + 1]);
  return sum - 1.5;
}

}  // namespace

std::optional<std::string> ColourThresholds::validate() const {
  if (!std::isfinite(hue_min_deg) || !std::isfinite(hue_max_deg) || hue_min_deg < -180.0 ||
      hue_max_deg > 360.0)
    return std::string("detector.colour.hue_min_deg/hue_max_deg must lie in -180..360");
  if (!(hue_max_deg > hue_min_deg) || hue_max_deg - hue_min_deg > 360.0)
    return std::string("detector.colour.hue_max_deg must exceed hue_min_deg by at most 360");
  if (!(min_saturation >= 0.0 && min_saturation <= 1.0))
    return std::string("detector.colour.min_saturation must lie in 0..1");
  if (!(min_value >= 0.0 && min_value <= 1.0))
    return std::string("detector.colour.min_value must lie in 0..1");
  return std::nullopt;
}

std::optional<std::string> DetectorConfig::validate() const {
  if (grid_step_px < 1 || grid_step_px > 64)
    return std::string("detector.grid_step must be in 1..64");
  if (auto e = colour.validate()) return e;
  if (min_region_pixels < 1) return std::string("detector.min_region_pixels must be >= 1");
  if (max_region_pixels < min_region_pixels)
    return std::string("detector.max_region_pixels must be >= detector.min_region_pixels");
  if (min_bbox_px < 1) return std::string("detector.min_bbox_px must be >= 1");
  if (!(max_aspect_ratio >= 1.0)) return std::string("detector.max_aspect_ratio must be >= 1");
  if (rht_iterations < 1 || rht_iterations > 10000)
    return std::string("detector.rht_iterations must be in 1..10000");
  if (!(rht_tolerance_px > 0.0 && rht_tolerance_px < 100.0))
    return std::string("detector.rht_tolerance_px must be in (0, 100)");
  if (!(rht_relative_tolerance >= 0.0 && rht_relative_tolerance < 1.0))
    return std::string("detector.rht_relative_tolerance must be in [0, 1)");
  if (!(min_circle_support >= 0.0 && min_circle_support <= 1.0))
    return std::string("detector.min_circle_support must lie in 0..1");
  if (!(min_disc_area_ratio >= 0.0 && min_disc_area_ratio <= 1.0))
    return std::string("detector.min_disc_area_ratio must lie in 0..1");
  if (!(max_disc_area_ratio >= 1.0 && max_disc_area_ratio <= 100.0))
    return std::string("detector.max_disc_area_ratio must lie in 1..100");
  if (!(max_bbox_fill > 0.0 && max_bbox_fill <= 1.0))
    return std::string("detector.max_bbox_fill must lie in (0, 1]");
  if (max_regions < 4 || max_regions > 100000)
    return std::string("detector.max_regions must be in 4..100000");
  return std::nullopt;
}

MarkerDetector::MarkerDetector(const DetectorConfig& config, const CameraModel& camera)
    : config_(config), camera_(camera) {
  // Clamp an invalid config to something that cannot break the loops below.
  config_.grid_step_px = std::clamp(config_.grid_step_px, 1, 64);
  config_.rht_iterations = std::clamp(config_.rht_iterations, 1, 10000);
  config_.max_regions = std::clamp(config_.max_regions, 4, 100000);
  if (!(config_.rht_tolerance_px > 0.0)) config_.rht_tolerance_px = 1.0;
  config_.min_bbox_px = std::max(1, config_.min_bbox_px);
  regions_.resize(static_cast<std::size_t>(config_.max_regions));
  candidates_.resize(static_cast<std::size_t>(config_.max_regions));
  contour_begin_.resize(static_cast<std::size_t>(config_.max_regions) + 1);
  rht_acc_.resize(4 * static_cast<std::size_t>(config_.rht_iterations));
  setColourThresholds(config_.colour);
}

void MarkerDetector::setColourThresholds(const ColourThresholds& t) {
  config_.colour = t;
  const bool valid = !t.validate().has_value();
  r_pretest_min_ = 256;
  lut_bits_.fill(0);
  rg_any_.fill(0);
  // The other two projections of the table, for the vector scan's bounds.
  std::array<std::uint8_t, 32 * 32> rb_any{}, gb_any{};
  for (int bi = 0; bi < 32; ++bi)
    for (int gi = 0; gi < 32; ++gi)
      for (int ri = 0; ri < 32; ++ri) {
        // Each cell stands for the 8x8x8 colours around its centre.
        if (!valid || !classify(bi * 8 + 3.5, gi * 8 + 3.5, ri * 8 + 3.5, t)) continue;
        const int i =
            lutIndex(static_cast<std::uint8_t>(bi << 3), static_cast<std::uint8_t>(gi << 3),
                     static_cast<std::uint8_t>(ri << 3));
        lut_bits_[static_cast<std::size_t>(i) >> 6] |= std::uint64_t{1} << (i & 63);
        r_pretest_min_ = std::min(r_pretest_min_, ri * 8);
        rg_any_[static_cast<std::size_t>((ri << 5) | gi)] = 1;
        rb_any[static_cast<std::size_t>((ri << 5) | bi)] = 1;
        gb_any[static_cast<std::size_t>((gi << 5) | bi)] = 1;
      }
  // The tightest line G (or B) <= (a R >> 8) + offset above every accepted cell's worst
  // corner (lowest R, highest G or B of the cell), judged at a bright orange's R of 160.
  const auto envelope = [](const std::array<std::uint8_t, 32 * 32>& r_any, int* slope,
                           int* offset) {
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
  };
  envelope(rg_any_, &g_slope_, &g_offset_);
  envelope(rb_any, &b_slope_, &b_offset_);
  // B <= G + bg_offset_ (orange has G >= B; rejects pinks and purples).
  bg_offset_ = 255;
  int bg = std::numeric_limits<int>::min();
  for (int gi = 0; gi < 32; ++gi)
    for (int bi = 0; bi < 32; ++bi)
      if (gb_any[static_cast<std::size_t>((gi << 5) | bi)]) bg = std::max(bg, 8 * bi + 7 - 8 * gi);
  if (bg != std::numeric_limits<int>::min()) bg_offset_ = bg;
}

void MarkerDetector::prepare(int width, int height) {
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (width != width_ || height != height_ || labels_.size() != n) {
    width_ = width;
    height_ = height;
    labels_.assign(n, 0);
    stack_.resize(2 * n);  // runs: at most one per pixel
    contour_.resize(n);
    row_masks_.resize(static_cast<std::size_t>(width) / 64 + 1);
    // Edge points: at most two per row and two per column of one region.
    edge_x_.resize(4 * static_cast<std::size_t>(width + height));
    edge_y_.resize(edge_x_.size());
    frame_base_ = 0;
  }
  // Labels >= frame_base_ belong to this frame: frame_base_ itself marks "tested, not
  // marker colour", frame_base_ + 1 + k marks region k. Older labels read as unvisited,
  // so the image never needs clearing, except when the counter wraps.
  const std::uint32_t per_frame = static_cast<std::uint32_t>(config_.max_regions) + 2;
  if (frame_base_ == 0 || frame_base_ > std::numeric_limits<std::uint32_t>::max() - 2 * per_frame) {
    std::fill(labels_.begin(), labels_.end(), 0u);
    frame_base_ = 1;
  } else {
    frame_base_ += per_frame;
  }
}

#if defined(PINGPOSE_AVX2_SCAN)
namespace {
struct ScanBounds {
  short r_min, g_slope, g_offset, b_slope, b_offset, bg_offset;
};

// The scan's pre-test for sixteen red sites at once: p, pu, pd point one pixel
// left of the first site in its row and the rows above and below; reads 64 bytes of each.
// Two mask bits per site, set when the site may be marker colour. Site k is byte 1 of
// 32-bit word k; its left and right neighbours are bytes 0 and 2, whose sum one
// multiply-add of the masked word gives. The packs work per 128-bit half, so the sixteen
// 16-bit lanes come in the order 0-3, 8-11, 4-7, 12-15; the end undoes that once.
__attribute__((target("avx2"))) inline std::uint32_t passMask16(const std::uint8_t* p,
                                                                const std::uint8_t* pu,
                                                                const std::uint8_t* pd,
                                                                const ScanBounds& k) {
  const __m256i byte0 = _mm256_set1_epi32(0xFF), bytes02 = _mm256_set1_epi32(0x00FF00FF);
  const __m256i ones = _mm256_set1_epi16(1);
  __m256i r32[2], g32[2], b32[2];
  for (int half = 0; half < 2; ++half) {
    const __m256i c = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + 32 * half));
    const __m256i u = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(pu + 32 * half));
    const __m256i d = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(pd + 32 * half));
    r32[half] = _mm256_and_si256(_mm256_srli_epi32(c, 8), byte0);
    g32[half] =
        _mm256_add_epi32(_mm256_madd_epi16(_mm256_and_si256(c, bytes02), ones),
                         _mm256_add_epi32(_mm256_and_si256(_mm256_srli_epi32(u, 8), byte0),
                                          _mm256_and_si256(_mm256_srli_epi32(d, 8), byte0)));
    b32[half] = _mm256_madd_epi16(
        _mm256_add_epi16(_mm256_and_si256(u, bytes02), _mm256_and_si256(d, bytes02)), ones);
  }
  const __m256i two = _mm256_set1_epi16(2);
  const __m256i r = _mm256_packs_epi32(r32[0], r32[1]);
  const __m256i g = _mm256_srli_epi16(_mm256_add_epi16(_mm256_packs_epi32(g32[0], g32[1]), two), 2);
  const __m256i b = _mm256_srli_epi16(_mm256_add_epi16(_mm256_packs_epi32(b32[0], b32[1]), two), 2);
  const __m256i g_max =
      _mm256_add_epi16(_mm256_srli_epi16(_mm256_mullo_epi16(r, _mm256_set1_epi16(k.g_slope)), 8),
                       _mm256_set1_epi16(k.g_offset));
  const __m256i b_max =
      _mm256_add_epi16(_mm256_srli_epi16(_mm256_mullo_epi16(r, _mm256_set1_epi16(k.b_slope)), 8),
                       _mm256_set1_epi16(k.b_offset));
  const __m256i fail = _mm256_or_si256(
      _mm256_or_si256(_mm256_cmpgt_epi16(_mm256_set1_epi16(k.r_min), r),
                      _mm256_cmpgt_epi16(b, _mm256_add_epi16(g, _mm256_set1_epi16(k.bg_offset)))),
      _mm256_or_si256(_mm256_cmpgt_epi16(g, g_max), _mm256_cmpgt_epi16(b, b_max)));
  const __m256i ordered = _mm256_permute4x64_epi64(fail, 0xD8);
  return ~static_cast<std::uint32_t>(_mm256_movemask_epi8(ordered));
}

// blocks runs of sixteen sites, 64 px apart from p on; masks[b] for block b.
__attribute__((target("avx2"))) void passMasksRow(const std::uint8_t* p, const std::uint8_t* pu,
                                                  const std::uint8_t* pd, int blocks,
                                                  const ScanBounds& k, std::uint32_t* masks) {
  for (int b = 0; b < blocks; ++b) masks[b] = passMask16(p + 64 * b, pu + 64 * b, pd + 64 * b, k);
}

bool cpuHasAvx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}
}  // namespace
#endif

inline void MarkerDetector::colourAt(int x, int y, int* b, int* g, int* r) const {
  if (image_.format == PixelFormat::kBgr) {
    const std::uint8_t* p = image_.row(y) + 3 * x;
    *b = p[0], *g = p[1], *r = p[2];
    return;
  }
  // Centred 3x3 bilinear estimate, so the colour belongs to the pixel centre (a 2x2
  // window would shift everything by half a pixel). Borders mirror by one pixel, which
  // keeps the Bayer parity.
  const int xm = x > 0 ? x - 1 : x + 1, xp = x < width_ - 1 ? x + 1 : x - 1;
  const int ym = y > 0 ? y - 1 : y + 1, yp = y < height_ - 1 ? y + 1 : y - 1;
  const std::uint8_t* r0 = image_.row(ym);
  const std::uint8_t* r1 = image_.row(y);
  const std::uint8_t* r2 = image_.row(yp);
  // All five estimates, then selects (conditional moves): the Bayer site alternates from
  // pixel to pixel in the flood fill, so a branch on it would be mispredicted half the time,
  // and a table pick from the estimates goes through memory.
  const int hs = r1[xm] + r1[xp], vs = r0[x] + r2[x];
  const int own = r1[x], h2 = (hs + 1) >> 1, v2 = (vs + 1) >> 1, cross = (hs + vs + 2) >> 2;
  const int diag = (r0[xm] + r0[xp] + r2[xm] + r2[xp] + 2) >> 2;
  const SiteKind kind = site_kind_[((y & 1) << 1) | (x & 1)];
  const bool green = kind == SiteKind::kGreenRedBeside || kind == SiteKind::kGreenRedAbove;
  const bool red_beside = kind == SiteKind::kGreenRedBeside;
  const bool red = kind == SiteKind::kRed;
  *g = green ? own : cross;
  *r = green ? (red_beside ? h2 : v2) : (red ? own : diag);
  *b = green ? (red_beside ? v2 : h2) : (red ? diag : own);
}

inline bool MarkerDetector::isMarkerPixel(int x, int y) const {
  int b, g, r;
  colourAt(x, y, &b, &g, &r);
  return lutBit(lutIndex(static_cast<std::uint8_t>(b), static_cast<std::uint8_t>(g),
                         static_cast<std::uint8_t>(r)));
}

// Orange-ness that mixes linearly with the background at anti-aliased edges.
inline double MarkerDetector::scoreAt(int x, int y) const {
  int b, g, r;
  colourAt(x, y, &b, &g, &r);
  return r - 0.5 * (g + b);
}

// Scan-line fill: a region is a set of maximal runs of marker pixels, 4-connected from
// row to row. The runs array is the work list and the record at once, so the pass for the
// boundary pixels afterwards costs the region's size, not its bounding box's. Every pixel
// is colour-tested at most once (a tested non-marker pixel is labelled not_marker).
void MarkerDetector::floodFill(int seed_x, int seed_y, std::uint32_t label, RegionInfo* info) {
  const int w = width_, h = height_;
  std::int32_t* runs = stack_.data();  // pairs: packXy(x_left, y), x_right
  std::uint32_t* labels = labels_.data();
  const std::uint32_t not_marker = frame_base_;
  const auto claim = [&](int x, std::uint32_t* lrow, int y) {
    std::uint32_t& l = lrow[x];
    // Any other label of this frame is "not marker colour" or this region: a 4-connected
    // region is complete when its fill ends, so no other region can touch it.
    if (l >= not_marker) return false;
    if (isMarkerPixel(x, y)) {
      l = label;
      return true;
    }
    l = not_marker;
    return false;
  };
  int count = 0, x_min = seed_x, x_max = seed_x, y_min = seed_y, y_max = seed_y;
  int num_runs = 0;
  // Extends the run through (x, y), which is claimed already, and records it.
  const auto addRun = [&](int x, int y) {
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
  // Boundary pixels: run ends, image borders, and pixels whose upper or lower neighbour is
  // outside the region.
  int contour_end = contour_begin_[static_cast<std::size_t>(num_regions_)];
  std::int32_t* contour = contour_.data();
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
  info->contour_pixels = contour_end - contour_begin_[static_cast<std::size_t>(num_regions_)];
  contour_begin_[static_cast<std::size_t>(num_regions_) + 1] = contour_end;
}

bool MarkerDetector::circleTest(int begin, int end, const RegionInfo& info, double* cx_out,
                                double* cy_out, double* r_out, double* support_out) {
  const int n = end - begin;
  *support_out = 0;
  if (n < 6) return false;
  const std::int32_t* pts = contour_.data() + begin;
  const int extent = std::max(info.x_max - info.x_min, info.y_max - info.y_min) + 1;
  const double tol =
      std::max(config_.rht_tolerance_px, config_.rht_relative_tolerance * 0.5 * extent);
  // Triples of nearby points give wild circles; demand a spread of a quarter of the size.
  const double min_sep2 = std::pow(0.25 * extent, 2);
  const double max_r = 0.75 * extent + 2.0;
  SplitMix64 rng{config_.seed ^
                 (0x9E3779B97F4A7C15ull * (static_cast<std::uint64_t>(num_regions_) + 1))};
  double* acc = rht_acc_.data();
  int cells = 0;
  // A cell holding four votes (a twelfth of the default draws) is the circle: on a ball
  // nearly every valid triple votes for it, and further draws only refine its mean, which
  // the least squares below do anyway; the support is measured on all contour points either
  // way. Stops after about 10 of the 48 draws on a ball (-1.5 us a VGA frame against all
  // 48, the accuracy sweep unchanged; 8 votes: -1 us); a ragged blob whose votes scatter
  // still takes all of them.
  const int early_votes = std::max(4, config_.rht_iterations / 12);
  for (int it = 0; it < config_.rht_iterations; ++it) {
    const std::uint32_t pa = static_cast<std::uint32_t>(pts[rng.below(n)]);
    const std::uint32_t pb = static_cast<std::uint32_t>(pts[rng.below(n)]);
    const std::uint32_t pc = static_cast<std::uint32_t>(pts[rng.below(n)]);
    const double ax = unpackX(pa), ay = unpackY(pa), bx = unpackX(pb), by = unpackY(pb);
    const double qx = unpackX(pc), qy = unpackY(pc);
    const auto d2 = [](double x0, double y0, double x1, double y1) {
      return (x0 - x1) * (x0 - x1) + (y0 - y1) * (y0 - y1);
    };
    if (d2(ax, ay, bx, by) < min_sep2 || d2(ax, ay, qx, qy) < min_sep2 ||
        d2(bx, by, qx, qy) < min_sep2)
      continue;
    const double den = 2.0 * (ax * (by - qy) + bx * (qy - ay) + qx * (ay - by));
    if (std::abs(den) < 1e-9) continue;
    const double a2 = ax * ax + ay * ay, b2 = bx * bx + by * by, q2 = qx * qx + qy * qy;
    const double ux = (a2 * (by - qy) + b2 * (qy - ay) + q2 * (ay - by)) / den;
    const double uy = (a2 * (qx - bx) + b2 * (ax - qx) + q2 * (bx - ax)) / den;
    const double r = std::sqrt(d2(ux, uy, ax, ay));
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
  int best = 0;
  for (int c = 1; c < cells; ++c)
    if (acc[4 * c + 3] > acc[4 * best + 3]) best = c;
  // The best cell is the running mean of a few noisy triples, easily half a pixel off on a
  // ragged (noisy, demosaiced) edge, which then pushes good contour points out of the band.
  // Refine it by least squares on the points near it before measuring the support.
  double cx = acc[4 * best], cy = acc[4 * best + 1], r = acc[4 * best + 2];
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
  int inliers = 0;
  const double in_lo = std::max(0.0, r - tol), in_hi = r + tol;
  const double in_lo2 = in_lo * in_lo, in_hi2 = in_hi * in_hi;
  for (int i = 0; i < n; ++i) {
    const std::uint32_t p = static_cast<std::uint32_t>(pts[i]);
    const double dx = unpackX(p) - cx, dy = unpackY(p) - cy;
    const double d2 = dx * dx + dy * dy;
    inliers += d2 >= in_lo2 && d2 <= in_hi2;
  }
  *support_out = static_cast<double>(inliers) / n;
  *cx_out = cx, *cy_out = cy, *r_out = r;
  if (*support_out < config_.min_circle_support) return false;
  // A contour near a circle is not enough: small squares and blobs whose boundary wanders
  // within the band pass that. The region must also fill the circle like a disc (boundary
  // pixel centres lie half a pixel inside the edge, hence r + 0.5) and fill its box like
  // one (pi/4; a square fills all of it).
  const int bw = info.x_max - info.x_min + 1, bh = info.y_max - info.y_min + 1;
  const double disc_ratio = info.pixel_count / (std::numbers::pi * (r + 0.5) * (r + 0.5));
  const double bbox_fill = static_cast<double>(info.pixel_count) / (bw * bh);
  return disc_ratio >= config_.min_disc_area_ratio && disc_ratio <= config_.max_disc_area_ratio &&
         bbox_fill <= config_.max_bbox_fill;
}

void MarkerDetector::subpixelCentre(const Candidate& cand, const RegionInfo& info,
                                    MarkerBlob* blob) {
  const std::uint32_t lbl = static_cast<std::uint32_t>(cand.label);
  const std::uint32_t* labels = labels_.data();
  const int w = width_;
  const double cx0 = cand.cx, cy0 = cand.cy, r0 = cand.r;
  // Lines whose edge normal is within 57 degrees of the scan direction (edge at least 0.55 r
  // from the centre along the scan): past 45 degrees a boundary pixel is measured along both
  // axes, and the extra points lower the centre's noise more than their worse geometry adds
  // (with 0.7 r, the previous bound: raw z 0.98 / 0.95 cm instead of 0.90 / 0.95, BGR 0.65 /
  // 0.65 instead of 0.58 / 0.58).
  const double min_off = 0.55 * r0;
  // An edge lies within -1.5 .. 2.5 px outwards of the line's first region pixel (a 4-pixel
  // coverage window), and beyond 2 px almost never (15 of 67 000 edge points of far balls
  // in the accuracy sweep), so a line whose first pixel is nearer the centre than
  // min_off - 2 is not measured at all (-0.5 us a VGA frame against min_off - 2.5; the
  // sweep's figures unchanged).
  constexpr double kMaxEdgeShift = 2.0;
  constexpr double kMinContrast = 12.0;
  double* ex = edge_x_.data();
  double* ey = edge_y_.data();
  int n = 0;
  const auto clamp01 = [](double a) { return a < 0 ? 0.0 : (a > 1 ? 1.0 : a); };
  // Edge position from the coverages of a 4-pixel window that contains the whole
  // anti-aliased (and demosaic-blurred) transition (edgeFromCoverages).
  const auto edge = [&](auto score, int first_in, int last_in, int dir, int limit_lo, int limit_hi,
                        double* pos) {
    // dir = -1: the outside is at lower coordinates.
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
  };
  // Raw Bayer: each sample is normalised by the local levels of its own channel, so the
  // coverage is measured at every pixel (a demosaiced colour sees the red edge only at
  // 2-px spacing). raw(t, s) is the sample t pixels outwards from the first region pixel
  // and s (-1, 0, 1) across the scan line; green_par the parity of t on the green sites.
  // A shaded ball darkens towards its limb, steeply on the side away from the light, so
  // even the nearest fully covered sample is brighter than the ball at the edge, and a
  // level taken there puts the edge too far in (a 0.08 px mean centre bias away from the
  // shaded side over the operating range, half the raw centre error). The inside level of each
  // channel is therefore a line through its two nearest samples (t = -1, -3 and -2, -4;
  // flat when the run is too short), held at its value at t = -0.5 for the samples beyond.
  // (Held at the edge, t = 0.5, it carried the shading's kink at the terminator and the
  // slope's noise too far: against the renderer's silhouette, noise-free, edge points on
  // the shaded side scattered by 0.18 px rms, on the lit side 0.09. Held at -0.5: centre
  // error 0.062 -> 0.060 px, raw z 1.31 -> 1.25 cm (seed 7), 1.25 -> 1.21 (seed 12345);
  // chosen among 0.5, 0, -0.5 and a damped slope on both seeds.) The outside levels are
  // flat (the board), so they average two samples of each channel (t = 3, 5 and 4, 6; one
  // near the image border, where the edge is still measured) against noise.
  const auto edgeRaw = [&](auto raw, int green_par, int first_in, int last_in, int dir,
                           int limit_lo, int limit_hi, double* pos) {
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
    // green on a bright board), their mean weighted by level (shot noise: a relative slope's
    // variance goes as 1 / level) is Sum slope / Sum level, and green's slope, at a third of
    // red's level about twice as noisy relatively, takes it.
    // (Without this: raw z 0.93 / 0.97 cm, centre 0.052 px instead of 0.048 / 0.049.) The
    // slopes are kept multiplied by that sum of levels, `scale`, whose division the
    // coverage's own absorbs.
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
  };
  const bool bayer = isBayer(image_.format);
  // Half the raw lines (rows and columns) hold no red sites: their edges rest on green
  // alone, a third of red's contrast on an orange ball, and scatter twice as much (noise per
  // edge point on far balls: 0.123 px against 0.063 on lines with red; inverse variances
  // 0.26 : 1). They weigh 0.4 in the circle fit (0.3 and 0.5 gave the same pose errors;
  // weight 1: raw z 1.00 / 1.08 cm instead of 0.90 / 0.95; weight 0: 1.01 / 0.98). Their
  // points are collected from the end of the arrays and moved behind the others.
  constexpr double kNoRedLineWeight = 0.4;
  const auto noRed = [&](int site_a, int site_b) {
    return bayer && bayer_channel_[site_a] != 2 && bayer_channel_[site_b] != 2;
  };
  const int capacity = static_cast<int>(edge_x_.size());
  int n_rest = 0;
  const auto addPoint = [&](bool rest, double x, double y) {
    const int i = rest ? capacity - 1 - n_rest++ : n++;
    ex[i] = x, ey[i] = y;
  };
  for (int y = info.y_min; y <= info.y_max; ++y) {
    const std::uint32_t* row = labels + static_cast<std::size_t>(y) * w;
    int xl = info.x_min;
    while (xl <= info.x_max && row[xl] != lbl) ++xl;
    if (xl > info.x_max) continue;
    int xr = info.x_max;
    while (row[xr] != lbl) --xr;
    if (xr - xl < 1) continue;
    // The lines across mirror at the image border (the mirrored line has the same sites).
    const std::uint8_t* rows[3] = {image_.row(y > 0 ? y - 1 : y + 1), image_.row(y),
                                   image_.row(y < height_ - 1 ? y + 1 : y - 1)};
    const auto score = [&](int x) { return scoreAt(x, y); };
    const bool rest = noRed((y & 1) << 1, ((y & 1) << 1) | 1);
    double e;
    for (int side = 0; side < 2; ++side) {
      const int first = side == 0 ? xl : xr, last = side == 0 ? xr : xl, dir = side == 0 ? -1 : 1;
      if (std::abs(first - cx0) + kMaxEdgeShift < min_off) continue;  // could only be dropped
      const auto raw = [&](int t, int s) {
        return static_cast<double>(rows[s + 1][first + t * dir]);
      };
      const int green_par = bayer_channel_[((y & 1) << 1) | (first & 1)] == 1 ? 0 : 1;
      const bool got = bayer ? edgeRaw(raw, green_par, first, last, dir, 0, w - 1, &e)
                             : edge(score, first, last, dir, 0, w - 1, &e);
      if (got && std::abs(e - cx0) >= min_off) addPoint(rest, e, y);
    }
  }
  for (int x = info.x_min; x <= info.x_max; ++x) {
    int yt = info.y_min;
    while (yt <= info.y_max && labels[static_cast<std::size_t>(yt) * w + x] != lbl) ++yt;
    if (yt > info.y_max) continue;
    int yb = info.y_max;
    while (labels[static_cast<std::size_t>(yb) * w + x] != lbl) --yb;
    if (yb - yt < 1) continue;
    const int cols[3] = {x > 0 ? x - 1 : x + 1, x, x < w - 1 ? x + 1 : x - 1};
    const auto score = [&](int y) { return scoreAt(x, y); };
    const bool rest = noRed(x & 1, 2 | (x & 1));
    double e;
    for (int side = 0; side < 2; ++side) {
      const int first = side == 0 ? yt : yb, last = side == 0 ? yb : yt, dir = side == 0 ? -1 : 1;
      if (std::abs(first - cy0) + kMaxEdgeShift < min_off) continue;
      const auto raw = [&](int t, int s) {
        return static_cast<double>(image_.row(first + t * dir)[cols[s + 1]]);
      };
      const int green_par = bayer_channel_[((first & 1) << 1) | (x & 1)] == 1 ? 0 : 1;
      const bool got = bayer ? edgeRaw(raw, green_par, first, last, dir, 0, height_ - 1, &e)
                             : edge(score, first, last, dir, 0, height_ - 1, &e);
      if (got && std::abs(e - cy0) >= min_off) addPoint(rest, x, e);
    }
  }
  const int n_full = n;
  std::copy(ex + capacity - n_rest, ex + capacity, ex + n);
  std::copy(ey + capacity - n_rest, ey + capacity, ey + n);
  n += n_rest;
  double cx, cy, r;
  if (fitCircle(ex, ey, n, n_full, kNoRedLineWeight, &cx, &cy, &r) && std::abs(cx - cx0) < r0 + 2 &&
      std::abs(cy - cy0) < r0 + 2) {
    blob->fitted_centre_px = Eigen::Vector2d(cx, cy);
    blob->radius_px = r;
    blob->subpixel_centre_px =
        sphereCorrected(blob->fitted_centre_px, radialSemiAxis(ex, ey, n, cx, cy, r));
    blob->subpixel_ok = true;
  } else {
    blob->fitted_centre_px = blob->bbox_centre_px;
    blob->subpixel_centre_px = blob->bbox_centre_px;
    blob->radius_px = r0;
    blob->subpixel_ok = false;
  }
}

// The silhouette is an ellipse elongated along the radial direction; the circle fit's
// radius lies between its semi-axes. With the centre fixed at the circle fit's (the
// ellipse is symmetric about it), x_u^2 / a^2 + x_v^2 / b^2 = 1 is linear in 1/a^2, 1/b^2.
double MarkerDetector::radialSemiAxis(const double* xs, const double* ys, int n, double cx,
                                      double cy, double r) const {
  const Eigen::Vector2d nc = camera_.undistortPixel(Eigen::Vector2d(cx, cy));
  if (!(nc.norm() > 1e-9) || n < 8) return r;
  const Eigen::Vector2d u =
      Eigen::Vector2d(camera_.fx_px * nc.x(), camera_.fy_px * nc.y()).normalized();
  double s_uu = 0, s_uv = 0, s_vv = 0, s_u = 0, s_v = 0;
  for (int i = 0; i < n; ++i) {
    const double dx = xs[i] - cx, dy = ys[i] - cy;
    const double pu = dx * u.x() + dy * u.y(), pv = -dx * u.y() + dy * u.x();
    const double qu = pu * pu, qv = pv * pv;
    s_uu += qu * qu, s_uv += qu * qv, s_vv += qv * qv, s_u += qu, s_v += qv;
  }
  const double det = s_uu * s_vv - s_uv * s_uv;
  if (!(std::abs(det) > 1e-12 * s_uu * s_vv)) return r;
  const double A = (s_u * s_vv - s_v * s_uv) / det;
  if (!(A > 0)) return r;
  const double a = 1.0 / std::sqrt(A);
  return (a >= 0.8 * r && a <= 1.5 * r) ? a : r;
}

// A sphere's silhouette is the image of a circular cone around the ray to its centre. In
// the plane of the optical axis and that ray, the cone's two extreme rays lie at
// theta - alpha and theta + alpha from the axis, so the centre ray is at the mean of the
// two extreme angles, whatever the ball's size. The image centre of the ellipse is not.
Eigen::Vector2d MarkerDetector::sphereCorrected(const Eigen::Vector2d& c_px, double r_px) const {
  const Eigen::Vector2d nc = camera_.undistortPixel(c_px);
  const double len = nc.norm();
  if (!(len > 1e-9) || !(r_px > 0)) return c_px;
  const Eigen::Vector2d dir = nc / len;
  const Eigen::Vector2d u_px =
      Eigen::Vector2d(camera_.fx_px * dir.x(), camera_.fy_px * dir.y()).normalized();
  const double rho1 = camera_.undistortPixel(c_px - r_px * u_px).dot(dir);
  const double rho2 = camera_.undistortPixel(c_px + r_px * u_px).dot(dir);
  const double phi = 0.5 * (std::atan(rho1) + std::atan(rho2));
  const Eigen::Vector2d corrected = camera_.distortNormalized(std::tan(phi) * dir);
  // (Extremes at c +- r_px u: r_px is the radial semi-axis, see radialSemiAxis.)
  return corrected.allFinite() ? corrected : c_px;
}

void MarkerDetector::detect(const ImageView& image, DetectionResult* out) {
  if (out == nullptr) return;
  *out = DetectionResult{};
  num_regions_ = 0;
  if (image.data == nullptr) {
    out->reason = "image has no data";
    return;
  }
  if (image.width < 4 || image.height < 4) {
    out->reason = "image smaller than 4 x 4 pixels";
    return;
  }
  if (image.width > 0xFFFF || image.height > 0xFFFF) {
    out->reason = "image larger than 65535 pixels";
    return;
  }
  if (image.stride_bytes < image.width * image.channels()) {
    out->reason = "image stride shorter than a row";
    return;
  }
  if (image.width != camera_.width_px || image.height != camera_.height_px) {
    out->reason = "image size differs from the camera model";
    return;
  }
  const int fmt = static_cast<int>(image.format);
  if (fmt < 0 || fmt > static_cast<int>(PixelFormat::kBgr)) {
    out->reason = "unknown pixel format";
    return;
  }
  image_ = image;
  prepare(image.width, image.height);
  const int w = width_, h = height_;
  const int step = config_.grid_step_px;
  const bool bayer = isBayer(image.format);
  int ox = 0, oy = 0;
  bool pretest = !bayer;
  if (bayer) {
    for (int c = 0; c < 4; ++c) bayer_channel_[c] = bayerChannel(image.format, c & 1, c >> 1);
    for (int c = 0; c < 4; ++c) {
      const int own = bayer_channel_[static_cast<std::size_t>(c)];
      const int beside = bayer_channel_[static_cast<std::size_t>(c ^ 1)];  // left/right
      site_kind_[static_cast<std::size_t>(c)] =
          own == 2   ? SiteKind::kRed
          : own == 0 ? SiteKind::kBlue
                     : (beside == 2 ? SiteKind::kGreenRedBeside : SiteKind::kGreenRedAbove);
    }
    // With an even step every grid point has the same Bayer site: put it on red, whose raw
    // value is then the pixel's R estimate, for a one-load pre-test.
    if (step % 2 == 0) {
      for (int c = 0; c < 4; ++c)
        if (bayer_channel_[c] == 2) ox = c & 1, oy = c >> 1;
      pretest = true;
    }
  }
  const int r_min = r_pretest_min_;
  if (r_min > 255) {
    out->reason = "colour thresholds accept no colour";
    return;
  }
  std::uint32_t* labels = labels_.data();
  contour_begin_[0] = 0;
  int num_candidates = 0;
  bool region_limit = false;
  const std::uint8_t* rg_any = rg_any_.data();
  const bool vector = bayer && pretest && step == 4 && config_.vector_scan;
#if !defined(PINGPOSE_AVX2_SCAN)
  (void)vector;
#endif
#if defined(PINGPOSE_AVX2_SCAN)
  const bool avx2 = vector && cpuHasAvx2();
  const ScanBounds bounds{static_cast<short>(r_min),     static_cast<short>(g_slope_),
                          static_cast<short>(g_offset_), static_cast<short>(b_slope_),
                          static_cast<short>(b_offset_), static_cast<short>(bg_offset_)};
#endif
  for (int y = oy; y < h && !region_limit; y += step) {
    const std::uint8_t* row = image.row(y);
    const std::uint8_t* row_up = image.row(y > 0 ? y - 1 : y + 1);
    const std::uint8_t* row_dn = image.row(y < h - 1 ? y + 1 : y - 1);
    const std::uint32_t* lrow = labels + static_cast<std::size_t>(y) * w;
    // One grid point: the exact colour test, then the fill and the tests of a new region.
    // false: the region limit is reached.
    const auto visit = [&](int x) -> bool {
      // Colour first, cheapest test first; the label (a cache miss more often than not)
      // only for marker colour. Most background fails on R alone or on (R, G).
      if (pretest && bayer && x > 0 && x < w - 1) {
        // Red site: R is the raw value, G and B the centred averages of colourAt().
        const int r = row[x];
        if (r < r_min) return true;
        const int g = (row[x - 1] + row[x + 1] + row_up[x] + row_dn[x] + 2) >> 2;
        if (!rg_any[((r >> 3) << 5) | (g >> 3)]) return true;
        const int b = (row_up[x - 1] + row_up[x + 1] + row_dn[x - 1] + row_dn[x + 1] + 2) >> 2;
        if (!lutBit(lutIndex(static_cast<std::uint8_t>(b), static_cast<std::uint8_t>(g),
                             static_cast<std::uint8_t>(r))))
          return true;
      } else if (!bayer) {
        const std::uint8_t* p = row + 3 * x;
        if (p[2] < r_min || !rg_any[((p[2] >> 3) << 5) | (p[1] >> 3)] ||
            !lutBit(lutIndex(p[0], p[1], p[2])))
          return true;
      } else if ((pretest && row[x] < r_min) || !isMarkerPixel(x, y)) {
        return true;
      }
      if (lrow[x] >= frame_base_) return true;  // inside a region filled already
      if (num_regions_ == regions_.size()) return false;
      const std::uint32_t label = frame_base_ + 1 + static_cast<std::uint32_t>(num_regions_);
      RegionInfo& info = regions_[num_regions_];
      info = RegionInfo{};
      floodFill(x, y, label, &info);
      const int bw = info.x_max - info.x_min + 1, bh = info.y_max - info.y_min + 1;
      const double aspect = static_cast<double>(std::max(bw, bh)) / std::min(bw, bh);
      double cx = 0, cy = 0, r = 0, support = 0;
      if (info.pixel_count < config_.min_region_pixels ||
          info.pixel_count > config_.max_region_pixels || bw < config_.min_bbox_px ||
          bh < config_.min_bbox_px) {
        info.verdict = RegionVerdict::kRejectedSize;
        ++out->rejected_size;
      } else if (aspect > config_.max_aspect_ratio) {
        info.verdict = RegionVerdict::kRejectedAspect;
        ++out->rejected_aspect;
      } else if (!circleTest(contour_begin_[num_regions_], contour_begin_[num_regions_ + 1], info,
                             &cx, &cy, &r, &support)) {
        info.circle_support = support;
        info.verdict = RegionVerdict::kRejectedCircle;
        ++out->rejected_circle;
      } else {
        info.circle_support = support;
        info.verdict = RegionVerdict::kCircle;
        Candidate& c = candidates_[static_cast<std::size_t>(num_candidates++)];
        c.region = static_cast<int>(num_regions_);
        c.label = static_cast<int>(label);
        c.cx = cx, c.cy = cy, c.r = r;
      }
      ++num_regions_;
      return true;
    };
    int x = ox;
#if defined(PINGPOSE_AVX2_SCAN)
    if (avx2) {
      // The whole row's pre-test first (16 sites per AVX2 step), then the survivors.
      const int x_first = ox >= 1 ? ox : ox + step;
      const int blocks = x_first + 63 <= w ? (w - 63 - x_first) / 64 + 1 : 0;
      std::uint32_t* masks = row_masks_.data();
      passMasksRow(row + x_first - 1, row_up + x_first - 1, row_dn + x_first - 1, blocks, bounds,
                   masks);
      for (; x < x_first && !region_limit; x += step) region_limit = !visit(x);
      for (int b = 0; b < blocks && !region_limit; ++b)
        for (std::uint32_t m = masks[b]; m != 0 && !region_limit;) {
          const int bit = std::countr_zero(m);  // two bits per site, the lower one first
          m &= ~(3u << bit);
          region_limit = !visit(x_first + 64 * b + 2 * bit);
        }
      x = x_first + 64 * blocks;
      // The row's last sites: one more block that ends at the row's end, overlapping the
      // last one; the sites they share are masked off.
      const int x_tail = x_first + (w - 63 - x_first) / 4 * 4;
      if (blocks > 0 && x_tail + 60 >= x && !region_limit) {
        std::uint32_t m = 0;
        passMasksRow(row + x_tail - 1, row_up + x_tail - 1, row_dn + x_tail - 1, 1, bounds, &m);
        m &= ~0u << ((x - x_tail) / 2);  // (x - x_tail) / 4 sites, two bits each
        while (m != 0 && !region_limit) {
          const int bit = std::countr_zero(m);
          m &= ~(3u << bit);
          region_limit = !visit(x_tail + 2 * bit);
        }
        x = x_tail + 64;
      }
    }
#endif
    for (; x < w && !region_limit; x += step) {
      region_limit = !visit(x);
    }
  }
  out->regions = static_cast<int>(num_regions_);
  // The largest circular regions, largest first; ties keep scan order.
  const int keep = std::min(num_candidates, DetectionResult::kMaxCandidates);
  std::partial_sort(candidates_.begin(), candidates_.begin() + keep,
                    candidates_.begin() + num_candidates,
                    [this](const Candidate& a, const Candidate& b) {
                      const int pa = regions_[static_cast<std::size_t>(a.region)].pixel_count;
                      const int pb = regions_[static_cast<std::size_t>(b.region)].pixel_count;
                      return pa != pb ? pa > pb : a.region < b.region;
                    });
  for (int i = 0; i < keep; ++i) {
    const Candidate& c = candidates_[static_cast<std::size_t>(i)];
    const RegionInfo& info = regions_[static_cast<std::size_t>(c.region)];
    MarkerBlob& m = out->candidates[static_cast<std::size_t>(i)];
    m.pixel_count = info.pixel_count;
    m.x_min = info.x_min, m.x_max = info.x_max, m.y_min = info.y_min, m.y_max = info.y_max;
    m.circle_support = info.circle_support;
    m.bbox_centre_px =
        Eigen::Vector2d(0.5 * (info.x_min + info.x_max), 0.5 * (info.y_min + info.y_max));
    subpixelCentre(c, info, &m);
    m.centre_px = config_.centre_method == CentreMethod::kBoundingBox ? m.bbox_centre_px
                                                                      : m.subpixel_centre_px;
    if (i < 4) out->markers[static_cast<std::size_t>(i)] = m;
  }
  out->num_candidates = keep;
  out->circular_regions = num_candidates;
  out->num_markers = std::min(keep, 4);
  if (keep < 4) {
    out->reason = region_limit ? "region limit reached before four circular regions were found"
                               : "fewer than four circular orange regions";
  }
}

}  // namespace pingpose
