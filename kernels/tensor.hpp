// kernels/tensor.hpp -- small fixed-size vectors and tensors on a lane type T.
//
// T is `double` (one element) or `xsimd::batch<double>` (one element per lane). Everything is an
// aggregate of T with inline free functions, so the same code compiles for host SIMD and device.
// Symmetric tensors use Voigt order (xx, yy, zz, xy, yz, zx) with tensor (not engineering)
// shear components.
#pragma once

#include "kernels/config.hpp"
#include "kernels/math.hpp"

namespace blunt {

template <class T>
struct Vec3 {
  T x, y, z;
};

template <class T>
struct Sym6 {
  T xx, yy, zz, xy, yz, zx;
};

// General 3x3 tensor, row-major: a[i][j].
template <class T>
struct Mat3 {
  T a[3][3];
};

template <class T>
BLUNT_HD inline Vec3<T> operator+(const Vec3<T>& u, const Vec3<T>& v) {
  return {u.x + v.x, u.y + v.y, u.z + v.z};
}
template <class T>
BLUNT_HD inline Vec3<T> operator-(const Vec3<T>& u, const Vec3<T>& v) {
  return {u.x - v.x, u.y - v.y, u.z - v.z};
}
template <class T>
BLUNT_HD inline Vec3<T> operator*(const T& s, const Vec3<T>& v) {
  return {s * v.x, s * v.y, s * v.z};
}
// The products below use explicit fma (kernels/math.hpp): fewer instructions, and the same
// rounding in scalar and SIMD lanes because contraction is never left to the compiler.
template <class T>
BLUNT_HD inline T dot(const Vec3<T>& u, const Vec3<T>& v) {
  using blunt::math::fma;
  return fma(u.z, v.z, fma(u.y, v.y, u.x * v.x));
}
template <class T>
BLUNT_HD inline Vec3<T> cross(const Vec3<T>& u, const Vec3<T>& v) {
  using blunt::math::fma;
  return {fma(u.y, v.z, -(u.z * v.y)), fma(u.z, v.x, -(u.x * v.z)), fma(u.x, v.y, -(u.y * v.x))};
}

template <class T>
BLUNT_HD inline Sym6<T> operator+(const Sym6<T>& a, const Sym6<T>& b) {
  return {a.xx + b.xx, a.yy + b.yy, a.zz + b.zz, a.xy + b.xy, a.yz + b.yz, a.zx + b.zx};
}
template <class T>
BLUNT_HD inline Sym6<T> operator-(const Sym6<T>& a, const Sym6<T>& b) {
  return {a.xx - b.xx, a.yy - b.yy, a.zz - b.zz, a.xy - b.xy, a.yz - b.yz, a.zx - b.zx};
}
template <class T>
BLUNT_HD inline Sym6<T> operator*(const T& s, const Sym6<T>& a) {
  return {s * a.xx, s * a.yy, s * a.zz, s * a.xy, s * a.yz, s * a.zx};
}
template <class T>
BLUNT_HD inline T trace(const Sym6<T>& a) {
  return a.xx + a.yy + a.zz;
}
// Double contraction a : b.
template <class T>
BLUNT_HD inline T ddot(const Sym6<T>& a, const Sym6<T>& b) {
  using blunt::math::fma;
  const T shear = fma(a.zx, b.zx, fma(a.yz, b.yz, a.xy * b.xy));
  return fma(T(2), shear, fma(a.zz, b.zz, fma(a.yy, b.yy, a.xx * b.xx)));
}
// A symmetric tensor from, or into, 6 consecutive values in Voigt order (xx yy zz xy yz zx).
template <class T>
BLUNT_HD inline Sym6<T> load_sym(const T* v) {
  return {v[0], v[1], v[2], v[3], v[4], v[5]};
}
template <class T>
BLUNT_HD inline void store_sym(const Sym6<T>& s, T* v) {
  v[0] = s.xx;
  v[1] = s.yy;
  v[2] = s.zz;
  v[3] = s.xy;
  v[4] = s.yz;
  v[5] = s.zx;
}
template <class T>
BLUNT_HD inline Sym6<T> deviator(const Sym6<T>& a) {
  const T p = trace(a) * T(1.0 / 3.0);
  return {a.xx - p, a.yy - p, a.zz - p, a.xy, a.yz, a.zx};
}
// Von Mises equivalent stress sqrt(3/2 s:s).
template <class T>
BLUNT_HD inline T von_mises_sq(const Sym6<T>& a) {
  const Sym6<T> s = deviator(a);
  return T(1.5) * ddot(s, s);
}
// Symmetric tensor times vector.
template <class T>
BLUNT_HD inline Vec3<T> mul(const Sym6<T>& a, const Vec3<T>& v) {
  using blunt::math::fma;
  return {fma(a.zx, v.z, fma(a.xy, v.y, a.xx * v.x)), fma(a.yz, v.z, fma(a.yy, v.y, a.xy * v.x)),
          fma(a.zz, v.z, fma(a.yz, v.y, a.zx * v.x))};
}
// General tensor times vector.
template <class T>
BLUNT_HD inline Vec3<T> mul(const Mat3<T>& m, const Vec3<T>& v) {
  using blunt::math::fma;
  return {fma(m.a[0][2], v.z, fma(m.a[0][1], v.y, m.a[0][0] * v.x)),
          fma(m.a[1][2], v.z, fma(m.a[1][1], v.y, m.a[1][0] * v.x)),
          fma(m.a[2][2], v.z, fma(m.a[2][1], v.y, m.a[2][0] * v.x))};
}
template <class T>
BLUNT_HD inline Sym6<T> sym(const Mat3<T>& m) {
  const T h(0.5);
  return {m.a[0][0],
          m.a[1][1],
          m.a[2][2],
          h * (m.a[0][1] + m.a[1][0]),
          h * (m.a[1][2] + m.a[2][1]),
          h * (m.a[2][0] + m.a[0][2])};
}
// Axial vector w of the skew part W = (m - m^T)/2, such that W u = w x u.
template <class T>
BLUNT_HD inline Vec3<T> skew_axial(const Mat3<T>& m) {
  const T h(0.5);
  return {h * (m.a[2][1] - m.a[1][2]), h * (m.a[0][2] - m.a[2][0]), h * (m.a[1][0] - m.a[0][1])};
}

}  // namespace blunt
