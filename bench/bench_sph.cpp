// bench/bench_sph.cpp -- the SPH neighbour search (engine/sph_neighbours.hpp) on a thorax-sized
// particle set: a 30 x 30 x 29 lattice (26 100 particles, dx = 2 mm) jittered by +-0.1 dx,
// h = 1.2 dx, skin 0.2 h (cubic spline or Wendland C2 support 2 h: about 60 neighbours each).
//
//   BM_SphNeighbourBuild/26100/<threads>  SphNeighbours::build() on the cell-sorted store;
//                                          counters ns_per_particle, neighbours (per particle)
//   BM_SphCellSort/26100/<threads>        sort_permutation() + apply_permutation() (serial)
//   BM_SphCycle/<particles>/<threads>     one full SPH cycle (engine/sph.hpp): neighbour rebuild
//                                          when needed (amortised), rate (density, stress),
//                                          force, integration; 26 100 and 108 000 particles.
//                                          Mediastinum material (E 0.05 MPa, nu 0.45, rho 1000),
//                                          artificial stress on, the store in its lattice fill
//                                          order (x fastest, z slowest) and never sorted by
//                                          cell, as in the solver's runs; a
//                                          rotation of 30 rad/s (0.9 m/s at the middle of the
//                                          26 100 block's faces: a rebuild every ~9 cycles,
//                                          like a 20 m/s impact zone at the solid's 2 us time
//                                          step; the 108 000 block is 1.5 times as wide, so
//                                          its faces move at 1.4 m/s and it rebuilds every ~5
//                                          cycles) plus +-0.05 m/s noise; counters
//                                          ns_per_particle_cycle, per-pass
//                                          ns (rate_ns, force_ns, nbr_ns, pack_ns,
//                                          integrate_ns),
//                                          rebuilds per cycle, neighbours per particle
//   BM_SphCyclePlain/26100/<threads>      the same without the order-1 correction and the
//                                          artificial stress
//   BM_SphCycleCellSort/<particles>/<threads>  the defaults with the store sorted by cell at
//                                          set-up and at every rebuild (sort_on_rebuild)
//   BM_SphPlate/<layers>/<threads>        the oscillating plate (scenes/sph_plate.hpp) run once
//                                          at 10 (Gray et al.'s dx = 2 mm) and 14 particles
//                                          across; counters period_s, period_error_pct, cycles
//                                          (1-3 minutes each)
//
// All but BM_SphPlate check that the timed loop allocates nothing once the buffers have grown.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "bench/bench_common.hpp"
#include "engine/particles.hpp"
#include "engine/sph.hpp"
#include "engine/sph_neighbours.hpp"
#include "scenes/sph_plate.hpp"

