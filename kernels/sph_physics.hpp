// kernels/sph_physics.hpp -- the per-pair and per-particle physics of solid (and fluid) SPH:
// continuity, velocity gradient, Jaumann-rate hypoelastic deviatoric stress, equation of state,
// momentum with artificial viscosity and artificial stress, internal energy, time step.
//
// Symbols (SI): particle i with neighbour j; x_ij = x_i - x_j (m), r^2 = |x_ij|^2, v_ij = v_i - v_j
// (m/s), m_j (kg), rho (kg/m^3), h_ij = (h_i + h_j) / 2 (m), W_ij = W(r, h_ij) (1/m^3) and
// grad_i W_ij = dw_r x_ij with dw_r = (dW/dr)/r (1/m^5; kernels/sph_kernel.hpp). Stress sigma =
// -p I + s (Pa, tension positive), s deviatoric. sr = sigma / rho^2 (Pa m^6/kg^2).
//
// Continuity and velocity gradient (Monaghan 1992, Annu. Rev. Astron. Astrophys. 30:543; the solid
// form of Libersky et al. 1993, J. Comput. Phys. 109:67, and of Gray, Monaghan & Swift 2001,
// CMAME 190:6641):
//   N_i        = sum_j m_j (v_j - v_i) (x) grad_i W_ij      (kg/(m^3 s); N^ab = sum m_j v_ji^a g^b)
//   drho_i/dt  = sum_j m_j v_ij . grad_i W_ij = -tr N_i
//   L_i        = N_i / rho_i                              (1/s; L^ab = dv^a/dx^b)
// With the order-1 (gradient) correction of Randles & Libersky 1996 (CMAME 139:375) and Bonet &
// Lok 1999 (CMAME 180:97) the gradient is made exact for linear velocity fields:
//   Gamma_i    = sum_j m_j (x_j - x_i) (x) grad_i W_ij      (symmetric, ~ rho_i I in the bulk)
//   C_i        = rho_i Gamma_i^-1,   L_i = N_i C_i / rho_i = N_i Gamma_i^-1
// (for v = L x, N_i = L Gamma_i exactly). A near-singular Gamma (fewer than ~3 non-coplanar
// neighbours) falls back to C = I. The momentum equation then uses P_i = sr_i C_i in place of
// sr_i (the corrected gradient C_i grad_i W_ij of each particle in the pair, Bonet & Lok 1999
// Sec. 4): the bracket P_i + P_j is still the same for (i, j) and (j, i), so linear momentum stays
// exact; the torque -sum_i m_i eps : (Gamma_i P_i^T) vanishes because Gamma_i C_i = rho_i I
// (angular momentum exact too, up to the fall-back particles); and the stress power P_i : N_i =
// sigma_i : L_i / rho_i is the work of the corrected strain rate. Without the momentum part the
// surface particles' corrected stresses would act through uncorrected (deficient) forces: an
// oscillating plate of 5 particles across came out 29 % too slow that way.
//
// Stress (hypoelastic, Jaumann rate; Libersky et al. 1993, Gray et al. 2001):
//   s_dot = 2 G dev(D) + W s - s W,  D = sym(L), W = skew(L),
// integrated over dt with the Hughes-Winget rotation of kernels/jaumann.hpp:
//   s_{n} = dev( R s_{n-1} R^T + dt 2 G dev(D) ).
// Equation of state, p = p(rho) (compression positive):
//   linear  p = c0^2 (rho - rho0),                     c0^2 = K / rho0 (K the bulk modulus, Pa)
//   Tait    p = B ((rho / rho0)^gamma - 1),  B = rho0 c0^2 / gamma  (Monaghan 1994, J. Comput.
//           Phys. 110:399; Monaghan 2005, Rep. Prog. Phys. 68:1703)
// Sound speed for viscosity and time step: c^2 = dp/drho + (4/3) G / rho (the longitudinal wave
// speed of the solid; the bulk sound speed for a fluid).
//
// Momentum (Monaghan 1992, in the tensor form of Gray et al. 2001):
//   dv_i/dt = sum_j m_j ( sr_i + sr_j - Pi_ij I + f_ij^n (R_i + R_j) ) . grad_i W_ij
// (sr -> P = sr C with the order-1 correction)
// which conserves linear momentum exactly because grad_i W_ij = -grad_j W_ji bit for bit and
// the bracket is symmetric in i and j.
// Artificial viscosity (Monaghan 1992; Monaghan 2005), for v_ij . x_ij < 0:
//   mu_ij = h_ij v_ij . x_ij / (r^2 + eta^2 h_ij^2),  eta^2 = 0.01
//   Pi_ij = (-alpha cbar_ij mu_ij + beta mu_ij^2) / rhobar_ij,   cbar, rhobar the pair means,
// zero for separating pairs.
// Artificial stress against the tensile instability (Monaghan 2000, J. Comput. Phys. 159:290;
// Gray, Monaghan & Swift 2001): in the principal frame of sigma_i,
//   R'^aa = -eps sigma'^aa / rho_i^2 where sigma'^aa > 0, else 0,   R_i = Q R' Q^T,
// i.e. R_i = -eps / rho_i^2 sigma_i^+ (the positive part of sigma_i, an isotropic matrix function
// evaluated without eigenvectors by kernels/eigen_sym3.hpp), and f_ij = W_ij / W(dp, h) with dp
// the initial particle spacing, n = 4, eps = 0.3 (Gray et al. 2001).
//
// Internal energy (J/kg). The rate conjugate to the momentum equation, split as
//   de_i/dt = sr_i : N_i  +  R_i : F_i  +  Q_i        (P_i : N_i with the correction)
//   F_i     = sum_j m_j f_ij^n v_ji (x) grad_i W_ij
//   Q_i     = 1/2 sum_j m_j Pi_ij v_ij . grad_i W_ij   (>= 0, the viscous heating)
// gives sum_i m_i de_i/dt = -sum_i m_i v_i . dv_i/dt exactly (semi-discrete energy conservation;
// the symmetric-pair form of Monaghan 1992 has the same sum: the R_j half of each pair
// term moves to particle j). The stress part equals sigma_i : D_i / rho_i, the local stress
// power. The two stress-like parts are integrated with the trapezoid of their tensors over the
// step (engine/sph.hpp); evaluated at one end only, the artificial stress alone drifted the
// energy of a free elastic block by 0.2 % in 1000 steps (first order in dt).
//
// Time step (Monaghan 1992; Monaghan 1989, J. Comput. Phys. 82:1):
//   dt_i = cfl h_i / (c_i + 1.2 (alpha c_i + beta max_j |mu_ij|)),  and dt_i <= k_f sqrt(h_i /
//   |a_i|).
//
// Lanes: T is double or xsimd::batch<double> (one neighbour pair per lane in the pair functions).
// Everything is branch free in T; the boolean switches are per pass, not per lane. The pair
// functions give exactly zero for a pair outside the support and for a lane padded with i itself
// (x_ij = 0, v_ij = 0), so lists can be padded to the lane width with the particle's own index.
#pragma once

