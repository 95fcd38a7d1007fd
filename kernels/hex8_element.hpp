// kernels/hex8_element.hpp -- the complete one-point hexahedron update of one element (or one
// element per SIMD lane): kinematics, objective stress update, bulk viscosity, hourglass control,
// energies, corner forces and the element time step.
//
// Inputs: nodal positions x_n (m) and velocities v_{n-1/2} (m/s) of the 8 corners, the element
// mass (kg), dt = t_n - t_{n-1} (s) over which v_{n-1/2} acts, and for the physical hourglass
// form the corners' initial positions x0 (m). Outputs: corner forces f_a (N) that the nodal
// assembly sums, the exact volume (m^3) and the stable time step (s).
// Order of operations:
//   1. geometry modes, exact volume V, gradient modes D_k            (kernels/hex8.hpp)
//   2. L = 1/V sum ev_k (x) D_k, D = sym L, w = axial(skew L)
//   3. sigma_n = R sigma_{n-1} R^T + material increment               (kernels/jaumann.hpp)
//      or, for hyperelastic materials, sigma_n = sigma(F) with the total-Lagrangian
//      F = 1/V0 sum e_k (x) D0_k and forces P D0_k          (kernels/materials/state.hpp)
//   4. bulk viscosity q, characteristic length l = V / A_max, c = sqrt(M / rho), rho = m / V
//   5. hourglass velocities and generalised forces                    (kernels/hourglass.hpp)
//      (physical form: total, from the initial geometry; its forces act through the initial
//      hourglass vectors, -Qp on the modes and +Mh0 D0_k; e_hg is its stored energy)
//   6. e_int += dt V (1/2 (sigma_{n-1} + sigma_n) : D - q trD),  e_hg += dt Qh . q     (J)
//   7. corner forces f_a = -sum_k Gamma_ka (sigma_n - q I - Mh) D_k - sum_alpha Gamma_alpha,a Qh
//   8. dt_e = l / (Q + sqrt(Q^2 + c^2))                               (kernels/bulk_viscosity.hpp)
// Degenerate lanes (V <= 0 or NaN) compute with V replaced by 1 so that no division faults; the
// caller flags them from the returned volume and time step.
#pragma once

#include "kernels/bulk_viscosity.hpp"
#include "kernels/hex8.hpp"
#include "kernels/hourglass.hpp"
#include "kernels/jaumann.hpp"
#include "kernels/materials/elastic.hpp"
#include "kernels/materials/johnson_cook.hpp"
#include "kernels/materials/ogden.hpp"
#include "kernels/materials/state.hpp"
#include "kernels/materials/visco_ogden.hpp"

namespace blunt {

struct HexControl {
  double dt = 0.0;  // s, time since the previous force evaluation
  BulkViscosity bulk;
  HourglassParams hourglass;
  double dt_factor = 1.0;  // time_step_factor() of the material (kernels/bulk_viscosity.hpp)
};

template <class T>
struct HexState {
  Sym6<T> sig;     // Cauchy stress, Pa
  Vec3<T> hgs[4];  // stiffness-form hourglass forces, N
  T e_int;         // internal energy, J
  T e_hg;          // hourglass energy, J
};

template <class T>
struct HexOutput {
  T fx[8], fy[8], fz[8];  // corner forces, N
  T volume;               // m^3
  T dt;                   // stable time step estimate, s
};

// kPhys: the group uses the physical hourglass form (compiled apart, why: its temporaries made
// the other forms' pass 6 % slower when it was a run-time branch); hex8_update below chooses.
template <bool kPhys, class T, class MatParams>
BLUNT_HD BLUNT_FORCE_INLINE void hex8_update_form(const T* x, const T* y, const T* z, const T* vx,
                                             const T* vy, const T* vz, const T& mass,
                                             const MatParams& mat, const HexControl& ctl,
                                             HexState<T>& st, MaterialState<MatParams, T>& ms,
                                             HexOutput<T>& out, const T* x0 = nullptr,
                                             const T* y0 = nullptr, const T* z0 = nullptr) {
  using namespace blunt::math;
  HexGeometry<T> g;
  hex_geometry(x, y, z, g);
  // why here: the positions are not needed after this, which shortens their live range
  const T amax_sq = hex_max_face_area_sq(x, y, z);
  const T vol = g.volume;
  const T vol_s = select(vol > T(0), vol, T(1));  // why: no 0/0 in degenerate lanes
  const T inv_v = T(1) / vol_s;

  Vec3<T> ev[8];
  {
    T ex[8], ey[8], ez[8];
    hex_modes(vx, ex);
    hex_modes(vy, ey);
    hex_modes(vz, ez);
    for (int k = 0; k < 8; ++k) ev[k] = Vec3<T>{ex[k], ey[k], ez[k]};
  }
  Mat3<T> l = hex_velocity_gradient_v(g, ev);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) l.a[i][j] = l.a[i][j] * inv_v;
  const Sym6<T> d = sym(l);
  const Vec3<T> w = skew_axial(l);
  const T dt(ctl.dt);

