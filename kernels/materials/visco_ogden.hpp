// kernels/materials/visco_ogden.hpp -- visco-hyperelastic Ogden: the Ogden deviatoric stress
// relaxed by a Prony series, the pressure elastic. The internal-organ SEBS gel of Table 2
// (surhubyx.md: alpha1 = 2, alpha2 = -2, "mu time-dependent").
//
// sigma = g_inf s_e + sum_i g_i h_i + p_e I, with s_e, p_e the deviator and the pressure of the
// Ogden stress of F (kernels/materials/ogden.hpp), g_inf = 1 - sum g_i, and the history tensors
// h_i updated by the exact-exponential recursion of kernels/materials/prony.hpp. A common
// relaxation of every Ogden term is the same as mu_k(t) = mu_k g(t): the "time-dependent mu".
// The instantaneous response (g(0) = 1) is the Ogden one, the long-term one g_inf times it.
// h_i and the previous s_e are spatial tensors: each step rotates them with the step's incremental
// rotation (Hughes-Winget, kernels/jaumann.hpp) before the recursion, like the stress of the
// rate-form materials, so that a rigid rotation leaves the relaxed stress objective.
// State: the read-only reference of F (kernels/materials/state.hpp), the previous elastic
// deviator (6) and 6 per Prony term (at most kTerms = 3).
#pragma once

#include "kernels/jaumann.hpp"
#include "kernels/materials/ogden.hpp"
#include "kernels/materials/prony.hpp"

namespace blunt {

struct ViscoOgdenParams {
  static constexpr int kTerms = 3;  // Prony terms carried in the element state
  OgdenParams ogden;
  PronyParams prony;  // prony.terms <= kTerms
  double density = 0.0;  // kg/m^3 (= ogden.density)
  BLUNT_HD double wave_modulus() const { return ogden.wave_modulus(); }
  BLUNT_HD double bulk_modulus() const { return ogden.bulk; }
  BLUNT_HD double hourglass_modulus() const { return ogden.hourglass_modulus(); }
};

template <class T>
struct MaterialState<ViscoOgdenParams, T> {
  static constexpr int kCount = kRefCount + 6 + 6 * ViscoOgdenParams::kTerms;
  static constexpr int kConst = kRefCount;
  static constexpr int kOld = kRefCount, kHist = kRefCount + 6;  // offsets
  static constexpr bool kUsesF = true;
  static constexpr bool kErodes = false;
  T v[kCount];
  static int count(const ViscoOgdenParams& p) { return kHist + 6 * p.prony.terms; }
  static void initial(const ViscoOgdenParams& p, const HexGeometry<double>& g0, double* out) {
    reference_state(g0, out);
    for (int i = kRefCount; i < count(p); ++i) out[i] = 0.0;
  }
};

template <class T>
BLUNT_HD inline Sym6<T> material_stress(const ViscoOgdenParams& p, const Mat3<T>& f,
                                        const Sym6<T>& /*sig_old*/, const Vec3<T>& w,
                                        const Sym6<T>& /*d*/, double dt,
                                        MaterialState<ViscoOgdenParams, T>& ms) {
  using MS = MaterialState<ViscoOgdenParams, T>;
  const Sym6<T> sig_e = ogden_cauchy_stress(p.ogden, f);
  const T pr = trace(sig_e) * T(1.0 / 3.0);
  const Sym6<T> s_new = deviator(sig_e);
  const Mat3<T> r = cayley_rotation(w, T(dt));
  const Sym6<T> s_old = rotate(r, load_sym(ms.v + MS::kOld));
  Sym6<T> h[ViscoOgdenParams::kTerms];
  for (int i = 0; i < p.prony.terms; ++i) h[i] = rotate(r, load_sym(ms.v + MS::kHist + 6 * i));
  Sym6<T> s = prony_update(p.prony, s_old, s_new, h, dt);
  store_sym(s_new, ms.v + MS::kOld);
  for (int i = 0; i < p.prony.terms; ++i) store_sym(h[i], ms.v + MS::kHist + 6 * i);
  s.xx = s.xx + pr;
  s.yy = s.yy + pr;
  s.zz = s.zz + pr;
  return s;
}

}  // namespace blunt
