// engine/simd.hpp -- the lane types the passes instantiate kernels with, and their memory ops.
//
// Kernels never include xsimd; passes do, through this header. `Batch` is xsimd's default batch
// of doubles for the compile flags (AVX-512: 8 lanes, AVX2: 4, SSE2: 2). With BLUNT_ENABLE_SIMD
// off the batch path is compiled out and every element takes the scalar path.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "kernels/math.hpp"

#if BLUNT_ENABLE_SIMD
#include <xsimd/xsimd.hpp>
#if defined(__AVX512F__) || defined(__AVX2__)
#include <immintrin.h>
#endif
#endif

#if BLUNT_ENABLE_SIMD && defined(__AVX512F__)
// xsimd 8.1 has no fused multiply-add for its AVX-512 targets: its generic fallback computes
// x * y + z with two roundings, while the scalar lanes (kernels/math.hpp) fuse on FMA hardware.
// This overload, found by argument-dependent lookup and more specialised than xsimd's template,
// makes the AVX-512 lanes fuse too, so scalar and SIMD round identically.
namespace xsimd {
template <class A, class = std::enable_if_t<std::is_base_of_v<avx512f, A>>>
inline batch<double, A> fma(const batch<double, A>& x, const batch<double, A>& y,
                            const batch<double, A>& z) noexcept {
  return _mm512_fmadd_pd(x, y, z);
}
}  // namespace xsimd
#endif

namespace blunt::simd {

#if BLUNT_ENABLE_SIMD && defined(__AVX512F__)
// The 8 x 8 transpose of the rows r0..r7 into out[0..7] (the columns), 24 shuffles; its own
// inverse. Why: 8 records of 8 doubles loaded with one aligned load each and transposed cost
// about a third of the 8 gathers they replace (a zmm gather is ~8 cycles on these cores).
inline __attribute__((always_inline)) void transpose8x8(const __m512d r0, const __m512d r1,
                                                       const __m512d r2, const __m512d r3,
                                                       const __m512d r4, const __m512d r5,
                                                       const __m512d r6, const __m512d r7,
                                                       __m512d* out) {
  // pairs of records: t0 = (r0[0] r1[0] | r0[2] r1[2] | r0[4] r1[4] | r0[6] r1[6]), t1 the odd
  // fields
  const __m512d t0 = _mm512_unpacklo_pd(r0, r1), t1 = _mm512_unpackhi_pd(r0, r1);
  const __m512d t2 = _mm512_unpacklo_pd(r2, r3), t3 = _mm512_unpackhi_pd(r2, r3);
  const __m512d t4 = _mm512_unpacklo_pd(r4, r5), t5 = _mm512_unpackhi_pd(r4, r5);
  const __m512d t6 = _mm512_unpacklo_pd(r6, r7), t7 = _mm512_unpackhi_pd(r6, r7);
  // quads: u0 = (fields 0 of r0..r3 | fields 4 of r0..r3) in 128-bit lanes 0,2 | 1,3 order
  const __m512d u0 = _mm512_shuffle_f64x2(t0, t2, 0x88), u1 = _mm512_shuffle_f64x2(t0, t2, 0xDD);
  const __m512d u2 = _mm512_shuffle_f64x2(t1, t3, 0x88), u3 = _mm512_shuffle_f64x2(t1, t3, 0xDD);
  const __m512d u4 = _mm512_shuffle_f64x2(t4, t6, 0x88), u5 = _mm512_shuffle_f64x2(t4, t6, 0xDD);
  const __m512d u6 = _mm512_shuffle_f64x2(t5, t7, 0x88), u7 = _mm512_shuffle_f64x2(t5, t7, 0xDD);
  out[0] = _mm512_shuffle_f64x2(u0, u4, 0x88);
  out[4] = _mm512_shuffle_f64x2(u0, u4, 0xDD);
  out[2] = _mm512_shuffle_f64x2(u1, u5, 0x88);
  out[6] = _mm512_shuffle_f64x2(u1, u5, 0xDD);
  out[1] = _mm512_shuffle_f64x2(u2, u6, 0x88);
  out[5] = _mm512_shuffle_f64x2(u2, u6, 0xDD);
  out[3] = _mm512_shuffle_f64x2(u3, u7, 0x88);
  out[7] = _mm512_shuffle_f64x2(u3, u7, 0xDD);
}
#endif

#if BLUNT_ENABLE_SIMD
using Batch = xsimd::batch<double>;
inline constexpr std::size_t kLanes = Batch::size;
#else
using Batch = double;
inline constexpr std::size_t kLanes = 1;
#endif

template <class T>
inline constexpr std::size_t lanes_v = 1;
#if BLUNT_ENABLE_SIMD
template <>
inline constexpr std::size_t lanes_v<Batch> = kLanes;
#endif

// load/store of kLanes consecutive values (aligned when the index is a multiple of the width)
inline double load(const double* p) { return *p; }
inline void store(double* p, double v) { *p = v; }
inline double gather(const double* base, const std::int32_t* idx) { return base[*idx]; }
inline bool any(bool b) { return b; }

#if BLUNT_ENABLE_SIMD
template <class T>
inline T load_as(const double* p);
template <>
inline double load_as<double>(const double* p) {
  return *p;
}
template <>
inline Batch load_as<Batch>(const double* p) {
  return Batch::load_aligned(p);
}
inline void store(double* p, const Batch& v) { v.store_aligned(p); }
inline Batch gather_batch(const double* base, const std::int32_t* idx) {
#if defined(__AVX512F__)
  static_assert(kLanes == 8);
  const __m256i vi = _mm256_load_si256(reinterpret_cast<const __m256i*>(idx));
  return Batch(_mm512_i32gather_pd(vi, base, 8));
#elif defined(__AVX2__)
  static_assert(kLanes == 4);
  const __m128i vi = _mm_load_si128(reinterpret_cast<const __m128i*>(idx));
  return Batch(_mm256_i32gather_pd(base, vi, 8));
#else
  alignas(64) double tmp[kLanes];
  for (std::size_t l = 0; l < kLanes; ++l) tmp[l] = base[idx[l]];
  return Batch::load_aligned(tmp);
#endif
}
template <class T>
inline T gather_as(const double* base, const std::int32_t* idx);
template <>
inline double gather_as<double>(const double* base, const std::int32_t* idx) {
  return base[*idx];
}
template <>
inline Batch gather_as<Batch>(const double* base, const std::int32_t* idx) {
  return gather_batch(base, idx);
}
inline bool any(const xsimd::batch_bool<double>& b) { return xsimd::any(b); }
#else
template <class T>
inline T load_as(const double* p) {
  return *p;
}
template <class T>
inline T gather_as(const double* base, const std::int32_t* idx) {
  return base[*idx];
}
#endif

}  // namespace blunt::simd
