// engine/sph.hpp -- SPH particles as a self-contained system of the explicit cycle: neighbour
// lists, continuity density, Jaumann-rate elastic stress (or pressure only), momentum with
// artificial viscosity and artificial stress, internal energy, time step, leapfrog integration.
// The physics is in kernels/sph_physics.hpp (formulation, equations and sources there).
//
// The cycle at t_n (the solver's central-difference convention, engine/solver.hpp): the store
// holds x_n and v_{n-1/2}; density, stress, pressure and energy are at t_{n-1}.
//
//   sys.compute_forces(ex, dt_prev, cycle, t_n)      dt_prev = dt_{n-1/2} (0 at the first cycle)
//       1. rebuild the neighbour lists when SphNeighbours::needs_rebuild() (optionally after a
//          cell sort, see "Permutation" below); every shepard_interval cycles "sph.shepard"
//       2. "sph.pack": the kinematic records (x_n, v_{n-1/2}, m, h) the pair passes read
//       3. "sph.rate" (per particle over its list): N_i (and Gamma_i), drho_i from (x_n,
//          v_{n-1/2}); rho_n = rho_{n-1} + dt_prev drho, p_n = p(rho_n), s_n = Jaumann update
//          over dt_prev, e_n = e_{n-1} + dt_prev (sr_{n-1} + sr_n)/2 : N_i C_i (the trapezoid of
//          the stress power, like the hexes' 1/2 (sigma_{n-1} + sigma_n) : D: evaluated at one
//          end the leapfrog's internal energy drifts, first order in dt); the pairs inside the
//          support are kept for step 5
//       4. images (periodic copies) take their sources' new state; "sph.boundary": fixed
//          particles take their free neighbours' density and stress (boundary_extrapolation)
//       5. "sph.force" (per particle over its support pairs): f_n = m_i dv_i/dt into fx, fy, fz
//          (N, overwritten); e_n += dt_prev (Q_i + (R_{n-1} + R_n)/2 : F_i) (viscous heating,
//          artificial-stress work), de = the rate over the step; stable time step
//   [caller adds contact or external forces (N) to ps.fx, fy, fz of the particles]
//   dt_next = min(caller's step, sys.stable_dt())
//   sys.integrate(ex, dt_prev, dt_next)
//          v_{n+1/2} = v_{n-1/2} + dt_mid f_n / m (dt_mid = (dt_prev + dt_next) / 2), fixed
//          particles take their material's velocity, x_{n+1} = x_n + dt_next v_{n+1/2};
//          kinetic energy at t_n = average of the two half-step kinetic energies; work of the
//          fixed particles' reactions (like the nodes' prescribed velocities)
//   sys.diagnostics(ex)   kinetic (t_n), internal sum m e (t_n), boundary work (to t_n),
//                         min/max density and pressure
//
// Why density and stress come from v_{n-1/2} at x_n: the same as the hexes (sigma_n from
// v_{n-1/2} and x_n), and the rate pass reads only x, v, m, h of the neighbours, so it can write
// rho, p, s and e of its own particle in place (no second sweep).
//
// Determinism: every pass runs through Executor::run over fixed chunks of `chunk` particles and
// writes only its own particles' outputs (no atomics, no scatter); each particle sums over its
// own full neighbour list in list order (the cell order of engine/sph_neighbours.hpp), in SIMD
// lanes of the same fixed width and a fixed horizontal reduction; reductions (energies, dt,
// min/max) go over the chunks in order.
// Serial and threaded runs are bitwise identical. (Scalar and SIMD builds differ at round-off:
// the lane partial sums change the order of the additions.)
//
// Particle kinds: free (integrated), fixed (a boundary layer: velocity prescribed by its
// material's `velocity`, position integrated with it; density and stress extrapolated from the
// free neighbours, or evolved like a free particle's without boundary_extrapolation; energy
// and forces computed, so the work of its reaction is known), image (a periodic copy: a
// position shifted from its source, and the source's state; no pass computes anything for it;
// excluded from energies, forces and diagnostics; set_images()).
//
// Permutation: with SphOptions::sort_on_rebuild the store is reordered by grid cell before each
// neighbour rebuild (apply_permutation, engine/particles.hpp): neighbours then lie close in
// memory, and the lists come out sorted. Particle indices change (ext_id moves with the
// particle): a caller that keeps particle indices must check permutations() after
// compute_forces() and remap them with last_permutation() (new k = old perm[k]). Images are
// remapped here. Off by default; sort_by_cell() does one sort on demand. (Why off: a store filled
// on a lattice, x fastest and z slowest, as scenes/particle_fill.hpp fills them, keeps its
// neighbours closer in memory than the cell order does: the force pass of a 108 000-particle
// block took 14 % less time in the fill order; bench/README.md, "SPH".)
//
// Errors: a non-finite position, velocity, density, stress or energy, a density <= 0 or a
// non-finite force stops the run with blunt::SolverFailure naming the particle (index, ext id,
// material), the cycle and the time. When several particles are bad, the one whose own input
// was bad (say a NaN velocity) is named rather than the neighbours it contaminated.
//
// State: the store holds the complete state but for R_{n-1} (the artificial stress of the
// last cycle, rs_prev_, for the energy trapezoid): a checkpoint that wants a bitwise restart
// with artificial stress must save it too (or a restart re-derives it from the stress, an
// energy error of one step).
//
// Memory: all buffers are sized at initialize() (and the neighbour lists grow at their first
// builds, geometrically); a cycle allocates nothing once they have.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "engine/aligned.hpp"
#include "engine/executor.hpp"
#include "engine/particles.hpp"
#include "engine/sph_neighbours.hpp"
#include "kernels/sph_kernel.hpp"
#include "kernels/sph_physics.hpp"

