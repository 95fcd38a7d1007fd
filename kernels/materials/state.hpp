// kernels/materials/state.hpp -- the per-element material state beyond the stress.
//
// MaterialState<Params, T> holds kCount lane values (stored by the engine as kCount arrays per
// group) and says whether the material erodes (kErodes: then alive() is 1 for a live element and
// 0 for an eroded one). The primary template is the stateless material (linear elastic); each
// material header specialises it.
#pragma once

#include "kernels/config.hpp"

namespace blunt {

template <class Params, class T>
struct MaterialState {
  static constexpr int kCount = 0;
  static constexpr bool kErodes = false;
  static void initial(const Params&, double*) {}
};

}  // namespace blunt
