// io/field_output.hpp -- field output for ParaView 5.11 (Debian 12): an XDMF3 time series over
// HDF5 files, and the histories as HDF5.
//
// Layout, for FieldOptions{dir = D, name = N}:
//   D/N.xmf               the series (XDMF 3): a temporal collection of frames, each a spatial
//                         collection of the hex grid ("hex", Hexahedron), the shell grid
//                         ("shell", Quadrilateral, when the model has shells) and the SPH particles
//                         ("sph", Polyvertex with explicit N x 1 connectivity: without it
//                         ParaView draws no particles); HDF5 paths relative to D.
//   D/N/mesh.h5           written once: what does not change during a run
//     /hex/connectivity   [E, 8] int32, node numbers local to /nodes (hex8.hpp order = VTK's)
//     /hex/part           [E] int32, index into Registry::parts (attribute part_names)
//     /hex/element_id     [E] int64, stable external element ids
//     /nodes/index        [M] int32, the model's node index of each output node
//     /nodes/node_id      [M] int64, stable external node ids
//     /nodes/xyz0         [M, 3] float64, initial positions, m
//     /sph/connectivity   [P, 1] int32, 0..P-1
//     /shell/connectivity [S, 4] int32 (only with shells; kernels/shell4.hpp node order = VTK's
//                         quad), /shell/part [S], /shell/element_id [S], /shell/thickness [S] m
//   D/N/frame_000000.h5   one per frame (attributes time [s], cycle, frame)
//     /nodes/xyz          [M, 3] positions at t_n, m
//     /nodes/displacement [M, 3] x_n - x0, m
//     /nodes/velocity     [M, 3] velocity at t_n, m/s
//     /hex/stress         [E, 6] Cauchy stress xx yy zz xy yz zx, Pa (XDMF Tensor6; the
//                         order is VTK's symmetric-tensor order XX YY ZZ XY YZ XZ)
//     /hex/von_mises      [E] Pa
//     /hex/plastic_strain [E] equivalent plastic strain (Johnson-Cook parts; 0 elsewhere), only
//                         when a written part has a plastic material
//     /hex/eroded         [E] uint8, 1 once eroded (topology is fixed: filter on this)
//     /shell/stress       [S, 6] the shell's stress averaged through the thickness (membrane
//                         stress N / t, with the transverse shear), global components, Pa
//     /shell/von_mises    [S] the largest von Mises stress of the shell's points (its surfaces
//                         in bending), Pa; /shell/plastic_strain [S] the largest plastic strain
//                         of its points (only when a written shell part is plastic);
//                         /shell/eroded [S] uint8
//     /sph/xyz, /sph/velocity [P, 3]; /sph/density [P] kg/m^3; /sph/pressure [P] Pa;
//     /sph/particle_id [P] int64 (particles are reordered during a run; the id follows them);
//     /sph/material [P] int32
//   Every dataset carries a "unit" attribute.
//
// Why one HDF5 file per frame, not frames appended to one file: a frame file is written under a
// temporary name and renamed when complete, and the .xmf is rewritten (temporary, rename) after
// each frame, so a crash or kill at any moment leaves a readable series of every complete
// frame. An HDF5 file held open for appending is not crash-safe in 1.10 (metadata in cache; no
// SWMR in ParaView's reader): a crash can leave the whole file unreadable. Per-frame files also
// let ParaView read the series while the run goes on, and a frame be deleted on its own.
//
// Entities: the chosen parts' elements in group order (hexahedra, then shells), and the nodes
// those elements use (ascending model index; the hex and shell grids share them). Particles: all of them, or none (FieldOptions::particles).
// Stale frame_*.h5 files of an earlier run in D/N/ are removed at the first frame.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "engine/history.hpp"
#include "engine/model.hpp"
#include "engine/solver.hpp"

