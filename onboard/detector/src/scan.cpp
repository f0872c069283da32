// Stage 2: the scalar pre-test, the reference of the SIMD one.
#include "scan.hpp"

namespace pingpose::detector_detail {

void pretestRow(const RowTriple& t, int x0, int n, const PretestBounds& k, std::uint8_t* flags) {
  for (int i = 0; i < n; ++i) {
    const int x = x0 + 4 * i;
    flags[i] = pretestPasses(t.row[x], redSiteGreen(t, x), redSiteBlue(t, x), k) ? 1 : 0;
  }
}

}  // namespace pingpose::detector_detail
