// engine/passes.hpp -- the range bodies of the central-difference cycle. Each processes one
// chunk (a task index) and writes only that chunk's outputs:
//
//   hex.internal_force  reads  nodes.{x,y,z,vx,vy,vz}, group state       (kernels/hex8_element)
//                       writes group.{sig,hgs,e_int,e_hg,vol}, corner forces, chunk dt/status
//   shell.internal_force reads nodes.{x,y,z,vx,vy,vz}, rot.{wx,wy,wz}, shell state
//                       (kernels/shell4)  writes shell state, e_int, e_hg, area, the shells'
//                       corner forces and corner moments, chunk dt/status
//   node.assemble       reads  corner forces, node->corner CSR            writes nodes.f
//   shell.rotations     reads  corner moments, rot CSR, rot.{inv_inertia,fixed}
//                       writes rot.{m,w}, chunk rotational kinetic energy
//   node.integrate      reads  nodes.{f,inv_mass,bc,vp}                   writes nodes.{v,x,r},
//                                                                         chunk energy partials
#pragma once

#include <cstddef>
#include <cstdint>

#include "engine/model.hpp"

namespace blunt {

struct HexChunkResult {
  double dt_min = 0.0;      // s
  std::int32_t bad = -1;    // index in the group of the first failed element, or -1
  double bad_volume = 0.0;  // its volume, m^3
};

struct ShellChunkResult {
  double dt_min = 0.0;    // s
  std::int32_t bad = -1;  // index in the group of the first failed shell, or -1
  double bad_area = 0.0;  // its area, m^2
};

struct RotChunkResult {
  double kinetic = 0.0;  // J, at t_n: 1/4 I (|w_{n-1/2}|^2 + |w_{n+1/2}|^2)
};

struct NodeChunkResult {
  double kinetic = 0.0;   // J, at t_n: 1/4 m (|v_{n-1/2}|^2 + |v_{n+1/2}|^2)
  double w_before = 0.0;  // J, reaction work over [t_{n-1/2}, t_n]
  double w_after = 0.0;   // J, reaction work over [t_n, t_{n+1/2}]
  double speed2 = 0.0;    // (m/s)^2, the largest |v_{n+1/2}|^2 (nodes of rigid parts left out)
};

// Element pass over one chunk. dt is t_n - t_{n-1}, the interval the velocities act over.
// use_simd = false forces the scalar path (the tests compare both).
void hex_force_chunk(Model& m, const HexChunk& c, double dt, HexChunkResult& r,
                     bool use_simd = true);

// The shell pass over one chunk (kernels/shell4.hpp); as hex_force_chunk.
void shell_force_chunk(Model& m, const ShellChunk& c, double dt, ShellChunkResult& r,
                       bool use_simd = true);

void node_assemble_chunk(Model& m, std::size_t chunk);

// Rotational dofs of one chunk: M = sum of the corner moments in a fixed order, then
// w_{n+1/2} = w_{n-1/2} + dt_mid M / I (fixed rotations held at zero).
void rot_integrate_chunk(Model& m, std::size_t chunk, double dt_prev, double dt_next,
                         RotChunkResult& r);

// v_{n+1/2} = v_{n-1/2} + dt_mid a_n (constrained dofs take their prescribed value and give a
// reaction), x_{n+1} = x_n + dt_next v_{n+1/2}.
void node_integrate_chunk(Model& m, std::size_t chunk, double dt_prev, double dt_next,
                          NodeChunkResult& r);

}  // namespace blunt