namespace blunt {

// One SPH material (indexed by ParticleStore::material).
struct SphMaterial {
  std::string name;             // for messages
  double density = 0.0;         // reference density rho0, kg/m^3 (particles with rho0 <= 0 get it)
  double bulk_modulus = 0.0;    // K, Pa: c0^2 = K / rho0 in the equation of state
  double shear_modulus = 0.0;   // G, Pa; 0 = fluid (pressure only, no deviatoric stress)
  SphEos eos = SphEos::Linear;  // p = c0^2 (rho - rho0), or Tait
  double tait_gamma = 7.0;      // Tait exponent (Monaghan 1994: 7 for water)
  bool fixed = false;           // boundary particles: velocity prescribed (below)
  std::array<double, 3> velocity{0.0, 0.0, 0.0};  // m/s, of fixed particles (may be changed
                                                  // between cycles: a moving wall)

  // Elastic solid from Young's modulus E (Pa) and Poisson's ratio nu:
  // K = E / (3 (1 - 2 nu)), G = E / (2 (1 + nu)).
  static SphMaterial from_young(double rho0, double young, double poisson,
                                const std::string& name = "");
  // Fluid (G = 0) with sound speed c0 (m/s): K = rho0 c0^2.
  static SphMaterial fluid(double rho0, double c0, SphEos eos = SphEos::Linear,
                           const std::string& name = "");
  // Longitudinal wave speed at rho0, sqrt((K + 4/3 G) / rho0), m/s.
  double wave_speed() const;
};

struct SphOptions {
  SphKernel kernel = SphKernel::CubicSpline;
  // Monaghan artificial viscosity. alpha = 1: Monaghan's (1992) value for solids and shocks; it
  // damps the particle-scale noise of the tensile and zero-energy modes while smooth elastic
  // modes lose little (the viscous stress scales with h / wavelength). beta = 2: Monaghan's
  // value against particle interpenetration at high Mach number: the mediastinum's wave speed
  // (E 0.05 MPa, nu 0.45: about 14 m/s) is below the impact speeds (Bir 2004: 20-60 m/s), and
  // the quadratic term is negligible where |v_ij| << c.
  double alpha = 1.0;
  double beta = 2.0;
  double eta2 = 0.01;  // eta^2 / h^2
  // Artificial stress (Monaghan 2000, Gray et al. 2001): on for solids in tension.
  bool artificial_stress = true;
  double art_eps = 0.3;
  int art_n = 4;
  // Order-1 kernel correction (Randles & Libersky 1996; Bonet & Lok 1999): the velocity
  // gradient is exact for linear fields, and the momentum equation uses the same corrected
  // gradients in its symmetric pair form (P = sr C, kernels/sph_physics.hpp), so linear and
  // angular momentum stay exact and the stress power is sigma : D / rho. On by default: at free
  // surfaces the plain kernel misses up to half its neighbours and the surface layers are too
  // soft: a clamped bar of 5 particles across vibrates 13.7 % slow plain, 1.0 % corrected; the
  // oscillating plate at 10 across 18.8 % against 6.5 %. Costs about 3 gathers per pair and a
  // 3 x 3 inverse per particle.
  bool gradient_correction = true;
  // Shepard (order-0) density re-normalisation rho_i = sum m_j W_ij / sum (m_j / rho_j) W_ij
  // every this many cycles (0: never; with subcycles > 1, every this many evaluations). It
  // changes p without work: the energy balance shows it.
  int shepard_interval = 0;
  double cfl = 0.3;         // Courant factor of the particle time step (Monaghan 1992: 0.3)
  double force_dt = 0.25;   // factor of the force criterion sqrt(h / |a|); 0: off
  double skin_ratio = 0.2;  // Verlet skin of the neighbour lists / the largest h
  bool sort_on_rebuild = false;
  // Fixed (boundary) particles take the Shepard average of their free neighbours' density and
  // deviatoric stress (p from the equation of state), like the dummy wall particles of Adami,
  // Hu & Adams 2012 (J. Comput. Phys. 231:7057; without their wall-acceleration term): the
  // stress is continuous into the wall. Without it the wall particles' stress evolves from
  // their own (one-sided) neighbourhood, which is near zero a layer into the wall, and the
  // missing second-neighbour stress at the wall drives the odd-even (layer-pairing) zero-energy
  // mode of the continuity density (a static staircase of gaps seen in the uniaxial-strain
  // test). Fixed particles with no free neighbour evolve on their own.
  bool boundary_extrapolation = true;
  // Subcycling: the particles' internal forces (neighbour lists, rate and force passes) are
  // evaluated every this many solver cycles; in between they are extrapolated linearly in time
  // through the last two evaluations (held at the last one where the store was re-sorted in
  // between, or after the first). The particles move every cycle, under those forces and that
  // cycle's contact forces. An evaluation integrates density, stress and energy over the time
  // since the last one. The interval is cut short where it would pass the particles' stable
  // step (the last evaluation's, with cfl). The forces stay pairwise opposite, so momentum is
  // still conserved to round-off. 1: every cycle. Why: the mediastinum's stable step (180 us in
  // the thorax at rest, `blunt check`) is some 200 times the ribs' (0.87 us), which the solver's
  // step follows, and the SPH passes were more than half of a Bir case's cycle. Why linear: with
  // the forces held, the energy error of case B grew with the interval (+0.24 % every cycle,
  // +0.59 % held over 8 cycles); extrapolated over 8 it is +0.03 % (bench/README.md, "SPH
  // subcycling"). (Multi-time-step integration of a slow subdomain: Belytschko & Mullen 1978;
  // Neal & Belytschko 1989.)
  int subcycles = 1;
  std::size_t chunk = 256;  // particles per task
};

// A periodic image: particle `image` copies particle `source`'s state, at its position + shift.
struct SphImage {
  std::int32_t image = 0;
  std::int32_t source = 0;
  std::array<double, 3> shift{0.0, 0.0, 0.0};  // m
};

struct SphDiagnostics {
  double kinetic = 0.0;                 // J, at t_n (after integrate())
  double internal = 0.0;                // J, sum m e at t_n
  double boundary_work = 0.0;           // J, work of the fixed particles' reactions up to t_n
  double rho_min = 0.0, rho_max = 0.0;  // kg/m^3
  double p_min = 0.0, p_max = 0.0;      // Pa
  std::size_t num_particles = 0;        // free + fixed (images excluded)
};

// What a checkpoint needs of a SphSystem besides the particle store (see "State"): the
// artificial stress of the last cycle, the positions at the last neighbour build (the lists are
// a function of the positions, so restore_state() rebuilds the identical lists from them, and
// the next rebuild comes at the same cycle), the images (remapped by permutations), the fixed
// particles' material velocities, and the counters and energy accumulators.
struct SphState {
  std::array<AlignedVector<double>, 6> rs_prev;   // empty without artificial stress
  std::array<AlignedVector<double>, 3> list_ref;  // x, y, z at the last list build, m
  std::vector<SphImage> images;
  std::vector<std::array<double, 3>> material_velocity;  // per material, m/s
  std::int64_t cycle = 0, cycles_run = 0, permutations = 0, dt_particle = -1;
  double time = 0.0, dt_stable = 0.0;           // s
  double kinetic_n = 0.0, w_acc = 0.0, w_n = 0.0;  // J
  // subcycling: the held internal forces (N; empty when every cycle evaluates), the time since
  // the last evaluation (s) and the cycles since it
  std::array<AlignedVector<double>, 3> held;
  double sub_time = 0.0;
  std::int64_t sub_count = 0;
  // the evaluation before (empty where the forces are held, not extrapolated) and the time
  // between the two, s
  std::array<AlignedVector<double>, 3> prev_held;
  double sub_interval = 0.0;
};

class SphSystem {
 public:
  SphSystem(ParticleStore& ps, std::vector<SphMaterial> materials, const SphOptions& options = {});
  SphSystem(const SphSystem&) = delete;  // (the pass bodies hold `this`)
  SphSystem& operator=(const SphSystem&) = delete;

