// kernels/eigen_sym3.hpp -- eigenvalues of a symmetric 3x3 tensor and isotropic matrix
// functions f(A) = sum_i f(a_i) n_i n_i^T, without eigenvectors and without branches.
//
// Eigenvalues (closed form, trigonometric; Smith 1961, CACM 4:168): with q = tr A / 3,
// C = (A - q I) / p, p = sqrt(tr((A - q I)^2) / 6), r = det(C) / 2 clipped to [-1, 1] and
// phi = acos(r) / 3:  a_max = q + 2 p cos(phi),  a_min = q + 2 p cos(phi + 2 pi / 3),
// a_mid = 3 q - a_max - a_min. C is formed already divided by p, so nothing under- or
// overflows; p = 0 (an isotropic tensor) gives three equal eigenvalues q.
//
// Matrix function by Newton interpolation on the nodes (x0, x1, x2) = (a_min, a_max, a_mid):
//   f(A) = f[x0] I + f[x0,x1] (A - x0 I) + f[x0,x1,x2] (A - x0 I)(A - x1 I),
// exact for any symmetric 3x3 A (Cayley-Hamilton). The divided differences fall back to their
// confluent limits (f', f''/2, (f[x0,x1] - f'(x0)) / (x1 - x0)) when nodes are closer than a
// relative 1e-8; the error of that switch is O(1e-16) in f(A) because each divided difference is
// multiplied by the node gaps it divides by. So the result stays accurate when two or three
// eigenvalues are equal or nearly equal, where eigenvectors are ill-defined. (The project's own
// formulation; tests/ogden_test.cpp checks it against Eigen's eigen-decomposition.)
#pragma once

#include "kernels/math.hpp"
#include "kernels/tensor.hpp"