#include "kernels/config.hpp"
#include "kernels/eigen_sym3.hpp"
#include "kernels/jaumann.hpp"
#include "kernels/math.hpp"
#include "kernels/sph_kernel.hpp"
#include "kernels/tensor.hpp"

namespace blunt {

enum class SphEos : int { Linear = 0, Tait = 1 };

// The material constants one particle's update needs (plain data, device-copyable).
struct SphMaterialConst {
  double c0_sq = 0.0;       // K / rho0, (m/s)^2
  double shear = 0.0;       // G, Pa (0: fluid)
  double tait_gamma = 7.0;  // Tait exponent
  SphEos eos = SphEos::Linear;
};

// Constants of the pair terms.
struct SphPairConst {
  double alpha = 1.0;  // linear artificial viscosity coefficient
  double beta = 2.0;   // quadratic artificial viscosity coefficient
  double eta2 = 0.01;  // eta^2 / h^2, the singularity guard of mu_ij
};

// The kernel chosen at compile time (a pass branches once on SphKernel, not per pair).
template <SphKernel K, class T>
BLUNT_HD inline SphKernelValue<T> sph_kernel_fixed(const T& r2, const T& h) {
  if constexpr (K == SphKernel::WendlandC2)
    return wendland_c2(r2, h);
  else
    return cubic_spline(r2, h);
}

// ---------------------------------------------------------------------------------------------
// continuity and velocity gradient

template <class T>
struct SphRateSums {
  Mat3<T> n;      // N_i = sum_j m_j v_ji (x) grad_i W_ij, kg/(m^3 s)
  Sym6<T> gamma;  // Gamma_i = sum_j m_j x_ji (x) grad_i W_ij, kg/m^3 (order-1 correction only)
};

template <class T>
BLUNT_HD inline SphRateSums<T> sph_rate_zero() {
  const T z(0.0);
  return {{{{z, z, z}, {z, z, z}, {z, z, z}}}, {z, z, z, z, z, z}};
}

// Adds pair (i, j): with a = -m_j dw_r (>= 0), v_ji (x) grad_i W_ij m_j = a v_ij (x) x_ij and
// x_ji (x) grad_i W_ij m_j = a x_ij (x) x_ij.
template <class T>
BLUNT_HD inline void sph_rate_pair(SphRateSums<T>& s, const Vec3<T>& xij, const Vec3<T>& vij,
                                   const T& m_j, const T& dw_r, bool moment) {
  using blunt::math::fma;
  const T a = -(m_j * dw_r);
  const T ax = a * xij.x, ay = a * xij.y, az = a * xij.z;
  s.n.a[0][0] = fma(vij.x, ax, s.n.a[0][0]);
  s.n.a[0][1] = fma(vij.x, ay, s.n.a[0][1]);
  s.n.a[0][2] = fma(vij.x, az, s.n.a[0][2]);
  s.n.a[1][0] = fma(vij.y, ax, s.n.a[1][0]);
  s.n.a[1][1] = fma(vij.y, ay, s.n.a[1][1]);
  s.n.a[1][2] = fma(vij.y, az, s.n.a[1][2]);
  s.n.a[2][0] = fma(vij.z, ax, s.n.a[2][0]);
  s.n.a[2][1] = fma(vij.z, ay, s.n.a[2][1]);
  s.n.a[2][2] = fma(vij.z, az, s.n.a[2][2]);
  if (moment) {
    s.gamma.xx = fma(xij.x, ax, s.gamma.xx);
    s.gamma.yy = fma(xij.y, ay, s.gamma.yy);
    s.gamma.zz = fma(xij.z, az, s.gamma.zz);
    s.gamma.xy = fma(xij.x, ay, s.gamma.xy);
    s.gamma.yz = fma(xij.y, az, s.gamma.yz);
    s.gamma.zx = fma(xij.z, ax, s.gamma.zx);
  }
}

// Inverse of a symmetric tensor by cofactors; det returned. No guard (the caller checks det).
template <class T>
BLUNT_HD inline Sym6<T> sym_inverse(const Sym6<T>& g, T& det) {
  using blunt::math::fma;
  const T cxx = fma(g.yy, g.zz, -(g.yz * g.yz));
  const T cyy = fma(g.xx, g.zz, -(g.zx * g.zx));
  const T czz = fma(g.xx, g.yy, -(g.xy * g.xy));
  const T cxy = fma(g.yz, g.zx, -(g.xy * g.zz));
  const T cyz = fma(g.xy, g.zx, -(g.xx * g.yz));
  const T czx = fma(g.xy, g.yz, -(g.yy * g.zx));
  det = fma(g.zx, czx, fma(g.xy, cxy, g.xx * cxx));
  const T id = T(1) / det;
  return {cxx * id, cyy * id, czz * id, cxy * id, cyz * id, czx * id};
}

// The order-1 correction matrix C_i = rho_i Gamma_i^-1 (dimensionless, I in the bulk of a
// regular lattice up to the kernel's moment error), where Gamma is well conditioned (det >
// 1e-3 (tr/3)^3, i.e. no direction with less than ~1/10 of the bulk second moment), else I.
template <class T>
BLUNT_HD inline Sym6<T> sph_correction(const Sym6<T>& gamma, const T& rho) {
  using blunt::math::select;
  T det(0.0);
  const Sym6<T> gi = sym_inverse(gamma, det);
  const T t = (gamma.xx + gamma.yy + gamma.zz) * T(1.0 / 3.0);
  const auto ok = (t > T(0.0)) & (det > T(1e-3) * t * t * t);
  const Sym6<T> c = rho * gi;
  return {select(ok, c.xx, T(1.0)), select(ok, c.yy, T(1.0)), select(ok, c.zz, T(1.0)),
          select(ok, c.xy, T(0.0)), select(ok, c.yz, T(0.0)), select(ok, c.zx, T(0.0))};
}

// N C (C symmetric).
template <class T>
BLUNT_HD inline Mat3<T> mul_sym(const Mat3<T>& n, const Sym6<T>& c) {
  const T g[3][3] = {{c.xx, c.xy, c.zx}, {c.xy, c.yy, c.yz}, {c.zx, c.yz, c.zz}};
  Mat3<T> r;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      r.a[a][b] = n.a[a][0] * g[0][b] + n.a[a][1] * g[1][b] + n.a[a][2] * g[2][b];
  return r;
}

// sr C (both symmetric; the product is not).
template <class T>
BLUNT_HD inline Mat3<T> sym_mul_sym(const Sym6<T>& s, const Sym6<T>& c) {
  const T a[3][3] = {{s.xx, s.xy, s.zx}, {s.xy, s.yy, s.yz}, {s.zx, s.yz, s.zz}};
  const T g[3][3] = {{c.xx, c.xy, c.zx}, {c.xy, c.yy, c.yz}, {c.zx, c.yz, c.zz}};
  Mat3<T> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r.a[i][j] = a[i][0] * g[0][j] + a[i][1] * g[1][j] + a[i][2] * g[2][j];
  return r;
}

// L_i = N_i C_i / rho_i (1/s); C = I without the correction.
template <class T>
BLUNT_HD inline Mat3<T> sph_velocity_gradient(const Mat3<T>& n, const Sym6<T>& c, const T& rho) {
  const Mat3<T> nc = mul_sym(n, c);
  const T ir = T(1.0) / rho;
  Mat3<T> l;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) l.a[a][b] = nc.a[a][b] * ir;
  return l;
}

