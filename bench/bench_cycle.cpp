// bench/bench_cycle.cpp -- the whole central-difference cycle, Solver::step(), on a steel block:
//
//   BM_WholeCycle/<elements>/<threads>   element forces + failure check + dt + assembly +
//                                        velocity targets + integration + energy partial sums
//
// Besides ns_per_elem_cycle and Melem_per_s it reports cycles_per_s and, for every pass the
// executor timed inside the loop, "pass_ns/<pass name>" (wall ns per element-cycle), so the
// dashboard shows where a cycle goes whatever passes the solver is made of.
// The target (bench/README.md): 37 000 elements, 2 threads, <= 40 ns per element-cycle, and
// >= 1.8x faster than 1 thread.
#include <benchmark/benchmark.h>

#include <exception>

#include "bench/bench_common.hpp"
#include "engine/solver.hpp"

namespace blunt::bench {
namespace {

void BM_WholeCycle(benchmark::State& state) {
  const std::int64_t ne = state.range(0);
  Model& m = block_model(ne);
  Executor& ex = executor(static_cast<int>(state.range(1)));
  reset_state(m);
  SolverOptions opt;
  opt.t_end = 1.0;  // s: far beyond any number of benchmark cycles, so the run never finishes
  Solver solver(m, ex, opt);
  try {
    // why: the first step also records the reference energy; keep it out of the timing
    solver.step();
    solver.step();
    ex.reset_stats();
    const AllocProbe probe;
    for (auto _ : state) {
      solver.step();
    }
    probe.check(state);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  if (state.error_occurred()) return;
  if (solver.finished()) {
    state.SkipWithError("the solver reached t_end during the benchmark");
    return;
  }
  set_element_counters(state, ne);
  state.counters["exec_threads"] = static_cast<double>(state.range(1));
  state.counters["cycles_per_s"] =
      benchmark::Counter(1.0, benchmark::Counter::kIsIterationInvariantRate);
  const double per = 1e9 / (static_cast<double>(state.iterations()) * static_cast<double>(ne));
  for (const PassStat& p : ex.stats())
    if (p.calls > 0) state.counters["pass_ns/" + p.name] = p.seconds * per;
}

}  // namespace

BENCHMARK(BM_WholeCycle)->Apply(apply_sweep);

}  // namespace blunt::bench