  // Periodic images (before initialize()). Throws InputError for bad indices.
  void set_images(std::vector<SphImage> images);

  // Checks the store and the materials (InputError naming the particle or material), sets
  // rho0 where it is <= 0, p = p(rho), the fixed particles' velocity, the images, the derived
  // per-particle arrays, and builds the neighbour lists. Call once before the first cycle, and
  // again after the caller resized or reordered the store.
  void initialize(Executor& ex);

  // Steps 1-5 above, at t_n = time; dt_prev in s.
  void compute_forces(Executor& ex, double dt_prev, std::int64_t cycle = 0, double time = 0.0);
  // The smallest particle time step of the last compute_forces() (with the Courant factor
  // cfl: use it as is, not times the solver's safety factor), s; +inf without particles.
  double stable_dt() const { return dt_stable_; }
  // The particle that set it (index), -1 if none.
  std::int64_t dt_particle() const { return dt_particle_; }

  // Leapfrog step (see above). fx, fy, fz must hold the total force at t_n.
  void integrate(Executor& ex, double dt_prev, double dt_next);

  // Energies and extremes at t_n (fixed-order reductions); the kinetic energy and the boundary
  // work are those of the last integrate().
  SphDiagnostics diagnostics(Executor& ex);

  // Reorders the store by grid cell now and rebuilds the lists (see "Permutation").
  void sort_by_cell(Executor& ex);
  // Rebuilds the neighbour lists now, as compute_forces() does once the skin is used up (with
  // the cell sort of sort_on_rebuild, if on). Throws SolverFailure as that rebuild does.
  void rebuild_neighbours(Executor& ex);
  std::int64_t permutations() const { return permutations_; }
  std::span<const std::int32_t> last_permutation() const { return last_perm_; }

