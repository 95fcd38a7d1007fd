// scenes/shapes.hpp -- hexahedral meshes of circular sections: the O-grid disc and its sweep
// along a path (cylindrical specimens, beams; the ribs of the thorax generator).
//
// O-grid disc of radius R: a core square of half-side a = 0.45 R (nc x nc cells)
// and a ring of 4 nc x nr cells whose radial lines join the square's boundary nodes to equally
// spaced points on the circle. Every cell is convex; the worst corner is the ring cell at a
// square corner (an angle of about 135 degrees). Quads are counter-clockwise in (u, v).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "engine/model.hpp"

namespace blunt {

struct DiscMesh {
  std::vector<std::array<double, 2>> nodes;      // (u, v), m
  std::vector<std::array<std::int32_t, 4>> quads;  // counter-clockwise
  std::vector<std::int32_t> boundary;            // nodes on the circle, counter-clockwise
};

// nc >= 1 cells per side of the core square; nr >= 1 radial cells in the ring.
DiscMesh disc_mesh(double radius, int nc, int nr);

// A station of a sweep: the section's centre and its in-plane axes u, v (unit, orthogonal); the
// sweep direction is u x v.
struct SweepFrame {
  std::array<double, 3> centre, u, v;
};

// Sweeps the disc through the frames (one layer of hexahedra between consecutive frames) into
// part `part`. Returns the node indices, frame by frame (frame f, disc node i at
// f * disc.nodes.size() + i).
std::vector<std::int32_t> add_swept_disc(ModelBuilder& b, int part, const DiscMesh& disc,
                                         const std::vector<SweepFrame>& frames);

// A straight cylinder along z from z0 to z0 + length, centred on the z axis, nz layers.
std::vector<std::int32_t> add_cylinder(ModelBuilder& b, int part, const DiscMesh& disc,
                                       double z0, double length, int nz);

// A ball of radius r about `centre` (m): an n x n x n block of [-1, 1]^3 whose cube shells are
// mapped onto spheres, p -> r |p|_inf / |p|_2 p (a "spherified cube"; the worst elements are at
// the cube's corners). n >= 2. Returns the node indices in block order (x fastest).
std::vector<std::int32_t> add_ball(ModelBuilder& b, int part, const std::array<double, 3>& centre,
                                   double r, int n);

// A flat plate of nu x nv shells over the parallelogram origin + s edge1 + t edge2, s, t in
// [0, 1] (m), into shell part `part`; the shells' normal is edge1 x edge2. Returns the node
// indices, u fastest (node (i, j) at i + (nu + 1) j).
std::vector<std::int32_t> add_plate(ModelBuilder& b, int part, const std::array<double, 3>& origin,
                                    const std::array<double, 3>& edge1,
                                    const std::array<double, 3>& edge2, int nu, int nv);

// Shells on the exterior faces of hex part `solid` (faces that no other element of that part
// shares), into shell part `part`, sharing the hexahedra's nodes and facing outwards: a
// cortical shell glued on a brick core. Returns the number of shells added.
std::size_t add_skin(ModelBuilder& b, int part, int solid);

}  // namespace blunt
