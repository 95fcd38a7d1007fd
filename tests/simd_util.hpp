// tests/simd_util.hpp -- lane access for the scalar == SIMD tests (engine/simd.hpp's Batch).
#pragma once

#include <cstddef>

#include "engine/simd.hpp"

namespace blunt::test {

// Lane l of a batch (the value itself without SIMD).
inline double lane(const simd::Batch& b, std::size_t l) {
#if BLUNT_ENABLE_SIMD
  return b.get(l);
#else
  (void)l;
  return b;
#endif
}

// A batch of kLanes consecutive values.
inline simd::Batch from_lanes(const double* v) {
#if BLUNT_ENABLE_SIMD
  return simd::Batch::load_unaligned(v);
#else
  return v[0];
#endif
}

}  // namespace blunt::test
