// engine/sph_neighbours.hpp -- SPH neighbour search on a uniform cell grid, with a Verlet skin.
//
// Search radius R = support_factor * h_max + skin (m), h_max the largest smoothing length at the
// build. The bounding box of the particles is cut into cubic cells of size c >= R / reach,
// searched with a stencil of (2 reach + 1)^3 cells: by default c = R / 2 (reach 2, 125 cells,
// fewer candidates than 27 cells of size R), or the requested size. The lists are full (i lists j
// and j lists i): particle i's list holds every j != i with |x_i - x_j|^2 < R^2 at the build, in
// the cell order of j (by cell key, z slowest and x fastest, then by index; ascending j in a
// cell-sorted store), in CSR form (idx[ptr[i] .. ptr[i+1])).
//
// Passes (Executor timers): "sph.nbr.order" (a store not in cell order: the positions copied in
// cell order), "sph.nbr.search" (the lists, per chunk), "sph.nbr.gather" (CSR).
//
// Determinism: each particle's list is a function of the positions and smoothing lengths at the
// build only (the grid's origin is their bounding box, its cell size from h_max; the candidates
// come from fixed cells in key order, each cell's in index order, and are filtered by one
// distance test), and the lists are written through per-chunk buffers with chunks fixed by
// `chunk`, so the result is bitwise identical for any thread count, without atomics. A restart
// gets the same lists by building at the saved build positions (SphSystem::restore_state).
//
// Cell order: sort_permutation() returns the order by (cell index, current index); applying it
// (apply_permutation, engine/particles.hpp) before build() puts every cell's particles together
// in memory, and the lists come out ascending. A store not in cell order (a run without
// SphOptions::sort_on_rebuild, such as the solver's, whose lattice-filled stores keep the fill
// order) is searched through a copy of the positions in cell order. Its lists are not sorted:
// each stays in the cell order of its j (why: the sort took 60 % of the search in a
// lattice-ordered store, and nothing needs ascending lists; bench/README.md, "SPH").
//
// Rebuild criterion: positions and h_max are kept at each build. A pair that is within the
// support now was within R at the build if 2 d_max + support_factor (h_max - h_max_build) <= skin
// (d_max the largest displacement since the build; triangle inequality), so needs_rebuild() is
// true as soon as that fails: with constant h, when d_max > skin / 2.
//
// Grid: dense (one start offset per cell) while the box holds at most 4 n + 4096 cells; beyond
// that (particles far apart) only the occupied cells are kept, sorted by key, and found by binary
// search, so memory stays O(n). A box of more than 2^20 cells along an axis, a non-finite
// position or a non-positive h throws std::runtime_error naming the particle.
//
// Memory: the buffers grow at the first builds and are reused; a build in the time loop
// allocates nothing once they have reached their size.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "engine/aligned.hpp"
#include "engine/executor.hpp"
#include "engine/particles.hpp"

namespace blunt {

// The largest stencil half-width (a cell size of R/8 or more): beyond it the stencil costs more
// than the candidates it saves.
inline constexpr int kMaxReach = 8;

struct NeighbourParams {
  double support_factor = 2.0;  // kernel support radius / h (kSphSupport, kernels/sph_kernel.hpp)
  double skin = 0.0;            // Verlet skin beyond the support, m
  double cell_size = 0.0;       // m; 0 or less: R / 2 (R the search radius)
  std::size_t chunk = 256;      // particles per task of the parallel passes
};

class SphNeighbours {
 public:
  explicit SphNeighbours(const NeighbourParams& params = {});

  const NeighbourParams& params() const { return params_; }

  // The cell order of the particles: new particle k = old particle perm[k], sorted by cell index
  // (z slowest, x fastest), ties by current index. The span refers to an internal buffer, valid
  // until the next call of sort_permutation() or build().
  std::span<const std::int32_t> sort_permutation(const ParticleStore& ps);

  // Builds the grid and the neighbour lists, and records the positions for needs_rebuild().
  void build(const ParticleStore& ps, Executor& ex);

