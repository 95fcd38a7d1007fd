// kernels/math.hpp -- scalar overloads of the lane-wise math the kernels call unqualified.
//
// A kernel templated on T calls `select(mask, a, b)`, `sqrt(x)`, `min(a, b)`, `max(a, b)` and
// `abs(x)` and `fma(a, b, c)` unqualified after `using namespace blunt::math;`. For T = double
// these overloads are found; for T = xsimd::batch<double> argument-dependent lookup finds xsimd's.
// The scalar min/max follow the x86 SIMD convention (the second operand is returned when the
// comparison is false, e.g. for NaN), so a scalar lane and a SIMD lane give identical bits.
#pragma once

#include <math.h>

#include "kernels/config.hpp"

namespace blunt::math {

BLUNT_HD inline double select(bool cond, double a, double b) noexcept { return cond ? a : b; }
BLUNT_HD inline double sqrt(double x) noexcept { return ::sqrt(x); }
BLUNT_HD inline double min(double a, double b) noexcept { return a < b ? a : b; }
BLUNT_HD inline double max(double a, double b) noexcept { return a > b ? a : b; }
BLUNT_HD inline double abs(double x) noexcept { return ::fabs(x); }
// Transcendental functions: the scalar lanes use the C library, the SIMD lanes xsimd's own
// implementations; the two agree to about 1 ulp (not bit for bit), which the material tests
// allow for.
BLUNT_HD inline double log(double x) noexcept { return ::log(x); }
BLUNT_HD inline double exp(double x) noexcept { return ::exp(x); }
BLUNT_HD inline double pow(double x, double y) noexcept { return ::pow(x, y); }
BLUNT_HD inline double acos(double x) noexcept { return ::acos(x); }
BLUNT_HD inline double cos(double x) noexcept { return ::cos(x); }
// true when every lane holds (for T = xsimd::batch<double> ADL finds xsimd::all); a kernel may
// end an iteration early only on this batch-wide test, never branch per lane
BLUNT_HD inline bool all(bool b) noexcept { return b; }
// true when some lane holds (xsimd::any for batches, likewise)
BLUNT_HD inline bool any(bool b) noexcept { return b; }
// a * b + c, fused where the target has FMA (as xsimd's batch fma is), unfused otherwise, so that
// scalar and SIMD lanes round identically on every target.
BLUNT_HD inline double fma(double a, double b, double c) noexcept {
#if defined(__CUDA_ARCH__) || defined(__FMA__)
  return ::fma(a, b, c);
#else
  return a * b + c;
#endif
}

}  // namespace blunt::math
