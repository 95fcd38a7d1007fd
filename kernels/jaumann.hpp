// kernels/jaumann.hpp -- incrementally objective integration of the Jaumann stress rate.
//
// The Jaumann rate sigma_dot - W sigma + sigma W is integrated with the Hughes-Winget (1980)
// rotation R = (I - dt/2 W)^-1 (I + dt/2 W), which is exactly orthogonal, so a rigid rotation
// leaves the stress invariants unchanged to round-off. With a = dt/2 w (w the axial vector of the
// spin W, W u = w x u) the Cayley form is
//   R = I + 2 / (1 + a.a) (A + A^2),  A u = a x u,  A^2 = a a^T - (a.a) I.
// Units: w in rad/s, dt in s, stress in Pa.
#pragma once

#include "kernels/math.hpp"
#include "kernels/tensor.hpp"

namespace blunt {

template <class T>
BLUNT_HD inline Mat3<T> cayley_rotation(const Vec3<T>& w, const T& dt) {
  const T h = T(0.5) * dt;
  const T ax = h * w.x, ay = h * w.y, az = h * w.z;
  const T aa = ax * ax + ay * ay + az * az;
  const T s = T(2) / (T(1) + aa);
  Mat3<T> r;
  r.a[0][0] = T(1) + s * (ax * ax - aa);
  r.a[1][1] = T(1) + s * (ay * ay - aa);
  r.a[2][2] = T(1) + s * (az * az - aa);
  r.a[0][1] = s * (ax * ay - az);
  r.a[1][0] = s * (ax * ay + az);
  r.a[0][2] = s * (ax * az + ay);
  r.a[2][0] = s * (ax * az - ay);
  r.a[1][2] = s * (ay * az - ax);
  r.a[2][1] = s * (ay * az + ax);
  return r;
}

// R sigma R^T for symmetric sigma.
template <class T>
BLUNT_HD inline Sym6<T> rotate(const Mat3<T>& r, const Sym6<T>& s) {
  // t = R sigma
  Mat3<T> t;
  using blunt::math::fma;
  for (int i = 0; i < 3; ++i) {
    t.a[i][0] = fma(r.a[i][2], s.zx, fma(r.a[i][1], s.xy, r.a[i][0] * s.xx));
    t.a[i][1] = fma(r.a[i][2], s.yz, fma(r.a[i][1], s.yy, r.a[i][0] * s.xy));
    t.a[i][2] = fma(r.a[i][2], s.zz, fma(r.a[i][1], s.yz, r.a[i][0] * s.zx));
  }
  auto tr = [&](int i, int j) {
    return fma(t.a[i][2], r.a[j][2], fma(t.a[i][1], r.a[j][1], t.a[i][0] * r.a[j][0]));
  };
  return {tr(0, 0), tr(1, 1), tr(2, 2), tr(0, 1), tr(1, 2), tr(2, 0)};
}

template <class T>
BLUNT_HD inline Sym6<T> jaumann_rotate(const Sym6<T>& sig, const Vec3<T>& w, const T& dt) {
  return rotate(cayley_rotation(w, dt), sig);
}

}  // namespace blunt