  // True when the lists built last may miss a pair within the support (see the header comment),
  // when the particle count changed, when a position is NaN, or before the first build.
  bool needs_rebuild(const ParticleStore& ps) const;
  // Largest displacement since the last build, m (0 before the first build).
  double max_displacement(const ParticleStore& ps) const;

  // CSR lists of the last build: ptr has size() + 1 entries.
  const std::vector<std::int32_t>& ptr() const { return ptr_; }
  const AlignedVector<std::int32_t>& idx() const { return idx_; }
  std::span<const std::int32_t> neighbours(std::size_t i) const {
    return {idx_.data() + ptr_[i], static_cast<std::size_t>(ptr_[i + 1] - ptr_[i])};
  }
  std::size_t size() const { return ptr_.empty() ? 0 : ptr_.size() - 1; }
  std::size_t num_entries() const { return idx_.size(); }  // sum of the list lengths

  double radius() const { return radius_; }  // search radius R of the last build, m
  double cell() const { return cell_; }      // cell size of the last build, m
  int reach() const { return reach_; }       // stencil half-width, cells
  std::array<std::int64_t, 3> dims() const { return dims_; }
  bool sparse() const { return sparse_; }          // occupied cells only (see above)
  std::int64_t builds() const { return builds_; }  // number of build() calls

 private:
  // Bounding box, h_max, cell geometry, cell key of every particle and the cell-sorted order
  // (sorted_) with the cell ranges (dense: cell_start_; sparse: occ_key_, occ_start_).
  void bin(const ParticleStore& ps);
  // [begin, end) of the particles (in sorted_) of the cells key0..key1 (consecutive along x).
  void row_range(std::int64_t key0, std::int64_t key1, std::int32_t& begin,
                 std::int32_t& end) const;
  // Appends the list of particle i to out, in cell order. Identity: the store is in cell order
  // (sorted_ is the identity), so the candidates are read straight from the position arrays;
  // otherwise from their copy in cell order (sorted_x_ ..), their indices from sorted_.
  struct ChunkBuffer {
    std::vector<std::int32_t> v;  // storage, grown on demand, never shrunk
    std::size_t used = 0;
  };
  template <bool Identity>
  void query(const ParticleStore& ps, std::size_t i, ChunkBuffer& out) const;

  NeighbourParams params_;
  double radius_ = 0.0, cell_ = 0.0, h_max_ = 0.0;
  int reach_ = 1;
  std::array<double, 3> lo_{};
  std::array<std::int64_t, 3> dims_{};
  bool sparse_ = false;
  bool identity_ = true;  // the store is in cell order
  std::int64_t builds_ = 0;

  std::vector<std::int64_t> key_;         // cell key of each particle
  std::vector<std::int32_t> cell_ix_;     // cell coordinates of each particle, 3 per particle
  std::vector<std::int32_t> sorted_;      // particles by (cell key, index)
  // the positions (m) in that order, for a store not in cell order only (written by build()):
  // a row's candidates are then consecutive in memory, as in a cell-ordered store
  AlignedVector<double> sorted_x_, sorted_y_, sorted_z_;
  std::vector<std::int32_t> cell_start_;  // dense: sorted_ range of cell k
  std::vector<std::int64_t> occ_key_;     // sparse: occupied cell keys, ascending
  std::vector<std::int32_t> occ_start_;   // sparse: sorted_ range of occ_key_[k]
  std::vector<std::pair<std::int64_t, std::int32_t>> pairs_;  // sparse: sort buffer

  std::vector<std::int32_t> ptr_;
  AlignedVector<std::int32_t> idx_;
  std::vector<std::int32_t> count_;              // list length of each particle
  std::vector<ChunkBuffer> chunk_buf_;           // lists of each chunk, concatenated
  AlignedVector<double> ref_x_, ref_y_, ref_z_;  // positions at the last build, m
};

}  // namespace blunt
