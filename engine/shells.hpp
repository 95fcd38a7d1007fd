// engine/shells.hpp -- queries on the shell parts of a model (kernels/shell4.hpp, ShellGroup):
// their surfaces (for contact), stresses in global components (for output and tests).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "engine/model.hpp"
#include "kernels/shell4.hpp"
#include "kernels/tensor.hpp"

namespace blunt {

struct ShellRef {
  int group;           // index into Model::shells
  std::int32_t index;  // element in the group
};

// The mid-surface of a shell part: one quad per shell, node indices in the element's order
// (counter-clockwise about its normal n = (x2 - x0) x (x3 - x1), kernels/shell4.hpp), the shell
// each quad belongs to, and the part's thickness. The shell's faces lie at +-thickness / 2 along
// n: a both-sided contact takes each quad twice, once per side, with that offset. Eroded shells
// are included (ShellGroup::alive tells them apart).
struct ShellSurface {
  std::vector<std::array<std::int32_t, 4>> quads;
  std::vector<ShellRef> elements;
  double thickness = 0.0;  // m
};

// Whether registry part `part` is a shell part.
bool is_shell_part(const Model& m, int part);
// The surface of shell part `part`; throws std::invalid_argument when it is not a shell part.
ShellSurface shell_part_surface(const Model& m, int part);

// The corotational frame of shell e of g at the model positions x, y, z (arrays by node index:
// NodeStore::x, ... or positions reconstructed at t_n).
ShellFrame<double> shell_frame_at(const ShellGroup& g, std::size_t e, const double* x,
                                  const double* y, const double* z);
// The stress of shell e (Gauss point `point`, or -1: the mean through the thickness, N / t) in
// global components, with the transverse shear, in the frame f (shell_frame_at), Pa.
Sym6<double> shell_stress_global(const ShellGroup& g, std::size_t e, int point,
                                 const ShellFrame<double>& f);
// The largest equivalent plastic strain of shell e's points (0 for elastic parts).
double shell_max_plastic_strain(const ShellGroup& g, std::size_t e);

}  // namespace blunt