namespace blunt::bench {
namespace {

constexpr double kSphDx = 2e-3;  // m

ParticleStore lattice_particles(std::int64_t n) {
  // the largest lattice of at most n particles, 30 x 30 x 29 for n = 26 100
  const std::array<int, 3> d = block_divisions(n);
  ParticleStore ps;
  ps.resize(static_cast<std::size_t>(d[0]) * d[1] * d[2]);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> jitter(-0.1 * kSphDx, 0.1 * kSphDx);
  std::size_t i = 0;
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int l = 0; l < d[0]; ++l, ++i) {
        ps.x[i] = (l + 0.5) * kSphDx + jitter(rng);
        ps.y[i] = (j + 0.5) * kSphDx + jitter(rng);
        ps.z[i] = (k + 0.5) * kSphDx + jitter(rng);
        ps.h[i] = 1.2 * kSphDx;
        ps.mass[i] = 1000.0 * kSphDx * kSphDx * kSphDx;
        ps.ext_id[i] = static_cast<std::int64_t>(i) + 1;
      }
  return ps;
}

NeighbourParams sph_params() {
  NeighbourParams p;
  p.skin = 0.2 * 1.2 * kSphDx;
  return p;
}

void BM_SphNeighbourBuild(benchmark::State& state) {
  ParticleStore ps = lattice_particles(state.range(0));
  Executor& ex = executor(static_cast<int>(state.range(1)));
  SphNeighbours nb(sph_params());
  PermutationScratch scratch;
  apply_permutation(ps, nb.sort_permutation(ps), scratch);
  nb.build(ps, ex);  // grows the buffers
  nb.build(ps, ex);
  const AllocProbe probe;
  for (auto _ : state) {
    nb.build(ps, ex);
    benchmark::DoNotOptimize(nb.idx().data());
  }
  probe.check(state);
  const double n = static_cast<double>(ps.size());
  state.counters["ns_per_particle"] = benchmark::Counter(
      n * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["neighbours"] = static_cast<double>(nb.num_entries()) / n;
  state.counters["exec_threads"] = static_cast<double>(state.range(1));
}

void BM_SphCellSort(benchmark::State& state) {
  ParticleStore ps = lattice_particles(state.range(0));
  SphNeighbours nb(sph_params());
  PermutationScratch scratch;
  std::mt19937_64 rng(2);
  // a shuffled store: a realistic amount of movement between sorts is far less, but a sort of
  // an already sorted store would only measure the identity
  std::vector<std::int32_t> shuffle(ps.size());
  for (std::size_t i = 0; i < shuffle.size(); ++i) shuffle[i] = static_cast<std::int32_t>(i);
  std::shuffle(shuffle.begin(), shuffle.end(), rng);
  const ParticleStore shuffled = [&] {
    ParticleStore s = ps;
    apply_permutation(s, shuffle, scratch);
    return s;
  }();
  apply_permutation(ps, nb.sort_permutation(ps), scratch);  // grow the buffers
  const AllocProbe probe;
  for (auto _ : state) {
    state.PauseTiming();
    // the positions decide the order; the other arrays are moved along whatever they hold
    std::copy(shuffled.x.begin(), shuffled.x.end(), ps.x.begin());
    std::copy(shuffled.y.begin(), shuffled.y.end(), ps.y.begin());
    std::copy(shuffled.z.begin(), shuffled.z.end(), ps.z.begin());
    state.ResumeTiming();
    apply_permutation(ps, nb.sort_permutation(ps), scratch);
  }
  probe.check(state);
  const double n = static_cast<double>(ps.size());
  state.counters["ns_per_particle"] = benchmark::Counter(
      n * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// the pass times (s) of ex so far, by name
double pass_seconds(const Executor& ex, const char* name) {
  for (const PassStat& st : ex.stats())
    if (st.name == name) return st.seconds;
  return 0.0;
}

void sph_cycle(benchmark::State& state, const SphOptions& opt) {
  ParticleStore ps = lattice_particles(state.range(0));
  Executor& ex = executor(static_cast<int>(state.range(1)));
  // rotation about the block's centre axis along z, plus noise
  double cx = 0.0, cy = 0.0;
  for (std::size_t i = 0; i < ps.size(); ++i) cx += ps.x[i], cy += ps.y[i];
  cx /= static_cast<double>(ps.size());
  cy /= static_cast<double>(ps.size());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  const double omega = 30.0;  // rad/s
  for (std::size_t i = 0; i < ps.size(); ++i) {
    ps.vx[i] = -omega * (ps.y[i] - cy) + u(rng);
    ps.vy[i] = omega * (ps.x[i] - cx) + u(rng);
    ps.vz[i] = u(rng);
    ps.rho[i] = ps.rho0[i] = 1000.0;
  }
  SphSystem sys(ps, {SphMaterial::from_young(1000.0, 0.05e6, 0.45, "mediastinum")}, opt);
  sys.initialize(ex);
  // Grow the neighbour search's buffers to their maxima over the run, so that the timed loop
  // allocates nothing: the dense cell grid grows with the bounding box (largest at 45 degrees
  // of rotation, +10 % for the noise) and the lists with the neighbour count (a build on the
  // block compressed by 10 % holds 37 % more pairs). The maps are per particle, so the store
  // can be permuted in between.
  const auto map_positions = [&](double angle, double scale) {
    const double c = std::cos(angle), s = std::sin(angle);
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const double x = ps.x[i] - cx, y = ps.y[i] - cy;
      ps.x[i] = cx + scale * (c * x - s * y);
      ps.y[i] = cy + scale * (s * x + c * y);
      ps.z[i] *= scale;
    }
  };
  // (each rebuild in the store's order, or with the cell sort where the options have it)
  map_positions(0.0, 0.9);
  sys.rebuild_neighbours(ex);
  map_positions(0.0, 1.0 / 0.9);
  map_positions(0.7853981633974483, 1.1);
  sys.rebuild_neighbours(ex);
  map_positions(0.0, 1.0 / 1.1);
  map_positions(-0.7853981633974483, 1.0);
  sys.rebuild_neighbours(ex);
  double dt_prev = 0.0;
  std::int64_t cycle = 0;
  const auto one_cycle = [&] {
    sys.compute_forces(ex, dt_prev, cycle, 0.0);
    const double dt = sys.stable_dt();
    sys.integrate(ex, dt_prev, dt);
    dt_prev = dt;
    ++cycle;
  };
  for (int k = 0; k < 30; ++k) one_cycle();  // grows the buffers (and a few rebuilds)
  const std::int64_t builds0 = sys.neighbours().builds();
  // counter <- the executor's pass timers
  struct Counter {
    const char* label;
    std::vector<const char*> passes;
    double t0 = 0.0;
  };
  std::vector<Counter> counters = {{"rate_ns", {"sph.rate"}},
                                   {"force_ns", {"sph.force"}},
                                   {"nbr_ns", {"sph.nbr.order", "sph.nbr.search", "sph.nbr.gather"}},
                                   {"pack_ns", {"sph.pack"}},
                                   {"integrate_ns", {"sph.integrate"}}};
  const auto total = [&](const Counter& c) {
    double t = 0.0;
    for (const char* name : c.passes) t += pass_seconds(ex, name);
    return t;
  };
  for (Counter& c : counters) c.t0 = total(c);
  const AllocProbe probe;
  for (auto _ : state) one_cycle();
  probe.check(state);
  const double n = static_cast<double>(ps.size());
  const double iters = static_cast<double>(state.iterations());
  state.counters["ns_per_particle_cycle"] = benchmark::Counter(
      n * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  for (const Counter& c : counters)
    state.counters[c.label] = 1e9 * (total(c) - c.t0) / (iters * n);
  state.counters["rebuilds_per_cycle"] =
      static_cast<double>(sys.neighbours().builds() - builds0) / iters;
  state.counters["neighbours"] = static_cast<double>(sys.neighbours().num_entries()) / n;
  state.counters["exec_threads"] = static_cast<double>(state.range(1));
}

// the defaults (order-1 correction and artificial stress on) as the solver runs them: the store
// in its lattice fill order (x fastest, z slowest, as scenes/particle_fill.hpp fills a part),
// never sorted by cell
void BM_SphCycle(benchmark::State& state) { sph_cycle(state, SphOptions{}); }

// for comparison: plain SPH (no correction, no artificial stress)
void BM_SphCyclePlain(benchmark::State& state) {
  SphOptions opt;
  opt.gradient_correction = false;
  opt.artificial_stress = false;
  sph_cycle(state, opt);
}

// for comparison: the defaults with the store sorted by cell at set-up and at every rebuild
// (SphOptions::sort_on_rebuild; slower than the fill order at 108 000 particles, bench/README.md)
void BM_SphCycleCellSort(benchmark::State& state) {
  SphOptions opt;
  opt.sort_on_rebuild = true;
  sph_cycle(state, opt);
}

void BM_SphPlate(benchmark::State& state) {
  SphPlateSpec spec;
  spec.layers = static_cast<int>(state.range(0));
  spec.options.cfl = 0.6;  // (the same period as 0.3 to 4 digits: tests/sph_dynamics_test.cpp)
  spec.options.chunk = 64;
  Executor& ex = executor(static_cast<int>(state.range(1)));
  SphPlateResult r;
  for (auto _ : state) r = run_sph_plate(spec, ex);
  state.counters["period_s"] = r.period;
  state.counters["period_theory_s"] = r.period_theory;
  state.counters["period_error_pct"] = 100.0 * (r.period / r.period_theory - 1.0);
  state.counters["cycles"] = static_cast<double>(r.cycles);
  state.counters["real_particles"] = static_cast<double>(r.real_particles);
  state.counters["energy_error"] = r.max_energy_error;
}

}  // namespace

BENCHMARK(BM_SphCycle)
    ->ArgsProduct({{26100, 108000}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SphCyclePlain)
    ->ArgsProduct({{26100}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SphCycleCellSort)
    ->ArgsProduct({{26100, 108000}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SphPlate)
    ->Args({10, 2})
    ->Args({14, 2})
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);
BENCHMARK(BM_SphNeighbourBuild)
    ->Args({26100, 1})
    ->Args({26100, 2})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SphCellSort)->Args({26100, 1})->UseRealTime()->Unit(benchmark::kMicrosecond);

}  // namespace blunt::bench
