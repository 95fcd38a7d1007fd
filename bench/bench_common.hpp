// bench/bench_common.hpp -- shared set-up of the blunt micro-benchmarks: block models cached per
// element count, a reproducible non-trivial state, executors cached per thread count, and the
// per-element counters every benchmark reports.
//
// Naming: every benchmark is registered with Args({elements, threads}), so its name is
// "BM_<Family>/<elements>/<threads>" (for example BM_WholeCycle/37000/2); dashboards and CI
// checks look benchmarks up by that name.
#pragma once

#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/executor.hpp"
#include "engine/model.hpp"

namespace blunt::bench {

// The SurHUByx thorax brick count; the target is stated for this size.
inline constexpr std::int64_t kThoraxElements = 37000;

// Element counts of the size sweep (10^3 .. 2*10^5, plus the thorax count).
const std::vector<std::int64_t>& element_counts();
// Thread counts of the sweep.
const std::vector<std::int64_t>& thread_counts();

// Block divisions whose product is exactly num_elem, as close to a cube as the factors allow
// (smallest max/min ratio). The block is sized so that every element is a cube of edge kEdge.
std::array<int, 3> block_divisions(std::int64_t num_elem);
inline constexpr double kEdge = 0.01;  // element edge, m

// The cached block model of num_elem steel hexahedra (elastic, viscous hourglass 0.1). Built on
// first use, never inside a timing loop. The returned model is shared by all benchmarks of that
// size: call reset_state() before using it.
Model& block_model(std::int64_t num_elem);

// Puts the model back into its reference state with a smooth, non-linear velocity field
// (|v| ~ 1e-2 m/s, so nothing inverts over many cycles): zero stress, energies and forces,
// positions at x0. The non-linear part excites the hourglass modes, the linear part the stress.
// No allocation.
void reset_state(Model& m);
// The same for any block model of the given extent (m); the material state is left alone.
void reset_block_state(Model& m, const std::array<double, 3>& extent);

// Sum of the hourglass energies of all elements, J (a check that the state is non-trivial).
double hourglass_energy(const Model& m);

// The cached executor of the given thread count (a TBB arena for threads > 1), already warm.
Executor& executor(int threads);

// Adds ns_per_elem_cycle and Melem_per_s to the benchmark's counters. Both are rate counters
// over the benchmark's measured time, which is wall time (every benchmark uses UseRealTime()).
void set_element_counters(benchmark::State& state, std::int64_t num_elem);

// Number of C++ heap allocations (operator new) so far in this process (bench_alloc.cpp).
std::int64_t allocation_count();

// Counts the allocations between its construction and check(); check() turns any allocation
// inside the timed loop into a benchmark error (design.md Sec. 11: allocate once, reuse), so that
// a regression shows in CI instead of as a slow number. Construct it just before the loop.
// (No counter: a constant 0 gives a NaN coefficient of variation, which is not valid JSON.)
class AllocProbe {
 public:
  AllocProbe() : start_(allocation_count()) {}
  void check(benchmark::State& state) const {
    const std::int64_t n = allocation_count() - start_;
    if (n != 0 && !state.error_occurred()) {
      const std::string msg = std::to_string(n) + " heap allocations inside the timed loop (" +
                              std::to_string(state.iterations()) + " iterations)";
      state.SkipWithError(msg.c_str());
    }
  }

 private:
  std::int64_t start_;
};

// The timed loop of a pass benchmark: one warm-up run, then one executor run of body over n tasks
// per iteration, no heap allocation allowed inside (AllocProbe). results: what DoNotOptimize
// keeps alive.
void time_executor_pass(benchmark::State& state, Executor& exec, int pass, std::size_t n,
                        const std::function<void(std::size_t)>& body, const void* results);

// Registers the sweep size x threads on a benchmark (with UseRealTime and the time unit).
void apply_sweep(benchmark::internal::Benchmark* b);

}  // namespace blunt::bench