// s_n = dev(R s_{n-1} R^T + dt 2 G dev(D)) (Pa); the deviator again because the rotation and the
// sums round (the trace stays at round-off, not a drift).
template <class T>
BLUNT_HD inline Sym6<T> sph_stress_update(const Sym6<T>& s_old, const Mat3<T>& l, const T& shear,
                                          const T& dt) {
  const Sym6<T> d = sym(l);
  const Vec3<T> w = skew_axial(l);
  const Sym6<T> s_rot = jaumann_rotate(s_old, w, dt);
  const Sym6<T> dd = deviator(d);
  const T k = T(2) * shear * dt;
  return deviator(s_rot + k * dd);
}

// ---------------------------------------------------------------------------------------------
// equation of state

// Pressure (Pa) at density rho for reference density rho0 (kg/m^3).
// (T: double, or lanes of particles of one material)
template <class T>
BLUNT_HD inline T sph_pressure(const SphMaterialConst& m, const T& rho, const T& rho0) {
  using blunt::math::pow;
  if (m.eos == SphEos::Tait) {
    const T b = rho0 * T(m.c0_sq) / T(m.tait_gamma);
    return b * (pow(rho / rho0, T(m.tait_gamma)) - T(1.0));
  }
  return T(m.c0_sq) * (rho - rho0);
}

