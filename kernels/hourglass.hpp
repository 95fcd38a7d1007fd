// kernels/hourglass.hpp -- Flanagan-Belytschko hourglass control for the one-point hexahedron.
//
// Hourglass shape vectors (Flanagan & Belytschko 1981, Sec. 4, "gamma"):
//   gamma_alpha,a = Gamma_alpha,a - 1/V (e_alpha . B_a),   alpha = 4..7 (xi eta, eta zeta,
//   zeta xi, xi eta zeta), which are orthogonal to every linear field: sum_a gamma_alpha,a x_a = 0
//   and sum_a gamma_alpha,a = 0. In mode form the hourglass velocities are
//   q_alpha = sum_a gamma_alpha,a v_a = ev_alpha - L e_alpha                     (m/s)
// and a generalised hourglass force Qh_alpha (N) gives the nodal forces
//   f_a = -sum_alpha Qh_alpha gamma_alpha,a
//       = -sum_alpha Gamma_alpha,a Qh_alpha + Mh B_a,  Mh = 1/V sum_alpha Qh_alpha (x) e_alpha.
// Two forms, with a coefficient per part (kappa_v, kappa_s, dimensionless, typically 0.01-0.15):
//   viscous:    Qh = c_v q,                   c_v = kappa_v rho c sqrt(B:B / 1.5) / 4     (N s/m)
//   stiffness:  Qh = Qs, Qs += c_s dt q,      c_s = kappa_s M (B:B) / (8 V)              (N/m)
// sqrt(B:B/1.5) equals V^(2/3) for a cube, so c_v matches the usual rho c V^(2/3) / 4 scaling
// while needing only a correctly rounded sqrt (identical bits in scalar and SIMD lanes).
// The hourglass power dissipated or stored is P_hg = sum_alpha Qh_alpha . q_alpha (W).
// The stiffness form accumulates Qs in the global frame (no corotation), as in the original
// paper's rate form; adequate for the small rotations of elastic hourglass modes.
#pragma once

#include "kernels/hex8.hpp"

namespace blunt {

struct HourglassParams {
  double kappa_visc = 0.0;   // viscous form coefficient
  double kappa_stiff = 0.0;  // stiffness form coefficient
};

// Hourglass velocities q_alpha (index 0..3 for alpha = 4..7) from velocity modes ev and L.
template <class T>
BLUNT_HD inline void hourglass_velocities(const HexGeometry<T>& g, const Vec3<T>* ev,
                                          const Mat3<T>& l, Vec3<T>* q) {
  for (int a = 0; a < 4; ++a) q[a] = ev[4 + a] - mul(l, g.e[4 + a]);
}

}  // namespace blunt