  ParticleStore& store() { return ps_; }
  const ParticleStore& store() const { return ps_; }
  const SphNeighbours& neighbours() const { return nb_; }
  std::vector<SphMaterial>& materials() { return materials_; }
  const SphOptions& options() const { return opt_; }
  const std::vector<SphImage>& images() const { return images_; }
  // 0 free, 1 fixed, 2 image, per particle.
  const std::vector<std::uint8_t>& kinds() const { return kind_; }

  // The sound speed of the last compute_forces() (m/s), per particle.
  const AlignedVector<double>& sound_speed() const { return c_; }
  // The artificial stress R of the last cycle (Voigt xx yy zz xy yz zx, Pa m^6/kg^2), the one
  // per-particle state outside the store (see "State"): for checkpoints.
  std::array<AlignedVector<double>, 6>& artificial_stress_last() { return rs_prev_; }

  // Checkpoints: the state outside the store (SphState), and its restoration after the caller
  // put the saved store (in its saved order) back into store(). Rebuilds the neighbour lists at
  // the saved build positions. Throws InputError when the sizes do not fit the store.
  SphState save_state() const;
  void restore_state(Executor& ex, const SphState& s);

 private:
  template <SphKernel K, bool Uniform>
  void rate_chunk(std::size_t c, double dt_prev, bool shepard);
  template <SphKernel K, bool Uniform, bool Corr, bool Art>
  void force_chunk(std::size_t c, double dt_prev);
  // the 16 instantiations of force_chunk, index kernel x uniform x corr x art (bits 3..0)
  template <std::size_t... I>
  std::array<std::function<void(std::size_t)>, 16> make_force_bodies(std::index_sequence<I...>) {
    return {[this](std::size_t c) {
      constexpr std::size_t k = I;
      force_chunk<(k & 8u) ? SphKernel::WendlandC2 : SphKernel::CubicSpline, (k & 4u) != 0,
                  (k & 2u) != 0, (k & 1u) != 0>(c, cur_dt_);
    }...};
  }
  template <SphKernel K>
  void shepard_chunk(std::size_t c);
  template <SphKernel K>
  void boundary_chunk(std::size_t c, double dt_prev);
  struct ChunkResult;
  // the update of the particles [b, e) the rate pass marked in upd_, from rsum_: batches of
  // one material in lanes (update_t<Lane>), the rest one by one (update_particle)
  void update_chunk(std::size_t b, std::size_t e, double dt, bool shepard, ChunkResult& res);
  struct BoundaryState {
    double rho;
    Sym6<double> s;
  };
  int update_particle(std::size_t i, const SphRateSums<double>& s, double dt, double rho_base,
                      const BoundaryState* given);
  void update_neighbours(Executor& ex);
  void build_lists(Executor& ex);  // nb_.build, and the positions it used into list_ref_
  void permute_and_build(Executor& ex);
  void set_kinds();
  void derived(std::size_t i);  // c, records b and r, P of particle i from its rho, p, s, C
  // the update and derived() of particle i (T = double) or of the kW particles from i (T the
  // SIMD lanes; engine/sph.cpp)
  template <class T>
  void update_t(std::size_t i, const Mat3<T>& n, const Sym6<T>& gamma, double dt,
                const T& rho_base, const BoundaryState* given, int* code);
  template <class T>
  void derived_t(std::size_t i);
  void sync_image_state();
  void sync_image_motion();
  void compute_wref();
  [[noreturn]] void fail(std::size_t i, int code) const;
  std::size_t num_chunks() const;

