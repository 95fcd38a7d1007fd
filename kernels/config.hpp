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

// BLUNT_FORCE_INLINE: for the large element kernels, so that the caller's loads and stores fuse
// with the kernel body instead of going through stack arrays.
#if defined(__CUDACC__)
#define BLUNT_FORCE_INLINE __forceinline__
#elif defined(__GNUC__)
#define BLUNT_FORCE_INLINE inline __attribute__((always_inline))
#else
#define BLUNT_FORCE_INLINE inline
#endif
