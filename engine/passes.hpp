// engine/passes.hpp -- the range bodies of the central-difference cycle. Each processes one
// chunk (a task index) and writes only that chunk's outputs:
//
//   hex.internal_force  reads  nodes.{x,y,z,vx,vy,vz}, group state       (kernels/hex8_element)
//                       writes group.{sig,hgs,e_int,e_hg,vol}, corner forces, chunk dt/status
//   node.assemble       reads  corner forces, node->corner CSR            writes nodes.f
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

struct NodeChunkResult {
  double kinetic = 0.0;   // J, at t_n: 1/4 m (|v_{n-1/2}|^2 + |v_{n+1/2}|^2)
  double w_before = 0.0;  // J, reaction work over [t_{n-1/2}, t_n]
  double w_after = 0.0;   // J, reaction work over [t_n, t_{n+1/2}]
};

// Element pass over one chunk. dt is t_n - t_{n-1}, the interval the velocities act over.
// use_simd = false forces the scalar path (the tests compare both).
void hex_force_chunk(Model& m, const HexChunk& c, double dt, HexChunkResult& r,
                     bool use_simd = true);

void node_assemble_chunk(Model& m, std::size_t chunk);

// v_{n+1/2} = v_{n-1/2} + dt_mid a_n (constrained dofs take their prescribed value and give a
// reaction), x_{n+1} = x_n + dt_next v_{n+1/2}.
void node_integrate_chunk(Model& m, std::size_t chunk, double dt_prev, double dt_next,
                          NodeChunkResult& r);

}  // namespace blunt
