// Stage 2, the pre-test in SIMD form (Google Highway). foreach_target compiles this file
// once per target Highway can reach on the architecture (x86: SSSE3, SSE4, AVX2, AVX-512;
// aarch64: NEON, SVE), and HWY_DYNAMIC_DISPATCH picks the best one the CPU supports at the
// first call. Portable Highway operations on every target except AVX2 and AVX-512, which
// take the multiply-add path below (same flags, checked against the scalar pre-test).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "scan_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
// Must come after foreach_target.h.
#include <hwy/highway.h>

#include <bit>

#include "scan.hpp"

static_assert(std::endian::native == std::endian::little,
              "the pre-test reads a site's bytes from 32-bit lanes in little-endian order");

HWY_BEFORE_NAMESPACE();
namespace pingpose::detector_detail {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// One site per 16-bit lane. Two vectors of bytes, starting one pixel left of the first
// site, hold the sites' 4-byte groups (left neighbour, site, right neighbour, unused); as
// 16-bit lanes, the even ones are (left, site) and the odd ones (right, unused), which
// ConcatEven and ConcatOdd gather in site order. Every operation is exact integer
// arithmetic that fits 16 bits (R * slope <= 255 * 256; sums <= 1022; with the bounds'
// offsets in -256 .. 255 every compared value lies in -512 .. 767, compared as signed),
// so each lane computes pretestPasses() of its site.
void PretestRowImpl(const RowTriple& t, int x0, int n, const PretestBounds& k,
                    std::uint8_t* flags) {
#if HWY_TARGET == HWY_SCALAR
  // One lane cannot hold a site's bytes: the scalar reference (pretestSimdAvailable() is
  // false).
  pretestRow(t, x0, n, k, flags);
#elif HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX2
  // AVX2 and the AVX-512 targets: one site per 32-bit lane, whose neighbour bytes 0 and 2
  // one multiply-add sums in place (Highway 1.0.3 has no portable op for it, and the
  // portable path's regrouping shuffles make it slower than this).
  if (n < 16) {
    pretestRow(t, x0, n, k, flags);
    return;
  }
  const __m256i byte0 = _mm256_set1_epi32(0xFF), bytes02 = _mm256_set1_epi32(0x00FF00FF);
  const __m256i ones = _mm256_set1_epi16(1), two = _mm256_set1_epi16(2);
  const __m256i r_min = _mm256_set1_epi16(static_cast<std::int16_t>(k.r_min));
  const __m256i g_slope = _mm256_set1_epi16(static_cast<std::int16_t>(k.g_slope));
  const __m256i g_offset = _mm256_set1_epi16(static_cast<std::int16_t>(k.g_offset));
  const __m256i b_slope = _mm256_set1_epi16(static_cast<std::int16_t>(k.b_slope));
  const __m256i b_offset = _mm256_set1_epi16(static_cast<std::int16_t>(k.b_offset));
  const __m256i bg_offset = _mm256_set1_epi16(static_cast<std::int16_t>(k.bg_offset));
  // Flags of the sites i .. i + 15 (reads 64 bytes of each row from one pixel left of site
  // i). _mm256_packs_epi32 works per 128-bit half, so its 16-bit lanes hold the sites
  // 0-3, 8-11, 4-7, 12-15; one permute of the bytes' 32-bit groups puts them in order. The
  // values are those of the portable path (below), so the signed 16-bit compares are exact.
  const auto block = [&](int i) {
    const std::uint8_t* const rows[3] = {t.row + x0 - 1 + 4 * i, t.up + x0 - 1 + 4 * i,
                                         t.dn + x0 - 1 + 4 * i};
    __m256i r32[2], g32[2], b32[2];
    for (int h = 0; h < 2; ++h) {
      const auto load = [&](const std::uint8_t* p) {
        return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + 32 * h));
      };
      const __m256i c = load(rows[0]), u = load(rows[1]), d = load(rows[2]);
      r32[h] = _mm256_and_si256(_mm256_srli_epi32(c, 8), byte0);
      g32[h] = _mm256_add_epi32(_mm256_madd_epi16(_mm256_and_si256(c, bytes02), ones),
                                _mm256_add_epi32(_mm256_and_si256(_mm256_srli_epi32(u, 8), byte0),
                                                 _mm256_and_si256(_mm256_srli_epi32(d, 8), byte0)));
      b32[h] = _mm256_madd_epi16(
          _mm256_add_epi16(_mm256_and_si256(u, bytes02), _mm256_and_si256(d, bytes02)), ones);
    }
    const __m256i r = _mm256_packs_epi32(r32[0], r32[1]);
    const __m256i g =
        _mm256_srli_epi16(_mm256_add_epi16(_mm256_packs_epi32(g32[0], g32[1]), two), 2);
    const __m256i b =
        _mm256_srli_epi16(_mm256_add_epi16(_mm256_packs_epi32(b32[0], b32[1]), two), 2);
    const __m256i g_max =
        _mm256_add_epi16(_mm256_srli_epi16(_mm256_mullo_epi16(r, g_slope), 8), g_offset);
    const __m256i b_max =
        _mm256_add_epi16(_mm256_srli_epi16(_mm256_mullo_epi16(r, b_slope), 8), b_offset);
    const __m256i fail = _mm256_or_si256(
        _mm256_or_si256(_mm256_cmpgt_epi16(r_min, r),
                        _mm256_cmpgt_epi16(b, _mm256_add_epi16(g, bg_offset))),
        _mm256_or_si256(_mm256_cmpgt_epi16(g, g_max), _mm256_cmpgt_epi16(b, b_max)));
    // Bytes per 128-bit half after the pack: sites 0-3, 8-11 (twice) and 4-7, 12-15
    // (twice); the 32-bit permute takes their groups 0, 4, 1, 5 into the low half.
    const __m256i packed =
        _mm256_packus_epi16(_mm256_andnot_si256(fail, ones), _mm256_andnot_si256(fail, ones));
    const __m256i order = _mm256_setr_epi32(0, 4, 1, 5, 0, 4, 1, 5);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(flags + i),
                     _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(packed, order)));
  };
  int i = 0;
  for (; i + 16 <= n; i += 16) block(i);
  if (i < n) block(n - 16);  // overlaps the previous block, writing the same flags there
