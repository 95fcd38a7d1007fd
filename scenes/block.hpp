// scenes/block.hpp -- structured hexahedral blocks, the test specimens of the solver core.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "engine/model.hpp"

namespace blunt {

// Adds an nx x ny x nz block of hexahedra spanning [origin, origin + size] (m) to part `part`.
// Nodes are numbered x fastest; returns their indices in that order.
std::vector<std::int32_t> add_block(ModelBuilder& b, int part, const std::array<double, 3>& origin,
                                    const std::array<double, 3>& size,
                                    const std::array<int, 3>& divisions);

// A single-part elastic block model (used by tests and benchmarks): steel-like by default.
Model make_block_model(const std::array<int, 3>& divisions, const std::array<double, 3>& size,
                       const ElasticParams& mat, const HexControl& control);

}  // namespace blunt