  // 3. stress: rate-form materials integrate the rotated stress; hyperelastic ones evaluate it
  // from the deformation gradient at the centre (kernels/materials/state.hpp)
  constexpr bool kUsesF = MaterialState<MatParams, T>::kUsesF;
  const Sym6<T> sig_old = st.sig;
  Sym6<T> sig_new;
  Mat3<T> cof;  // F-based materials: cof(F), for the first Piola-Kirchhoff stress sigma cof(F)
  T vol0;       // and V0 = m / rho0
  if constexpr (kUsesF) {
    vol0 = mass * T(1.0 / mat.density);
    const Mat3<T> fdef = reference_gradient(g.e, ms.v);
    sig_new = material_stress(mat, fdef, sig_old, w, d, ctl.dt, ms);
    cof = cofactor(fdef);
  } else {
    sig_new = material_update(mat, jaumann_rotate(sig_old, w, dt), d, dt, ms);
  }
  st.sig = sig_new;

  // 4. bulk viscosity, length, wave speed
  const T tr_d = d.xx + d.yy + d.zz;
  const T rho = mass * inv_v;
  const T mod(mat.wave_modulus());
  const T c = sqrt(mod / rho);
  const T len = vol_s / sqrt(select(amax_sq > T(0), amax_sq, T(1)));
  T q = bulk_viscosity_pressure(ctl.bulk, rho, len, c, tr_d);

  // 5. hourglass. The physical form (kernels/hourglass.hpp), total and hyperelastic: its forces
  // qp act through the initial geometry (mh0 on D0_k below), its energy is the stored one (no
  // state). The Flanagan-Belytschko forms: qh, scaled by the material's hourglass modulus (the
  // wave modulus, or 3 mu0 for near-incompressible hyperelastic parts: kernels/materials/
  // ogden.hpp), through the current geometry.
  Vec3<T> qh[4];
  T p_hg(0);
  HexGeometry<T> g0;
  Vec3<T> qp[4], up[4];
  T w_phys(0);
  if constexpr (kPhys) {
    if (x0 != nullptr)
      hex_geometry(x0, y0, z0, g0);
    else
      g0 = g;  // (no initial positions given: the current shape is the reference)
    physical_hourglass_forces(g0, g, physical_hourglass_moduli(mat), ctl.hourglass.kappa_phys, qp,
                              up, w_phys);
  } else {
    const T bb = hex_gradient_norm_sq(g);
    const T mod_hg(mat.hourglass_modulus());
    // the viscous coefficient only where the form has one (why: its square roots, and the
    // division of a hyperelastic part's c_hg, cost a batch of the stiffness form for nothing;
    // the branch is uniform over a group)
    T c_v(0);
    if (ctl.hourglass.kappa_visc != 0.0) {
      const T c_hg = mat.hourglass_modulus() == mat.wave_modulus() ? c : sqrt(mod_hg / rho);
      c_v = T(0.25 * ctl.hourglass.kappa_visc) * rho * c_hg * sqrt(bb * T(1.0 / 1.5));
    }
    const T c_s = T(ctl.hourglass.kappa_stiff / 8.0) * mod_hg * bb * inv_v;
    Vec3<T> qv[4];
    hourglass_velocities(g, ev, l, qv);
    for (int a = 0; a < 4; ++a) {
      const Vec3<T> hgs_old = st.hgs[a];
      st.hgs[a] = hgs_old + (c_s * dt) * qv[a];
      qh[a] = c_v * qv[a] + st.hgs[a];
      // why the mean of old and new: the stored energy of the stiffness form is then exact
      // (trapezoid rule), without a bias of 1/2 c_s (dt q)^2 per cycle
      p_hg = p_hg + dot(c_v * qv[a] + T(0.5) * (hgs_old + st.hgs[a]), qv[a]);
    }
  }

