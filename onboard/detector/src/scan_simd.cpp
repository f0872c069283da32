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

// One site per 32-bit lane: the lane loaded from 4 bytes starting one pixel left of a site
// holds its left neighbour in byte 0, the site in byte 1, its right neighbour in byte 2.
// Every operation is exact integer arithmetic on values below 2^17, so each lane computes
// pretestPasses() of its site.
void PretestRowImpl(const RowTriple& t, int x0, int n, const PretestBounds& k,
                    std::uint8_t* flags) {
#if HWY_TARGET == HWY_SCALAR
  // One lane cannot hold four bytes: the scalar reference (pretestSimdAvailable() is false).
  pretestRow(t, x0, n, k, flags);
#else
  const hn::ScalableTag<std::int32_t> d;
  const hn::Repartition<std::uint8_t, decltype(d)> d_bytes;
  const hn::Rebind<std::uint8_t, decltype(d)> d_flags;  // one byte per lane
  using V = hn::Vec<decltype(d)>;
  const int lanes = static_cast<int>(hn::Lanes(d));
  if (n < lanes) {
    pretestRow(t, x0, n, k, flags);
    return;
  }
  const V byte = hn::Set(d, 0xFF), two = hn::Set(d, 2), one = hn::Set(d, 1);
  const V r_min = hn::Set(d, k.r_min), g_slope = hn::Set(d, k.g_slope);
  const V g_offset = hn::Set(d, k.g_offset), b_slope = hn::Set(d, k.b_slope);
  const V b_offset = hn::Set(d, k.b_offset), bg_offset = hn::Set(d, k.bg_offset);
  const auto load = [&](const std::uint8_t* row, int i) {
    return hn::BitCast(d, hn::LoadU(d_bytes, row + x0 - 1 + 4 * i));
  };
  const auto left = [&](V v) { return hn::And(v, byte); };
  const auto centre = [&](V v) { return hn::And(hn::ShiftRight<8>(v), byte); };
  const auto right = [&](V v) { return hn::And(hn::ShiftRight<16>(v), byte); };
  // Flags of the sites i .. i + lanes - 1.
  const auto block = [&](int i) {
    const V c = load(t.row, i), u = load(t.up, i), w = load(t.dn, i);
    const V r = centre(c);
    const V g = hn::ShiftRight<2>(
        hn::Add(hn::Add(left(c), right(c)), hn::Add(hn::Add(centre(u), centre(w)), two)));
    const V b = hn::ShiftRight<2>(
        hn::Add(hn::Add(left(u), right(u)), hn::Add(hn::Add(left(w), right(w)), two)));
    const V g_max = hn::Add(hn::ShiftRight<8>(hn::Mul(r, g_slope)), g_offset);
    const V b_max = hn::Add(hn::ShiftRight<8>(hn::Mul(r, b_slope)), b_offset);
    const auto fail = hn::Or(hn::Or(hn::Lt(r, r_min), hn::Gt(g, g_max)),
                             hn::Or(hn::Gt(b, b_max), hn::Gt(b, hn::Add(g, bg_offset))));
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