// Sound speed (m/s): sqrt(dp/drho + 4/3 G / rho).
template <class T>
BLUNT_HD inline T sph_sound_speed(const SphMaterialConst& m, const T& rho, const T& rho0) {
  using blunt::math::pow;
  using blunt::math::sqrt;
  T dp(m.c0_sq);
  if (m.eos == SphEos::Tait) dp = T(m.c0_sq) * pow(rho / rho0, T(m.tait_gamma - 1.0));
  return sqrt(dp + T((4.0 / 3.0) * m.shear) / rho);
}

// sigma^+ of an indefinite sigma with ascending eigenvalues e0 < 0 < e2 (e1 either side): the
// Newton interpolation of max(x, 0) on the nodes (e0, e2, e1), the node order of
// kernels/eigen_sym3.hpp: f(x0) = 0, f(x1) = x1, f(x2) = max(x2, 0), slopes 0 and 1.
template <class T>
BLUNT_HD inline Sym6<T> sph_positive_part(const Sym6<T>& sigma, const T& e0, const T& e1,
                                          const T& e2) {
  using blunt::math::max;
  const T z(0.0);
  const T x0 = e0, x1 = e2, x2 = e1;
  T d0, d1, d2;
  newton_coefficients(x0, x1, x2, z, x1, max(x2, z), z, T(1.0), z, d0, d1, d2);
  const Sym6<T> a0{sigma.xx - x0, sigma.yy - x0, sigma.zz - x0, sigma.xy, sigma.yz, sigma.zx};
  const Sym6<T> a1{sigma.xx - x1, sigma.yy - x1, sigma.zz - x1, sigma.xy, sigma.yz, sigma.zx};
  const Sym6<T> a01 = sym_product(a0, a1);
  return {d0 + d1 * a0.xx + d2 * a01.xx, d0 + d1 * a0.yy + d2 * a01.yy,
          d0 + d1 * a0.zz + d2 * a01.zz, d1 * a0.xy + d2 * a01.xy,
          d1 * a0.yz + d2 * a01.yz,      d1 * a0.zx + d2 * a01.zx};
}