  ParticleStore& ps_;
  std::vector<SphMaterial> materials_;
  std::vector<SphMaterialConst> mconst_;
  SphOptions opt_;
  SphPairConst pair_;
  SphNeighbours nb_;
  std::vector<SphImage> images_;
  std::vector<std::uint8_t> kind_;
  std::vector<std::uint8_t> free_like_;  // free, or an image of a free particle
  std::vector<std::int32_t> fixed_;      // the fixed particles, ascending
  bool initialized_ = false;
  bool uniform_ = false;  // one h, one mass and one rho0 for every particle

  // derived per-particle arrays, recomputed every cycle (not state; rs_prev_ below is)
  AlignedVector<double> c_;  // sound speed, m/s
  // Per-particle records of 8 doubles (64 bytes, aligned) that the pair passes read for each
  // neighbour with one load instead of 8 gathers (engine/sph.cpp, fetch8):
  //   rec_a_  x y z vx vy vz m h                (written at the start of each cycle)
  //   rec_b_  rho c sr_xx sr_yy sr_zz sr_xy sr_yz sr_zx, or with the order-1 correction
  //           P_xx P_xy P_xz P_yx P_yy P_yz P_zx P_zy (P_zz in p22_)
  //   rec_r_  R_xx R_yy R_zz R_xy R_yz R_zx 1/W(dp,h) 0   (artificial stress), or with the
  //           order-1 correction R_xx .. R_zx rho c (R = 0 without artificial stress)
  // (why rho and c move with the correction: 23 values per neighbour fit 3 records and one
  // gather, where the 9 of P and 2 more took 3 gathers)
  AlignedVector<double> rec_a_, rec_b_, rec_r_;
  AlignedVector<double> inv_wref_;  // 1 / W(dp, h), m^3
  AlignedVector<double> rho_shep_;  // Shepard densities
  // the pairs of each list inside the kernel support at this cycle's positions, written by the
  // rate pass: one byte per group of the SIMD width's list entries, bit l for entry l of the
  // group (the particle's bytes from act_base(i)), and their count act_cnt_ (-1: use the full
  // list). Why a mask, not the active entries themselves: the list of those was as large as the
  // lists (25 MB at 108 000 particles), written by the rate pass and read back by the force
  // pass every cycle; the masks are an eighth of a byte per entry
  std::vector<std::uint8_t> act_mask_;
  std::vector<std::int32_t> act_cnt_;
  std::size_t act_base(std::size_t i) const;
  void size_act_mask();
  // the rate pass's pair sums of this cycle, N (9, row-major) then Gamma (6, Voigt), and
  // whether the particle takes the regular update (engine/sph.cpp, update_chunk)
  std::array<AlignedVector<double>, 15> rsum_;
  std::vector<std::uint8_t> upd_;
  // the force pass's max |mu_ij| (NaN: no time step) and |a|^2 per particle, for the time
  // steps at the end of each chunk
  AlignedVector<double> dt_mu_, dt_a2_;
  std::array<AlignedVector<double>, 6> corr_;  // order-1 correction C (Voigt), this cycle
  AlignedVector<double> p22_;                  // P_zz of P = sr C
  // R of the last cycle, for the trapezoid of the artificial stress power: the one array that
  // lives from cycle to cycle outside the store (permuted with it; a checkpoint needs it for a
  // bitwise restart, or R is recomputed from the stored stress at the cost of one step's
  // energy error)
  std::array<AlignedVector<double>, 6> rs_prev_;
  // the positions at the last neighbour build (the same as SphNeighbours keeps), for checkpoints
  std::array<AlignedVector<double>, 3> list_ref_;
  std::array<std::function<void(std::size_t)>, 16> force_bodies_;

