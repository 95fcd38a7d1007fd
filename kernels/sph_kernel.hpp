// kernels/sph_kernel.hpp -- SPH smoothing kernels in 3-D: the M4 cubic spline and Wendland C2.
//
// Symbols: r = |x_i - x_j| (m), h the smoothing length (m), q = r / h (dimensionless). Both
// kernels have compact support q < 2 (radius 2 h) and are zero outside it. A kernel returns
//   w    = W(r, h)                         units 1/m^3
//   dw_r = (dW/dr) / r                     units 1/m^5
// so that the gradient with respect to x_i is  grad_i W_ij = dw_r * (x_i - x_j)  (units 1/m^4).
// dw_r depends on r^2 only, so grad_i W_ij = -grad_j W_ij = -grad_i W_ji bit for bit (the
// antisymmetry that makes the SPH momentum equation conserve momentum exactly).
//
// M4 cubic spline (Monaghan & Lattanzio 1985; Monaghan 1992, Annu. Rev. Astron. Astrophys.
// 30:543, Eq. 2.6; Monaghan 2005, Rep. Prog. Phys. 68:1703, Eq. 2.8), sigma_3 = 1/pi:
//   W = sigma_3 / h^3 * { 1 - 3/2 q^2 + 3/4 q^3     0 <= q < 1
//                       { 1/4 (2 - q)^3              1 <= q < 2
//   dw_r = sigma_3 / h^5 * { -3 + 9/4 q              0 <= q < 1
//                          { -3/4 (2 - q)^2 / q      1 <= q < 2
// (the first branch is the polynomial divided by q analytically, so q = 0 is regular).
//
// Wendland C2 (Wendland 1995, Adv. Comput. Math. 4:389, psi_{3,1}(s) = (1 - s)^4 (4 s + 1) with
// s = r / H, H = 2 h the support radius; 3-D normalisation 21 / (2 pi H^3) as tabulated by
// Dehnen & Aly 2012, MNRAS 425:1068), written in q = 2 s:
//   W    = 21 / (16 pi h^3) (1 - q/2)^4 (1 + 2 q)
//   dw_r = -5 * 21 / (16 pi h^5) (1 - q/2)^3
// (d/dq [(1 - q/2)^4 (1 + 2q)] = -5 q (1 - q/2)^3, so the division by r is exact and regular).
// Both normalisations are checked in tests/sph_test.cpp: 4 pi int_0^{2h} W r^2 dr = 1.
//
// Lanes: T is double or xsimd::batch<double> (one particle pair per lane). The code is branch
// free: the pieces are combined with select()/max(), and the support cut-off comes from
// max(., 0), so lanes outside the support give exactly 0 and never divide by zero. One sqrt per
// evaluation (for q), no other transcendental function, so the scalar and SIMD lanes agree bit
// for bit (+, -, *, /, sqrt are correctly rounded; fma fuses identically, kernels/math.hpp).
#pragma once

#include "kernels/config.hpp"
#include "kernels/math.hpp"
#include "kernels/tensor.hpp"

namespace blunt {

enum class SphKernel : int { CubicSpline = 0, WendlandC2 = 1 };

// Support radius in units of h (2 for both kernels): W = 0 for r >= kSphSupport * h.
inline constexpr double kSphSupport = 2.0;

inline constexpr double kCubicSigma3 = 0.31830988618379067154;    // 1/pi
inline constexpr double kWendlandC2Sigma3 = 0.41778172561622526;  // 21/(16 pi), H = 2 h

BLUNT_HD inline const char* sph_kernel_name(SphKernel k) {
  return k == SphKernel::WendlandC2 ? "wendland_c2" : "cubic_spline";
}

template <class T>
struct SphKernelValue {
  T w;     // W(r, h), 1/m^3
  T dw_r;  // (dW/dr) / r, 1/m^5; grad_i W_ij = dw_r (x_i - x_j)
};

// M4 cubic spline from r2 = r^2 (m^2) and h (m).
template <class T>
BLUNT_HD inline SphKernelValue<T> cubic_spline(const T& r2, const T& h) {
  using blunt::math::fma;
  using blunt::math::max;
  using blunt::math::select;
  using blunt::math::sqrt;
  const T ih = T(1) / h;
  const T ih2 = ih * ih;
  const T ih3 = ih2 * ih;
  const T q = sqrt(r2) * ih;
  const T q2 = r2 * ih2;
  const auto inner = q < T(1);
  const T a = max(T(2) - q, T(0));  // 0 outside the support: the cut-off without a branch
  const T w_in = fma(q2, fma(T(0.75), q, T(-1.5)), T(1));
  const T w_out = T(0.25) * (a * a * a);
  const T f_in = fma(T(2.25), q, T(-3));
  // max(q, 1): the outer piece is only selected for q >= 1; idle (inner) lanes must not see a
  // division by zero at q = 0.
  const T f_out = T(-0.75) * (a * a) / max(q, T(1));
  const T s3 = T(kCubicSigma3) * ih3;
  return {s3 * select(inner, w_in, w_out), (s3 * ih2) * select(inner, f_in, f_out)};
}

// Wendland C2 (3-D, support 2 h) from r2 = r^2 (m^2) and h (m).
template <class T>
BLUNT_HD inline SphKernelValue<T> wendland_c2(const T& r2, const T& h) {
  using blunt::math::fma;
  using blunt::math::max;
  using blunt::math::sqrt;
  const T ih = T(1) / h;
  const T ih2 = ih * ih;
  const T ih3 = ih2 * ih;
  const T q = sqrt(r2) * ih;
  const T a = max(fma(T(-0.5), q, T(1)), T(0));  // 1 - q/2, 0 outside the support
  const T a2 = a * a;
  const T s3 = T(kWendlandC2Sigma3) * ih3;
  return {s3 * ((a2 * a2) * fma(T(2), q, T(1))), (T(-5) * s3 * ih2) * (a2 * a)};
}

// Runtime choice of the kernel. A pass should branch once per group (the kernel is a property
// of the part), not per pair; this helper is for set-up code and tests.
template <class T>
BLUNT_HD inline SphKernelValue<T> sph_kernel(SphKernel k, const T& r2, const T& h) {
  return k == SphKernel::WendlandC2 ? wendland_c2(r2, h) : cubic_spline(r2, h);
}

// grad_i W_ij from the separation xij = x_i - x_j (m), units 1/m^4.
template <class T>
BLUNT_HD inline Vec3<T> sph_grad_w(SphKernel k, const Vec3<T>& xij, const T& h) {
  const SphKernelValue<T> v = sph_kernel(k, dot(xij, xij), h);
  return v.dw_r * xij;
}

// Scalar convenience API, from the distance r (m) rather than r^2.
BLUNT_HD inline double sph_w(SphKernel k, double r, double h) { return sph_kernel(k, r * r, h).w; }
// dW/dr, units 1/m^4.
BLUNT_HD inline double sph_dw_dr(SphKernel k, double r, double h) {
  return sph_kernel(k, r * r, h).dw_r * r;
}

}  // namespace blunt
