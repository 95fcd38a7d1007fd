// kernels/math.hpp -- scalar overloads of the lane-wise math the kernels call unqualified.
//
// A kernel templated on T calls `select(mask, a, b)`, `sqrt(x)`, `min(a, b)`, `max(a, b)` and
// `abs(x)` unqualified after `using namespace blunt::math;`. For T = double these overloads are
// found; for T = xsimd::batch<double> argument-dependent lookup finds xsimd's. The scalar min/max
// follow the x86 SIMD convention (the second operand is returned when the comparison is false,
// e.g. for NaN), so a scalar lane and a SIMD lane give identical bits.
#pragma once

#include <math.h>

#include "kernels/config.hpp"

namespace blunt::math {

BLUNT_HD inline double select(bool cond, double a, double b) noexcept { return cond ? a : b; }
BLUNT_HD inline double sqrt(double x) noexcept { return ::sqrt(x); }
BLUNT_HD inline double min(double a, double b) noexcept { return a < b ? a : b; }
BLUNT_HD inline double max(double a, double b) noexcept { return a > b ? a : b; }
BLUNT_HD inline double abs(double x) noexcept { return ::fabs(x); }

}  // namespace blunt::math
