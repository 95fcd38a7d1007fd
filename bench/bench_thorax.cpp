// bench/bench_thorax.cpp -- the whole cycle of the default procedural thorax (scenes/thorax.hpp)
// under the Bir case-A projectile, the model users run (issue 7, Sec. 6; issue 9 Sec. 6), in both
// variants:
//
//   BM_ThoraxCycle/<variant>/<threads>   Solver::step() of scenes/thorax_coarse_impact.toml's
//                              set-up at the default resolution: elements, SPH, contacts, ties,
//                              rigid body. variant: surhubyx (about 37 000 hexahedra and 26 000
//                              SPH particles) or hubyx (about 36 400 hexahedra, 16 000 shells and
//                              111 500 particles); the mediastinum's forces every 8 cycles, as
//                              in the Bir scenes (SphOptions::subcycles; since 2026-12-22, so
//                              earlier results evaluated them every cycle)
//
// Counters: ns_per_cycle (wall), pass_us/<pass> (wall microseconds per cycle, for every pass the
// executor timed), elements, particles, ns_per_elem_cycle (the cycle over the element count) and
// ns_per_item_cycle (over elements + particles).
#include <benchmark/benchmark.h>

#include <exception>
#include <map>
#include <memory>
#include <string>

#include "bench/bench_common.hpp"
#include "engine/solver.hpp"
#include "io/scene_reader.hpp"

namespace blunt::bench {
namespace {

struct ThoraxBench {
  BuiltScene scene;
  Model pristine;  // the model before any step (the run changes its state)
};

ThoraxBench& thorax_scene(const std::string& variant) {
  static std::map<std::string, std::unique_ptr<ThoraxBench>> cache;
  std::unique_ptr<ThoraxBench>& tb = cache[variant];
  if (!tb) {
    const SceneSpec spec = read_scene_string(R"(
[scene]
title = "benchmark: default thorax, 140 g at 20 m/s"
[thorax]
resolution = "default"
variant = ")" + variant + R"("
[thorax.impactor]
mass = "140 g"
speed = "20 m/s"
diameter = "37 mm"
length = "100 mm"
[sph]
subcycles = 8
[run]
end_time = "6 ms"
)",
                                             "bench_thorax.toml");
    tb = std::make_unique<ThoraxBench>();
    tb->scene = build_scene(spec);
    tb->pristine = tb->scene.model;
  }
  return *tb;
}

void BM_ThoraxCycle(benchmark::State& state, const std::string& variant) {
  Executor& ex = executor(static_cast<int>(state.range(0)));
  std::unique_ptr<Solver> solver;
  std::size_t ne = 0, np = 0;
  try {
    // a fresh copy of the model each time: the run changes its state
    ThoraxBench& tb = thorax_scene(variant);
    static Model m;
    m = tb.pristine;
    ne = m.num_elements();
    np = m.particles.size();
    solver = std::make_unique<Solver>(m, ex, tb.scene.options);
    // why: the first steps record the reference energy and build the contact and neighbour
    // searches; keep them out of the timing
    for (int i = 0; i < 3; ++i) solver->step();
    ex.reset_stats();
    for (auto _ : state) solver->step();
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  if (solver->finished()) {
    state.SkipWithError("the run reached its end time during the benchmark");
    return;
  }
  const double it = static_cast<double>(state.iterations());
  state.counters["exec_threads"] = static_cast<double>(state.range(0));
  state.counters["elements"] = static_cast<double>(ne);
  state.counters["particles"] = static_cast<double>(np);
  using C = benchmark::Counter;
  const auto per = [](double n) { return C(n * 1e-9, C::kIsIterationInvariantRate | C::kInvert); };
  state.counters["ns_per_cycle"] = per(1.0);
  state.counters["ns_per_elem_cycle"] = per(static_cast<double>(ne));
  state.counters["ns_per_item_cycle"] = per(static_cast<double>(ne + np));
  for (const PassStat& p : ex.stats())
    if (p.calls > 0) state.counters["pass_us/" + p.name] = p.seconds * 1e6 / it;
}

}  // namespace

// why registered by name: the variant is a word in the name (BM_ThoraxCycle/hubyx/2), which
// scripts/bench_dashboard.py reads back
const bool kRegistered = [] {
  for (const char* variant : {"surhubyx", "hubyx"})
    benchmark::RegisterBenchmark((std::string("BM_ThoraxCycle/") + variant).c_str(),
                                 [v = std::string(variant)](benchmark::State& st) {
                                   BM_ThoraxCycle(st, v);
                                 })
        ->Arg(1)
        ->Arg(2)
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
  return true;
}();

}  // namespace blunt::bench
