// Stage 2, the pre-test in SIMD form (Google Highway). foreach_target compiles this file
// once per target Highway can reach on the architecture (x86: SSSE3, SSE4, AVX2, AVX-512;
// aarch64: NEON, SVE), and HWY_DYNAMIC_DISPATCH picks the best one the CPU supports at the
// first call. Only Highway's portable operations: no architecture's intrinsics.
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