#else
  const hn::ScalableTag<std::uint16_t> du;
  const hn::RebindToSigned<decltype(du)> di;
  const hn::Repartition<std::uint8_t, decltype(du)> d_bytes;
  const hn::Rebind<std::uint8_t, decltype(di)> d_flags;  // one byte per lane
  using VU = hn::Vec<decltype(du)>;
  using VI = hn::Vec<decltype(di)>;
  const int lanes = static_cast<int>(hn::Lanes(du));
  if (n < lanes) {
    pretestRow(t, x0, n, k, flags);
    return;
  }
  const VU byte = hn::Set(du, 0xFF), two = hn::Set(du, 2);
  const VU g_slope = hn::Set(du, static_cast<std::uint16_t>(k.g_slope));
  const VU b_slope = hn::Set(du, static_cast<std::uint16_t>(k.b_slope));
  const VI one = hn::Set(di, 1), r_min = hn::Set(di, static_cast<std::int16_t>(k.r_min));
  const VI g_offset = hn::Set(di, static_cast<std::int16_t>(k.g_offset));
  const VI b_offset = hn::Set(di, static_cast<std::int16_t>(k.b_offset));
  const VI bg_offset = hn::Set(di, static_cast<std::int16_t>(k.bg_offset));
  const std::size_t half = hn::Lanes(d_bytes);  // bytes of one vector: lanes / 2 sites
  // (left, site) and (right, unused) of the sites i .. i + lanes - 1 of a row.
  const auto load = [&](const std::uint8_t* row, int i, VU* even, VU* odd) {
    const std::uint8_t* p = row + x0 - 1 + 4 * i;
    const VU lo = hn::BitCast(du, hn::LoadU(d_bytes, p));
    const VU hi = hn::BitCast(du, hn::LoadU(d_bytes, p + half));
    *even = hn::ConcatEven(du, hi, lo);
    *odd = hn::ConcatOdd(du, hi, lo);
  };
  const auto left = [&](VU even) { return hn::And(even, byte); };
  const auto centre = [&](VU even) { return hn::ShiftRight<8>(even); };
  const auto right = [&](VU odd) { return hn::And(odd, byte); };
  // Flags of the sites i .. i + lanes - 1.
  const auto block = [&](int i) {
    VU ce, co, ue, uo, de, dd;
    load(t.row, i, &ce, &co);
    load(t.up, i, &ue, &uo);
    load(t.dn, i, &de, &dd);
    const VU r = centre(ce);
    const VU g = hn::ShiftRight<2>(
        hn::Add(hn::Add(left(ce), right(co)), hn::Add(hn::Add(centre(ue), centre(de)), two)));
    const VU b = hn::ShiftRight<2>(
        hn::Add(hn::Add(left(ue), right(uo)), hn::Add(hn::Add(left(de), right(dd)), two)));
    const VI ri = hn::BitCast(di, r), gi = hn::BitCast(di, g), bi = hn::BitCast(di, b);
    const VI g_max = hn::Add(hn::BitCast(di, hn::ShiftRight<8>(hn::Mul(r, g_slope))), g_offset);
    const VI b_max = hn::Add(hn::BitCast(di, hn::ShiftRight<8>(hn::Mul(r, b_slope))), b_offset);
    const auto fail = hn::Or(hn::Or(hn::Lt(ri, r_min), hn::Gt(gi, g_max)),
                             hn::Or(hn::Gt(bi, b_max), hn::Gt(bi, hn::Add(gi, bg_offset))));
    hn::StoreU(hn::DemoteTo(d_flags, hn::IfThenZeroElse(fail, one)), d_flags, flags + i);
  };
  int i = 0;
  for (; i + lanes <= n; i += lanes) block(i);
  // The last sites: one more block that ends at the last site, overlapping the previous one
  // (it writes the same flags there).
  if (i < n) block(n - lanes);
#endif
}

std::int64_t TargetImpl() {
  return HWY_TARGET;
}

}  // namespace HWY_NAMESPACE
}  // namespace pingpose::detector_detail
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace pingpose::detector_detail {

HWY_EXPORT(PretestRowImpl);
HWY_EXPORT(TargetImpl);

void pretestRowSimd(const RowTriple& t, int x0, int n, const PretestBounds& k,
                    std::uint8_t* flags) {
  HWY_DYNAMIC_DISPATCH(PretestRowImpl)(t, x0, n, k, flags);
}

const char* pretestSimdTarget() {
  static const char* const name = hwy::TargetName(HWY_DYNAMIC_DISPATCH(TargetImpl)());
  return name;
}

bool pretestSimdAvailable() {
  static const bool available = [] {
    const std::int64_t target = HWY_DYNAMIC_DISPATCH(TargetImpl)();
    return target != HWY_SCALAR && target != HWY_EMU128;
  }();
  return available;
}

}  // namespace pingpose::detector_detail
#endif  // HWY_ONCE