  // eroded elements (materials with erosion only; compiled out otherwise): no hourglass force,
  // no further energy, no time-step limit
  if constexpr (MaterialState<MatParams, T>::kErodes) {
    const T alive = ms.alive();
    for (int a = 0; a < 4; ++a) {
      if constexpr (kPhys)
        qp[a] = alive * qp[a];
      else
        qh[a] = alive * qh[a];
    }
    p_hg = alive * p_hg;
    q = alive * q;
  }

  // 6. energies (F-based: the stress power V0 P : dF/dt of the total-Lagrangian form)
  const Sym6<T> sig_mid = T(0.5) * (sig_old + sig_new);
  if constexpr (kUsesF) {
    const Mat3<T> p_mid = sym_times(sig_mid, cof);
    const Mat3<T> f_rate = reference_gradient(ev, ms.v);
    T pw(0);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) pw = fma(p_mid.a[i][j], f_rate.a[i][j], pw);
    st.e_int = st.e_int + dt * (vol0 * pw - vol * q * tr_d);
  } else {
    st.e_int = st.e_int + dt * vol * (ddot(sig_mid, d) - q * tr_d);
  }
  if constexpr (kPhys) {
    // the stored energy; an eroded element keeps its last
    if constexpr (MaterialState<MatParams, T>::kErodes)
      st.e_hg = select(ms.alive() > T(0), w_phys, st.e_hg);
    else
      st.e_hg = w_phys;
  } else {
    st.e_hg = st.e_hg + dt * p_hg;
  }

  // 7. corner forces: P = sigma - q I - Mh (general 3x3), F_k = -P D_k, F_alpha -= Qh_alpha;
  // F-based materials: P = -q I - Mh on D_k, and the stress through F_k -= (sigma cof F) D0_k
  const Sym6<T> sig_f = kUsesF ? Sym6<T>{T(0), T(0), T(0), T(0), T(0), T(0)} : sig_new;
  Mat3<T> p;
  p.a[0][0] = sig_f.xx - q;
  p.a[1][1] = sig_f.yy - q;
  p.a[2][2] = sig_f.zz - q;
  p.a[0][1] = sig_f.xy;
  p.a[1][0] = sig_f.xy;
  p.a[1][2] = sig_f.yz;
  p.a[2][1] = sig_f.yz;
  p.a[0][2] = sig_f.zx;
  p.a[2][0] = sig_f.zx;
  if constexpr (!kPhys)
    for (int a = 0; a < 4; ++a) {
      const T qa[3] = {qh[a].x * inv_v, qh[a].y * inv_v, qh[a].z * inv_v};
      const T ea[3] = {g.e[4 + a].x, g.e[4 + a].y, g.e[4 + a].z};
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) p.a[i][j] = fma(-qa[i], ea[j], p.a[i][j]);
    }
  T fkx[8], fky[8], fkz[8];
  fkx[0] = T(0);
  fky[0] = T(0);
  fkz[0] = T(0);
  fkx[7] = T(0);
  fky[7] = T(0);
  fkz[7] = T(0);
  for (int k = 1; k <= 6; ++k) {
    const Vec3<T> pk = mul(p, g.d[k]);
    fkx[k] = -pk.x;
    fky[k] = -pk.y;
    fkz[k] = -pk.z;
  }
  if constexpr (kUsesF) {
    Mat3<T> pk1 = sym_times(sig_new, cof);  // V0 P, so that V0 P d0_k = P D0_k
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) pk1.a[i][j] = pk1.a[i][j] * vol0;
    for (int k = 1; k <= 6; ++k) {
      const T* d0 = ms.v + 3 * (k - 1);
      const Vec3<T> pk = mul(pk1, Vec3<T>{d0[0], d0[1], d0[2]});
      fkx[k] = fkx[k] - pk.x;
      fky[k] = fky[k] - pk.y;
      fkz[k] = fkz[k] - pk.z;
    }
  }
  if constexpr (!kPhys) {
    for (int a = 0; a < 4; ++a) {
      fkx[4 + a] = fkx[4 + a] - qh[a].x;
      fky[4 + a] = fky[4 + a] - qh[a].y;
      fkz[4 + a] = fkz[4 + a] - qh[a].z;
    }
  } else {  // -Qp on the hourglass modes, +Mh0 D0_k (kernels/hourglass.hpp)
    const T inv_v0 = T(1) / select(g0.volume > T(0), g0.volume, T(1));
    Mat3<T> mh0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) mh0.a[i][j] = T(0);
    for (int a = 0; a < 4; ++a) {
      const T qa[3] = {qp[a].x * inv_v0, qp[a].y * inv_v0, qp[a].z * inv_v0};
      const T ea[3] = {g0.e[4 + a].x + up[a].x, g0.e[4 + a].y + up[a].y, g0.e[4 + a].z + up[a].z};
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) mh0.a[i][j] = fma(qa[i], ea[j], mh0.a[i][j]);
    }
    for (int k = 1; k <= 6; ++k) {
      const Vec3<T> mk = mul(mh0, g0.d[k]);
      fkx[k] = fkx[k] + mk.x;
      fky[k] = fky[k] + mk.y;
      fkz[k] = fkz[k] + mk.z;
    }
    for (int a = 0; a < 4; ++a) {
      fkx[4 + a] = fkx[4 + a] - qp[a].x;
      fky[4 + a] = fky[4 + a] - qp[a].y;
      fkz[4 + a] = fkz[4 + a] - qp[a].z;
    }
  }
  hex_unmodes(fkx, out.fx);
  hex_unmodes(fky, out.fy);
  hex_unmodes(fkz, out.fz);

  // 8. time step
  out.volume = vol;
  out.dt = T(ctl.dt_factor) * courant_time_step(ctl.bulk, len, c, tr_d);
  if constexpr (MaterialState<MatParams, T>::kErodes) {
    const T alive = ms.alive();
    for (int a = 0; a < 8; ++a) {
      out.fx[a] = alive * out.fx[a];
      out.fy[a] = alive * out.fy[a];
      out.fz[a] = alive * out.fz[a];
    }
    out.dt = select(alive > T(0), out.dt, T(1e30));
    out.volume = select(alive > T(0), out.volume, T(1));  // why: a dead element may invert freely
  }
}

// The update with the hourglass form of ctl (x0, y0, z0: the initial positions, needed by the
// physical form; without them it takes the current shape as the initial one).
template <class T, class MatParams>
BLUNT_HD inline void hex8_update(const T* x, const T* y, const T* z, const T* vx, const T* vy,
                                 const T* vz, const T& mass, const MatParams& mat,
                                 const HexControl& ctl, HexState<T>& st,
                                 MaterialState<MatParams, T>& ms, HexOutput<T>& out,
                                 const T* x0 = nullptr, const T* y0 = nullptr,
                                 const T* z0 = nullptr) {
  if (ctl.hourglass.kappa_phys != 0.0)
    hex8_update_form<true>(x, y, z, vx, vy, vz, mass, mat, ctl, st, ms, out, x0, y0, z0);
  else
    hex8_update_form<false>(x, y, z, vx, vy, vz, mass, mat, ctl, st, ms, out, x0, y0, z0);
}

}  // namespace blunt
