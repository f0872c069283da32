#pragma once
// Small symmetric 3x3 matrices solved through the adjugate: no chain of pivots and one
// division, where Eigen's LDLT pivots and loops and costs several times more at this size.

namespace pingpose {

// A symmetric 3x3 matrix by its upper triangle.
struct Sym3 {
  double xx, xy, xz, yy, yz, zz;
};

// The adjugate of m (its cofactors, symmetric too) and its determinant: m^-1 = adj / det.
inline Sym3 adjugate(const Sym3& m, double* det) {
  const Sym3 c{m.yy * m.zz - m.yz * m.yz, m.xz * m.yz - m.xy * m.zz, m.xy * m.yz - m.xz * m.yy,
               m.xx * m.zz - m.xz * m.xz, m.xy * m.xz - m.xx * m.yz, m.xx * m.yy - m.xy * m.xy};
  *det = m.xx * c.xx + m.xy * c.xy + m.xz * c.xz;
  return c;
}

}  // namespace pingpose
