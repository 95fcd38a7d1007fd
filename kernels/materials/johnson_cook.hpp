// kernels/materials/johnson_cook.hpp -- Johnson-Cook elasto-plasticity: flow stress, hardening
// slope, radial return with adiabatic heating and the failure strain (Johnson & Cook 1983,
// "A constitutive model and data for metals subjected to large strains, high strain rates and
// high temperatures", Proc. 7th Int. Symp. Ballistics, 541-547).
//
// Symbols and units:
//   eps_p   equivalent plastic strain (-)           eps_rate  equivalent strain rate (1/s)
//   T       temperature (K)                         T* = (T - T_room) / (T_melt - T_room) in [0, 1]
//   A, B    yield stress and hardening modulus (Pa) n, C, m   exponents / rate coefficient (-)
//   G       shear modulus (Pa)                      rate0     reference strain rate (1/s)
//   rho, cv density (kg/m^3), specific heat (J/(kg K)), beta Taylor-Quinney factor (-)
// Flow stress:   sig_y = (A + B eps_p^n) (1 + C ln(max(eps_rate / rate0, 1))) (1 - T*^m)
// (the rate term is clipped at 1 below the reference rate; the thermal term is used only when
// `thermal` is set). Radial return (J2, associative): with the trial deviator s and
// q = sqrt(3/2 s:s), solve q - 3 G d_eps - sig_y(eps_p + d_eps) = 0 by a fixed number of Newton
// steps (no per-lane branches: idle lanes compute and are masked), then
//   s_new = (1 - 3 G d_eps / q) s,   eps_p += d_eps,   T += beta sig_y d_eps / (rho cv).
// material_update() below is the hex kernel's entry: elastic predictor, return, erosion.
#pragma once

#include "kernels/materials/state.hpp"
#include "kernels/math.hpp"
#include "kernels/tensor.hpp"