namespace blunt {

struct FieldOptions {
  double interval = 0.0;   // s of simulated time between frames; <= 0: every maybe_write()
  std::vector<int> parts;  // indices into Registry::parts; empty: every part
  std::string dir = ".";   // output folder (created)
  std::string name = "fields";
  bool particles = true;  // write the SPH particles (if the model has any)
  int compression = 0;    // gzip level 0..9 of the frame datasets (0: none, fastest)
};

struct FieldFrame {
  double time = 0.0;  // s
  std::int64_t cycle = 0;
  std::string file;  // relative to FieldOptions::dir
};

class FieldWriter {
 public:
  // Checks the options (InputError: a part index out of range, an empty selection, an empty
  // name) and prepares the selection and buffers; writes nothing yet.
  FieldWriter(const Model& model, FieldOptions opt);

  // Whether a frame is due at time t (the first frame is due at once).
  bool due(double t) const;
  // Writes a frame of the solver's state at t_n when due(time) or force (e.g. the last cycle).
  bool maybe_write(const Solver& s, bool force = false);
  // A frame at t_n from the solver: node positions and velocities reconstructed at t_n
  // (Solver::node_state; the stores hold x_{n+1}, v_{n+1/2} after step()), particles likewise.
  void write(const Solver& s);
  // A frame of the stores as they are (before the first step, or a model built for a test).
  void write(const Model& m, double time, std::int64_t cycle);

  const std::vector<FieldFrame>& frames() const { return frames_; }
  std::string xmf_path() const;
  std::string mesh_path() const;
  std::string frame_path(std::size_t k) const;
  std::size_t num_cells() const { return num_cells_; }
  std::size_t num_shells() const { return num_shells_; }
  std::size_t num_points() const { return node_index_.size(); }
  std::size_t num_particles() const { return num_particles_; }
  bool has_plastic_strain() const { return has_plastic_; }

 private:
  void gather_cells(const Model& m);
  void gather_shells(const Model& m);
  void gather_particles(const Model& m, const Solver* s);
  void write_mesh(const Model& m);
  void write_frame_file(double time, std::int64_t cycle);
  void write_xmf() const;
  std::string frame_xml(std::size_t k) const;

  FieldOptions opt_;
  std::vector<int> groups_;               // the written groups, in order
  std::vector<int> shell_groups_;         // the written shell groups, in order
  std::size_t num_shells_ = 0;
  bool shell_plastic_ = false;
  std::vector<std::int32_t> node_index_;  // output node -> model node
  std::vector<std::int32_t> node_local_;  // model node -> output node, or -1
  std::size_t num_cells_ = 0;
  std::size_t num_particles_ = 0;
  std::size_t mesh_particles_ = 0;  // particle count of mesh.h5's connectivity
  bool has_plastic_ = false;
  bool mesh_written_ = false;
  double next_time_ = 0.0;
  std::vector<FieldFrame> frames_;
  std::vector<std::size_t> frame_particles_;  // particle count of each frame
  std::vector<std::string> frame_xml_;        // the <Grid> of each frame
  // per-frame buffers, sized once
  std::vector<double> xyz_, disp_, vel_, stress_, vm_, eps_p_;
  std::vector<std::uint8_t> eroded_;
  std::vector<double> sstress_, svm_, seps_;
  std::vector<std::uint8_t> seroded_;
  std::vector<double> spx_, spy_, spz_;  // positions by model node, for the shells' frames
  std::vector<double> pxyz_, pvel_, prho_, pp_;
  std::vector<std::int64_t> pid_;
  std::vector<std::int32_t> pmat_;
};

// The histories to path (atomically): one float64 dataset per column under /history (cycle and
// eroded as int64), named as the column, with attributes unit, column (its index); root
// attributes: schema "blunt.history", version, num_rows, columns (the names, one per line, in
// order), plus the caller's string attributes (metadata). Throws std::runtime_error.
void write_history_h5(const HistoryRecorder& h, const std::string& path,
                      const std::vector<std::pair<std::string, std::string>>& attrs = {});

}  // namespace blunt