namespace blunt {

// cos(x) and sin(x) for x in [0, pi/3] (absolute error below 1e-16): Horner on x^2 with the
// Taylor coefficients 1/(2n)! and 1/(2n+1)! up to x^18 and x^19.
template <class T>
BLUNT_HD inline void cos_sin_third_pi(const T& x, T& c, T& s) {
  using blunt::math::fma;
  const T x2 = x * x;
  c = T(1.0 / 6402373705728000.0);  // 1/18!
  c = fma(c, x2, T(-1.0 / 20922789888000.0));
  c = fma(c, x2, T(1.0 / 87178291200.0));
  c = fma(c, x2, T(-1.0 / 479001600.0));
  c = fma(c, x2, T(1.0 / 3628800.0));
  c = fma(c, x2, T(-1.0 / 40320.0));
  c = fma(c, x2, T(1.0 / 720.0));
  c = fma(c, x2, T(-1.0 / 24.0));
  c = fma(c, x2, T(0.5));
  c = fma(-c, x2, T(1.0));
  s = T(1.0 / 121645100408832000.0);  // 1/19!
  s = fma(s, x2, T(-1.0 / 355687428096000.0));
  s = fma(s, x2, T(1.0 / 1307674368000.0));
  s = fma(s, x2, T(-1.0 / 6227020800.0));
  s = fma(s, x2, T(1.0 / 39916800.0));
  s = fma(s, x2, T(-1.0 / 362880.0));
  s = fma(s, x2, T(1.0 / 5040.0));
  s = fma(s, x2, T(-1.0 / 120.0));
  s = fma(s, x2, T(1.0 / 6.0));
  s = x * fma(-s, x2, T(1.0));
}

// Ascending eigenvalues e0 <= e1 <= e2.
template <class T>
BLUNT_HD inline void sym3_eigenvalues(const Sym6<T>& a, T& e0, T& e1, T& e2) {
  using namespace blunt::math;
  const T q = (a.xx + a.yy + a.zz) * T(1.0 / 3.0);
  const T cxx = a.xx - q, cyy = a.yy - q, czz = a.zz - q;
  const T off = fma(a.xy, a.xy, fma(a.yz, a.yz, a.zx * a.zx));
  const T p2 = (fma(cxx, cxx, fma(cyy, cyy, czz * czz)) + T(2) * off) * T(1.0 / 6.0);
  const T p = sqrt(p2);
  const T ip = T(1) / select(p > T(0), p, T(1));
  const T bxx = cxx * ip, byy = cyy * ip, bzz = czz * ip;
  const T bxy = a.xy * ip, byz = a.yz * ip, bzx = a.zx * ip;
  const T det = bxx * fma(byy, bzz, -(byz * byz)) - bxy * fma(bxy, bzz, -(byz * bzx)) +
                bzx * fma(bxy, byz, -(byy * bzx));
  const T r = min(max(T(0.5) * det, T(-1)), T(1));
  const T phi = acos(r) * T(1.0 / 3.0);
  // cos(phi + 2 pi / 3) = -1/2 cos(phi) - sqrt(3)/2 sin(phi). phi is in [0, pi/3], so cos and
  // sin are Taylor polynomials in phi^2 without range reduction (the first omitted terms,
  // (pi/3)^20 / 20! and (pi/3)^21 / 21!, are below 1e-18): a third of the cost of the library
  // cos and a square root (issue 3's Ogden cycle target; BM_MaterialCycle/ogden)
  T c, sn;
  cos_sin_third_pi(phi, c, sn);
  const T hi = fma(T(2) * p, c, q);
  const T lo = fma(p, fma(T(-1.7320508075688772935), sn, -c), q);
  e2 = hi;
  e0 = lo;
  e1 = T(3) * q - hi - lo;
}

// Symmetric product of two commuting symmetric tensors (polynomials in the same A).
template <class T>
BLUNT_HD inline Sym6<T> sym_product(const Sym6<T>& m, const Sym6<T>& n) {
  using blunt::math::fma;
  return {
      fma(m.zx, n.zx, fma(m.xy, n.xy, m.xx * n.xx)), fma(m.yz, n.yz, fma(m.yy, n.yy, m.xy * n.xy)),
      fma(m.zz, n.zz, fma(m.yz, n.yz, m.zx * n.zx)), fma(m.zx, n.yz, fma(m.xy, n.yy, m.xx * n.xy)),
      fma(m.yz, n.zz, fma(m.yy, n.yz, m.xy * n.zx)), fma(m.zz, n.zx, fma(m.yz, n.xy, m.zx * n.xx))};
}

// Newton interpolation nodes (x0, x1, x2) with the gaps' reciprocals and the switches to the
// confluent limits, computed once per tensor and shared by every function evaluated on it.
template <class T>
struct NewtonNodes {
  T inv01, inv12, inv02;  // 1 / gap, or 1 where the gap is below the relative 1e-8
  T eq01, eq12, eq02;     // 1 where that gap is below it, else 0
};

template <class T>
BLUNT_HD inline NewtonNodes<T> newton_nodes(const T& x0, const T& x1, const T& x2) {
  using namespace blunt::math;
  const T scale = max(abs(x0), abs(x1)) * T(1e-8) + T(1e-300);
  const T g01 = x1 - x0;  // >= 0, the widest gap
  const T g12 = x2 - x1;  // <= 0
  const T g02 = x2 - x0;  // >= 0
  NewtonNodes<T> n;
  const auto e01 = g01 < scale, e12 = abs(g12) < scale, e02 = g02 < scale;
  // three reciprocals from one division: the gaps are at least a relative 1e-8 of the nodes
  // (or replaced by 1), so their product stays far inside the double range
  const T s01 = select(e01, T(1), g01), s12 = select(e12, T(1), g12), s02 = select(e02, T(1), g02);
  const T s0112 = s01 * s12;
  const T r = T(1) / (s0112 * s02);
  const T r02 = s0112 * r;  // 1 / s02
  const T r0112 = s02 * r;  // 1 / (s01 s12)
  n.inv01 = s12 * r0112;
  n.inv12 = s01 * r0112;
  n.inv02 = r02;
  n.eq01 = select(e01, T(1), T(0));
  n.eq12 = select(e12, T(1), T(0));
  n.eq02 = select(e02, T(1), T(0));
  return n;
}

// Newton coefficients of an isotropic function on the nodes, from the values f_i = f(x_i), the
// slopes g_i = f'(x_i) and the curvature h0 = f''(x0) / 2 supplied by the caller. Returns
// d0 = f[x0], d1 = f[x0,x1], d2 = f[x0,x1,x2].
template <class T>
BLUNT_HD inline void newton_coefficients(const NewtonNodes<T>& n, const T& f0, const T& f1,
                                         const T& f2, const T& g0, const T& g1, const T& h0,
                                         T& d0, T& d1, T& d2) {
  using namespace blunt::math;
  const auto all_equal = n.eq01 > T(0);
  const T dd01 = select(all_equal, g0, (f1 - f0) * n.inv01);
  const T dd12 = select(n.eq12 > T(0), g1, (f2 - f1) * n.inv12);
  // x2 ~ x0 (but x1 apart): the confluent difference f[x0,x0,x1]
  const T conf = (dd01 - g0) * n.inv01;
  const T d2_gen = select(n.eq02 > T(0), conf, (dd12 - dd01) * n.inv02);
  d0 = f0;
  d1 = dd01;
  d2 = select(all_equal, h0, d2_gen);
}

// The same with the nodes given directly (tests, one-off use).
template <class T>
BLUNT_HD inline void newton_coefficients(const T& x0, const T& x1, const T& x2, const T& f0,
                                         const T& f1, const T& f2, const T& g0, const T& g1,
                                         const T& h0, T& d0, T& d1, T& d2) {
  newton_coefficients(newton_nodes(x0, x1, x2), f0, f1, f2, g0, g1, h0, d0, d1, d2);
}

}  // namespace blunt
