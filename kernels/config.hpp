// kernels/config.hpp -- compile-time switches shared by every kernel.
//
// BLUNT_HD marks a function as callable from host and device code. Under nvcc it expands to
// `__host__ __device__`; for the host compiler it expands to nothing. Kernels use no standard
// library facilities that are unavailable in device code (no containers, no exceptions, no I/O).
#pragma once

#if defined(__CUDACC__)
#define BLUNT_HD __host__ __device__
#else
#define BLUNT_HD
#endif