  struct ChunkResult {
    std::int64_t bad_input = -1, bad_result = -1;
    int input_code = 0, result_code = 0;
    double dt_min = 0.0;
    std::int64_t dt_arg = -1;
    double ke = 0.0, wb = 0.0, wa = 0.0, ei = 0.0;
    double rho_min = 0.0, rho_max = 0.0, p_min = 0.0, p_max = 0.0;
    double count = 0.0;
  };
  std::vector<ChunkResult> chunk_;
  // arguments of the running pass (the task bodies capture only `this`)
  double cur_dt_ = 0.0, cur_dt_next_ = 0.0;
  // subcycling (SphOptions::subcycles): the internal forces of the last evaluation, N; the time
  // since it, s, and the cycles since it
  std::array<AlignedVector<double>, 3> held_;
  double sub_time_ = 0.0;
  std::int64_t sub_count_ = 0;
  // the evaluation before it (N), the time between the two (s), whether the forces between
  // evaluations extrapolate through both (else they are held), and the permutation count at the
  // evaluation's start
  std::array<AlignedVector<double>, 3> prev_held_;
  double sub_interval_ = 0.0;
  bool sub_slope_ = false;
  std::int64_t sub_perm_ = 0;
  bool cur_shepard_ = false;

  double dt_stable_ = 0.0;
  std::int64_t dt_particle_ = -1;
  std::int64_t cycle_ = 0, cycles_run_ = 0;
  double time_ = 0.0;
  double kinetic_n_ = 0.0, w_acc_ = 0.0, w_n_ = 0.0;
  std::int64_t permutations_ = 0;
  std::vector<std::int32_t> last_perm_, inv_perm_;
  PermutationScratch perm_scratch_;
};

}  // namespace blunt