// Artificial stress R_i = -eps / rho^2 sigma^+ (Pa m^6/kg^2), sigma^+ = sum_a max(sigma_a, 0) n_a
// n_a (Newton interpolation of f(x) = max(x, 0) on the eigenvalues; f' = step, f'' = 0).
// sigma^+ is positively homogeneous (of degree 1), so it is taken of sigma / s, s = max |sigma_ij|,
// and scaled back. Why: a particle at rest next to a moving one holds a stress of ~1e-100 Pa
// whose minors and eigenvalue cubes (1e-300) underflow, and the divided differences of the
// interpolation became 0/0: a NaN force in the Bir case B at cycle 151.
BLUNT_HD inline Sym6<double> sph_artificial_stress(const Sym6<double>& sigma_in, double rho,
                                                   double eps) {
  double s = 0.0;
  for (const double v : {sigma_in.xx, sigma_in.yy, sigma_in.zz, sigma_in.xy, sigma_in.yz,
                         sigma_in.zx})
    s = blunt::math::max(s, v < 0.0 ? -v : v);
  if (!(s > 0.0)) return {0, 0, 0, 0, 0, 0};  // (a NaN stress is the caller's error to report)
  const Sym6<double> sigma = (1.0 / s) * sigma_in;
  const double k = -eps * s / (rho * rho);
  // why: the eigenvalues (acos, cos) cost ~100 ns; a definite stress (Sylvester's criterion on
  // the leading minors) needs none: all compressive gives 0, all tensile k sigma
  const double m2 = sigma.xx * sigma.yy - sigma.xy * sigma.xy;
  const double det = sigma.xx * (sigma.yy * sigma.zz - sigma.yz * sigma.yz) -
                     sigma.xy * (sigma.xy * sigma.zz - sigma.yz * sigma.zx) +
                     sigma.zx * (sigma.xy * sigma.yz - sigma.yy * sigma.zx);
  if (m2 > 0.0 && sigma.xx < 0.0 && det < 0.0) return {0, 0, 0, 0, 0, 0};
  if (m2 > 0.0 && sigma.xx > 0.0 && det > 0.0) return k * sigma;
  double e0, e1, e2;
  sym3_eigenvalues(sigma, e0, e1, e2);
  if (e2 <= 0.0) return {0, 0, 0, 0, 0, 0};  // no tension: nothing to correct
  if (e0 >= 0.0) return k * sigma;           // all principal stresses tensile: sigma^+ = sigma
  return k * sph_positive_part(sigma, e0, e1, e2);
}

