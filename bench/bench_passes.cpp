// bench/bench_passes.cpp -- one pass of the central-difference cycle per benchmark, run through
// the executor exactly as the solver runs it (same chunks, same task bodies):
//
//   BM_HexForce/<elements>/<threads>    hex.internal_force (elastic steel, viscous hourglass)
//   BM_Assembly/<elements>/<threads>    node.assemble (corner forces -> nodal forces, CSR gather)
//   BM_Integrate/<elements>/<threads>   node.integrate (v += dt a, x += dt v, energy partials)
//
// Counters are per element even for the node passes, so all passes add up to the whole cycle.
#include <benchmark/benchmark.h>

#include <functional>
#include <vector>

#include "bench/bench_common.hpp"
#include "engine/passes.hpp"

namespace blunt::bench {
namespace {

constexpr double kDt = 1e-9;  // s, small so that repeated passes leave the state near-constant

struct PassSetup {
  Model& model;
  Executor& exec;
  std::vector<HexChunkResult> hex_results;
  std::vector<NodeChunkResult> node_results;

  explicit PassSetup(benchmark::State& state)
      : model(block_model(state.range(0))), exec(executor(static_cast<int>(state.range(1)))) {
    reset_state(model);
    hex_results.resize(model.hex_chunks.size());
    node_results.resize(model.num_node_chunks);
  }

  // One element pass and one assembly: non-zero corner forces, stresses and nodal forces.
  // Returns false (and flags the benchmark) when the state is not the intended one.
  bool prime(benchmark::State& state) {
    for (std::size_t c = 0; c < model.hex_chunks.size(); ++c)
      hex_force_chunk(model, model.hex_chunks[c], kDt, hex_results[c]);
    for (std::size_t c = 0; c < model.num_node_chunks; ++c) node_assemble_chunk(model, c);
    for (const HexChunkResult& r : hex_results)
      if (r.bad >= 0) {
        state.SkipWithError("inverted element in the benchmark state");
        return false;
      }
    if (!(hourglass_energy(model) > 0.0)) {
      state.SkipWithError("benchmark state does not excite the hourglass modes");
      return false;
    }
    return true;
  }

  // The timed loop shared by the pass benchmarks: one warm-up call, then one pass per iteration,
  // no heap allocation allowed inside, counters per element.
  void time_pass(benchmark::State& state, int pass, std::size_t n,
                 const std::function<void(std::size_t)>& body, const void* results) {
    time_executor_pass(state, exec, pass, n, body, results);
    set_element_counters(state, state.range(0));
    state.counters["exec_threads"] = static_cast<double>(state.range(1));
  }
};

void BM_HexForce(benchmark::State& state) {
  PassSetup s(state);
  if (!s.prime(state)) return;
  const int pass = s.exec.pass_id("hex.internal_force");
  Model& m = s.model;
  HexChunkResult* res = s.hex_results.data();
  // why: built once, so that run() does not construct a std::function (and allocate) per call
  const std::function<void(std::size_t)> body = [&m, res](std::size_t c) {
    hex_force_chunk(m, m.hex_chunks[c], kDt, res[c]);
  };
  const std::size_t n = m.hex_chunks.size();
  s.time_pass(state, pass, n, body, res);
}

void BM_Assembly(benchmark::State& state) {
  PassSetup s(state);
  if (!s.prime(state)) return;
  const int pass = s.exec.pass_id("node.assemble");
  Model& m = s.model;
  const std::function<void(std::size_t)> body = [&m](std::size_t c) { node_assemble_chunk(m, c); };
  const std::size_t n = m.num_node_chunks;
  s.time_pass(state, pass, n, body, nullptr);
}

void BM_Integrate(benchmark::State& state) {
  PassSetup s(state);
  if (!s.prime(state)) return;
  const int pass = s.exec.pass_id("node.integrate");
  Model& m = s.model;
  NodeChunkResult* res = s.node_results.data();
  const std::function<void(std::size_t)> body = [&m, res](std::size_t c) {
    node_integrate_chunk(m, c, kDt, kDt, res[c]);
  };
  const std::size_t n = m.num_node_chunks;
  s.time_pass(state, pass, n, body, res);
}

}  // namespace

BENCHMARK(BM_HexForce)->Apply(apply_sweep);
BENCHMARK(BM_Assembly)->Apply(apply_sweep);
BENCHMARK(BM_Integrate)->Apply(apply_sweep);

}  // namespace blunt::bench
