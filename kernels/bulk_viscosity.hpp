// kernels/bulk_viscosity.hpp -- linear + quadratic artificial bulk viscosity and the element
// CFL time step.
//
// Symbols: rho density (kg/m^3), l characteristic length (m), c dilatational wave speed (m/s),
// trD = tr(D) volumetric strain rate (1/s), c_quad, c_lin dimensionless coefficients
// (defaults 1.5 and 0.06, the values of Hallquist's LS-DYNA Theory Manual, Sec. 18).
//   q = rho l (c_quad l trD^2 - c_lin c trD)   when trD < 0, else 0       (Pa, a pressure)
//   dt = l / (Q + sqrt(Q^2 + c^2)),  Q = c_lin c + c_quad l |min(trD, 0)|  (s)
// Without viscosity dt reduces to the Courant limit l / c.
#pragma once

#include "kernels/math.hpp"

namespace blunt {

struct BulkViscosity {
  double c_quad = 1.5;
  double c_lin = 0.06;
};

template <class T>
BLUNT_HD inline T bulk_viscosity_pressure(const BulkViscosity& bv, const T& rho, const T& l,
                                          const T& c, const T& tr_d) {
  using namespace blunt::math;
  const T q = rho * l * (T(bv.c_quad) * l * tr_d * tr_d - T(bv.c_lin) * c * tr_d);
  return select(tr_d < T(0), q, T(0));
}

template <class T>
BLUNT_HD inline T courant_time_step(const BulkViscosity& bv, const T& l, const T& c,
                                    const T& tr_d) {
  using namespace blunt::math;
  const T comp = min(tr_d, T(0));
  const T qq = T(bv.c_lin) * c - T(bv.c_quad) * l * comp;
  return l / (qq + sqrt(qq * qq + c * c));
}

}  // namespace blunt