// The same in lanes, branch free (T = xsimd::batch<double>; T = double works too): every lane
// takes the eigenvalue path and the cases of sph_artificial_stress() are selected in its order,
// so a definite stress gives the same bits; elsewhere the library acos of the lanes may differ
// from the scalar one in the last bits.
template <class T>
BLUNT_HD inline Sym6<T> sph_artificial_stress_lanes(const Sym6<T>& sigma_in, const T& rho,
                                                    double eps) {
  using namespace blunt::math;
  const T z(0.0);
  const T v[6] = {sigma_in.xx, sigma_in.yy, sigma_in.zz, sigma_in.xy, sigma_in.yz, sigma_in.zx};
  T s = z;
  for (int i = 0; i < 6; ++i) s = max(s, select(v[i] < z, -v[i], v[i]));
  const auto nonzero = s > z;
  const T inv_s = T(1.0) / select(nonzero, s, T(1.0));
  const Sym6<T> sigma = inv_s * sigma_in;
  const T k = T(-eps) * s / (rho * rho);
  const T m2 = sigma.xx * sigma.yy - sigma.xy * sigma.xy;
  const T det = sigma.xx * (sigma.yy * sigma.zz - sigma.yz * sigma.yz) -
                sigma.xy * (sigma.xy * sigma.zz - sigma.yz * sigma.zx) +
                sigma.zx * (sigma.xy * sigma.yz - sigma.yy * sigma.zx);
  const auto neg_def = (m2 > z) & (sigma.xx < z) & (det < z);
  const auto pos_def = (m2 > z) & (sigma.xx > z) & (det > z);
  T e0, e1, e2;
  sym3_eigenvalues(sigma, e0, e1, e2);
  const Sym6<T> pos = sph_positive_part(sigma, e0, e1, e2);
  // the scalar function's cases, the earlier one winning: not nonzero, negative definite,
  // positive definite, no tension (e2 <= 0), all tension (e0 >= 0), the general case
  const Sym6<T> r = k * pos, kall = k * sigma;
  const auto all = (e0 >= z) | pos_def;
  const auto none = (e2 <= z) | neg_def | !nonzero;
  const auto pick = [&](const T& gen, const T& a) {
    return select(none & !pos_def, z, select(all, a, gen));
  };
  // (a positive-definite lane is never "none" by its eigenvalues except through rounding; the
  // scalar function returns k sigma there before it computes any eigenvalue)
  return {pick(r.xx, kall.xx), pick(r.yy, kall.yy), pick(r.zz, kall.zz),
          pick(r.xy, kall.xy), pick(r.yz, kall.yz), pick(r.zx, kall.zx)};
}

// ---------------------------------------------------------------------------------------------
// momentum, energy, time step

template <class T>
struct SphForceSums {
  Vec3<T> acc;  // dv_i/dt, m/s^2
  T heat;       // sum_j m_j dw_r (-Pi_ij v_ij.x_ij); the viscous heating Q_i = -heat / 2
  T mu_max;     // max_j |mu_ij| over approaching pairs inside the support, m/s
};