namespace blunt {

struct JohnsonCookParams {
  double density = 0.0;    // kg/m^3
  double shear = 0.0;      // G, Pa
  double bulk = 0.0;       // K, Pa
  double a = 0.0;          // Pa
  double b = 0.0;          // Pa
  double n = 1.0;          // -
  double c = 0.0;          // -
  double m = 1.0;          // -
  double rate0 = 1.0;      // 1/s
  double t_room = 293.0;   // K
  double t_melt = 1e30;    // K
  double cv = 0.0;         // J/(kg K)
  double beta = 0.9;       // Taylor-Quinney factor
  double eps_fail = 1e30;  // failure plastic strain (erosion), -
  bool thermal = false;    // use the thermal softening term and adiabatic heating
  BLUNT_HD double wave_modulus() const { return bulk + 4.0 / 3.0 * shear; }
  BLUNT_HD double bulk_modulus() const { return bulk; }
  BLUNT_HD double hourglass_modulus() const { return wave_modulus(); }
};

// State per element: equivalent plastic strain (-), alive (1, or 0 once eroded) and, only with
// adiabatic heating, the temperature (K); without it the temperature stays t_room and is not
// stored (a third less state traffic).
template <class T>
struct MaterialState<JohnsonCookParams, T> {
  static constexpr int kCount = 3;
  static constexpr int kConst = 0;
  static constexpr bool kUsesF = false;
  static constexpr bool kErodes = true;
  static constexpr int kAlive = 1;
  T v[3];
  BLUNT_HD const T& alive() const { return v[kAlive]; }
  static int count(const JohnsonCookParams& p) { return p.thermal ? 3 : 2; }
  static void initial(const JohnsonCookParams& p, const HexGeometry<double>&, double* out) {
    out[0] = 0.0;
    out[1] = 1.0;
    out[2] = p.t_room;
  }
};

// Hardening part A + B eps_p^n and its slope, with eps_p floored at 1e-30 so that the slope
// B n eps_p^(n-1) stays finite for n < 1 at eps_p = 0 (the floor adds < 1 Pa to sig_y).
template <class T>
BLUNT_HD inline void jc_hardening(const JohnsonCookParams& p, const T& eps_p, T& sig, T& slope) {
  using namespace blunt::math;
  const T e = max(eps_p, T(1e-30));
  const T en = exp(T(p.n) * log(e));  // e^n (e > 0): cheaper than pow, which handles any sign
  sig = T(p.a) + T(p.b) * en;
  slope = T(p.b * p.n) * en / e;
}

template <class T>
BLUNT_HD inline T jc_rate_factor(const JohnsonCookParams& p, const T& eps_rate) {
  using namespace blunt::math;
  if (p.c == 0.0) return T(1);  // a per-material switch, not a per-lane branch
  return T(1) + T(p.c) * log(max(eps_rate * T(1.0 / p.rate0), T(1)));
}

template <class T>
BLUNT_HD inline T jc_thermal_factor(const JohnsonCookParams& p, const T& temp) {
  using namespace blunt::math;
  if (!p.thermal) return T(1);  // a per-material switch, not a per-lane branch
  const T ts = min(max((temp - T(p.t_room)) * T(1.0 / (p.t_melt - p.t_room)), T(0)), T(1));
  return T(1) - select(ts > T(0), pow(max(ts, T(1e-300)), T(p.m)), T(0));
}

template <class T>
BLUNT_HD inline T jc_flow_stress(const JohnsonCookParams& p, const T& eps_p, const T& eps_rate,
                                 const T& temp) {
  T sig, slope;
  jc_hardening(p, eps_p, sig, slope);
  return sig * jc_rate_factor(p, eps_rate) * jc_thermal_factor(p, temp);
}

// Radial return of a trial stress (the elastic predictor R sigma R^T + dt C:D). Updates eps_p
// and temp in place and returns the corrected stress; the pressure is left to the caller's
// equation of state (here: unchanged, the trial pressure).
template <class T>
BLUNT_HD inline Sym6<T> jc_radial_return(const JohnsonCookParams& p, const Sym6<T>& sig_trial,
                                         T& eps_p, const T& eps_rate, T& temp) {
  using namespace blunt::math;
  const Sym6<T> s = deviator(sig_trial);
  const T q = sqrt(T(1.5) * ddot(s, s));
  const T rate = jc_rate_factor(p, eps_rate);
  const T therm = jc_thermal_factor(p, temp);
  const T g3(3.0 * p.shear);
  // hardening at eps_p, keeping e^n and 1/e for the series below
  const T e0 = max(eps_p, T(1e-30));
  const T inv_e0 = T(1) / e0;
  const T en0 = exp(T(p.n) * log(e0));
  const T h0 = T(p.a) + T(p.b) * en0;
  const T dh0 = T(p.b * p.n) * en0 * inv_e0;
  const auto yielding = q > h0 * rate * therm;
  // Newton on f(d) = q - 3 G d - sig_y(eps_p + d), which is convex and decreasing in d (the
  // hardening is concave for n <= 1). Start, on lanes that have yielded before (eps_p > 0), from
  // the Newton step at d = 0 (the linearised return, left of the root; for the small increments
  // of an explicit step it is already within round-off), and on fresh lanes from the perfectly
  // plastic bound (q - sig_y) / 3G, right of the root, since the slope of eps_p^n is unbounded at
  // 0: the first step lands left of it and the next ones climb monotonically.
  // At most 6 steps (round-off for the verification.md copper); the loop ends early once every
  // lane's step moves its stress by less than 1e-12 of q, the round-off of f itself (a batch-wide
  // test, no per-lane branch: idle and converged lanes keep computing). Elastic lanes start at
  // d = 0 and stay there.
  const T f0 = q - h0 * rate * therm;
  T d = max(select(eps_p > T(1e-12), f0 / (g3 + dh0 * rate * therm), f0 / g3), T(0));
  // The hardening at eps_p + d = e0 (1 + x): for x <= 1e-4 on every lane of the batch (the
  // increments of explicit steps), the binomial series of (1 + x)^n and (1 + x)^(n-1) to x^3
  // (truncation below 1e-17 relative), which needs no exp or log; else the exact power.
  const double n = p.n;
  for (int it = 0; it < 6; ++it) {
    T h, dh;
    const T x = d * inv_e0;
    if (all(x <= T(1e-4))) {
      const T pn = T(1) + T(n) * x * (T(1) + T(0.5 * (n - 1.0)) * x *
                                                  (T(1) + T((n - 2.0) / 3.0) * x));
      const T pn1 = T(1) + T(n - 1.0) * x * (T(1) + T(0.5 * (n - 2.0)) * x *
                                                        (T(1) + T((n - 3.0) / 3.0) * x));
      h = T(p.a) + T(p.b) * en0 * pn;
      dh = dh0 * pn1;
    } else {
      jc_hardening(p, eps_p + d, h, dh);
    }
    const T f = q - g3 * d - h * rate * therm;
    const T d_new = max(d + f / (g3 + dh * rate * therm), T(0));
    const T step = abs(d_new - d);
    d = d_new;
    if (all(g3 * step <= T(1e-12) * q)) break;
  }
  d = select(yielding, d, T(0));
  const T scale = T(1) - g3 * d / max(q, T(1e-30));  // why max: no 0/0 in idle lanes
  const T pr = trace(sig_trial) * T(1.0 / 3.0);
  eps_p = eps_p + d;
  if (p.thermal) {  // a per-material switch; the flow stress at the new state only for heating
    T h_new, dh_new;
    jc_hardening(p, eps_p, h_new, dh_new);
    temp = temp + T(p.beta / (p.density * p.cv)) * (h_new * rate * therm) * d;
  }
  return {pr + scale * s.xx, pr + scale * s.yy, pr + scale * s.zz,
          scale * s.xy,      scale * s.yz,      scale * s.zx};
}

// 1 where the element has reached the failure strain (erosion), else 0.
template <class T>
BLUNT_HD inline T jc_failed(const JohnsonCookParams& p, const T& eps_p) {
  using namespace blunt::math;
  return select(eps_p >= T(p.eps_fail), T(1), T(0));
}

// The hex kernel's entry: elastic predictor on the rotated stress (lambda = K - 2/3 G), radial
// return at the equivalent deviatoric strain rate sqrt(2/3 D':D'), and erosion: once eps_p
// reaches the failure strain the element is dead (alive = 0) and carries no stress.
template <class T>
BLUNT_HD inline Sym6<T> material_update(const JohnsonCookParams& p, const Sym6<T>& sig_rot,
                                        const Sym6<T>& d, const T& dt,
                                        MaterialState<JohnsonCookParams, T>& ms) {
  using namespace blunt::math;
  const T lam_tr = T(p.bulk - 2.0 / 3.0 * p.shear) * (d.xx + d.yy + d.zz);
  const T two_mu(2.0 * p.shear);
  const Sym6<T> trial{
      sig_rot.xx + dt * (lam_tr + two_mu * d.xx), sig_rot.yy + dt * (lam_tr + two_mu * d.yy),
      sig_rot.zz + dt * (lam_tr + two_mu * d.zz), sig_rot.xy + dt * (two_mu * d.xy),
      sig_rot.yz + dt * (two_mu * d.yz),          sig_rot.zx + dt * (two_mu * d.zx)};
  const Sym6<T> dd = deviator(d);
  const T eps_rate = sqrt(T(2.0 / 3.0) * ddot(dd, dd));
  T& temp = ms.v[2];
  if (!p.thermal) temp = T(p.t_room);  // not stored then (count() = 2)
  const T eps_old = ms.v[0], temp_old = temp;
  const Sym6<T> s = jc_radial_return(p, trial, ms.v[0], eps_rate, temp);
  // an eroded element keeps the plastic strain (and temperature) it failed with. Why: its lanes
  // still run the return, from zero stress, and a dead element crushed by its neighbours had
  // reached plastic strains of 2.5 to 138 in the HUByx-like case B (30 sternum-core bricks), a
  // meaningless field in the output
  const auto dead = ms.v[1] <= T(0);
  ms.v[0] = select(dead, eps_old, ms.v[0]);
  temp = select(dead, temp_old, temp);
  ms.v[1] = ms.v[1] * (T(1) - jc_failed(p, ms.v[0]));
  return ms.v[1] * s;
}

}  // namespace blunt