template <class T>
BLUNT_HD inline SphForceSums<T> sph_force_zero() {
  const T z(0.0);
  return {{z, z, z}, z, z};
}

// Adds pair (i, j) to the momentum and heating sums. sx = (sr_i + sr_j) x_ij, or (P_i + P_j)
// x_ij with the order-1 correction (P = sr C, below); c_sum = c_i + c_j and rho_sum = rho_i +
// rho_j, twice the pair means (why sums: two multiplications by 1/2 less per pair); h = h_ij.
// With artificial stress, r_sum = R_i + R_j and fn = f_ij^n (else pass art = false and anything
// for them).
template <class T>
BLUNT_HD inline void sph_force_pair(SphForceSums<T>& s, const Vec3<T>& xij, const T& r2,
                                    const Vec3<T>& vij, const T& h, const T& dw_r, const T& m_j,
                                    const Vec3<T>& sx, const T& c_sum, const T& rho_sum,
                                    const SphPairConst& pc, bool art, const Sym6<T>& r_sum,
                                    const T& fn) {
  using blunt::math::fma;
  using blunt::math::max;
  using blunt::math::min;
  using blunt::math::select;
  const T vdotx = dot(vij, xij);
  // Monaghan viscosity Pi = mu (beta mu - alpha cbar) / rhobar, mu = h v.x / (r^2 + eta^2 h^2),
  // with one division: q = 1 / ((r^2 + eta^2 h^2) rho_sum), mu_r = h v.x q = mu / (2 rhobar),
  // Pi = mu_r (2 beta mu - alpha c_sum)
  const T hv = h * min(vdotx, T(0));  // <= 0; zero for separating pairs
  const T q = T(1) / (fma(T(pc.eta2) * h, h, r2) * rho_sum);
  const T mu_r = hv * q;
  const T mu = mu_r * rho_sum;
  const T pi = mu_r * fma(T(2.0 * pc.beta), mu, -(T(pc.alpha) * c_sum));  // >= 0
  // why the mask: the lists hold pairs up to the skin beyond the support (dw_r = 0 there), which
  // must not limit the time step
  s.mu_max = max(s.mu_max, select(dw_r < T(0), -mu, T(0)));
  Vec3<T> t = sx - pi * xij;
  T heat = -(pi * vdotx);
  if (art) t = t + fn * mul(r_sum, xij);  // (its energy: per particle, see the header)
  const T a = m_j * dw_r;
  s.acc.x = fma(a, t.x, s.acc.x);
  s.acc.y = fma(a, t.y, s.acc.y);
  s.acc.z = fma(a, t.z, s.acc.z);
  s.heat = fma(a, heat, s.heat);
}

// f_ij^n for f = W_ij / W(dp, h) given w = W_ij and inv_wref = 1 / W(dp, h), n >= 1 (small).
template <class T>
BLUNT_HD inline T sph_tensile_factor(const T& w, const T& inv_wref, int n) {
  const T f = w * inv_wref;
  T fn = f;
  for (int k = 1; k < n; ++k) fn = fn * f;
  return fn;
}

// Particle time step (s): cfl h / (c + 1.2 (alpha c + beta mu_max)), and with kf > 0 also
// kf sqrt(h / |a|) where |a| > 0. T: double or lanes (the same operations: the same bits).
template <class T>
BLUNT_HD inline T sph_time_step(const T& h, const T& c, const T& mu_max, const T& acc_norm,
                                const SphPairConst& pc, double cfl, double kf) {
  using blunt::math::select;
  using blunt::math::sqrt;
  T dt = T(cfl) * h / (c + T(1.2) * (T(pc.alpha) * c + T(pc.beta) * mu_max));
  if (kf > 0.0) {
    // (|a| = 0 gives h / 0 = inf, never below dt)
    const T dt_f = T(kf) * sqrt(h / acc_norm);
    dt = select((acc_norm > T(0.0)) & (dt_f < dt), dt_f, dt);
  }
  return dt;
}

}  // namespace blunt
