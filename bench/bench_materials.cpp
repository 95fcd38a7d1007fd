// bench/bench_materials.cpp -- per-material cost of the element pass and of the whole cycle on a
// 37 000-element block (the SurHUByx brick count), for the four material models of Table 2:
//
//   BM_MaterialUpdate/<material>/<simd|scalar>/<threads>   hex.internal_force, ns per element
//   BM_MaterialCycle/<material>/<threads>                  Solver::step(), ns per element-cycle
//
// Materials (read from scenes/materials/library.toml, Chaufer et al. 2023 Table 2):
//   elastic       elastomer cartilage, E 16 MPa, nu 0.35
//   johnson_cook  polyurethane resin, E 2225 MPa, yield 16.5 MPa; every other element starts
//                 beyond yield (plastic lanes), the others elastic: a mix within every SIMD batch.
//                 The return is branch-free (a fixed number of Newton steps on every lane), so
//                 the cost does not depend on the mix.
//   ogden         vinyl skin, 2 terms, nu 0.499 (stiffness hourglass)
//   visco_ogden   SEBS organ gel, 2 Ogden + 2 Prony terms, nu 0.495 (stiffness hourglass)
//   elastic_physical_hg  the elastic one with the physical hourglass form (kernels/hourglass.hpp)
//                 instead of the viscous one: the form's cost
//
//   BM_MaterialPair/<check>/<threads>   the two sides of one issue-3 check timed alternately in
//                 the same loop (per iteration, one untimed and 3 timed passes of each): counters `ratio` (the sum of
//                 the numerator's times over the sum of the denominator's) and `ratio_median`
//                 (the median of the per-iteration ratios), `num_ns` and `den_ns` (ns per
//                 element). Why: this VM's speed drifts by 20-30 % over minutes, and the two
//                 benchmarks of a ratio timed a minute apart carry that drift; timed in
//                 alternation they see the same host.
//     simd_over_scalar_elastic   scalar update / SIMD update, elastic   (target >= 3)
//     simd_over_scalar_ogden     scalar update / SIMD update, Ogden     (target >= 3)
//     jc_over_elastic            Johnson-Cook update / elastic update, SIMD (target <= 1.5)
//     ogden_over_elastic_cycle   Ogden cycle / elastic cycle            (target <= 2)
// Targets (issue 3, bench/README.md): SIMD >= 3x scalar for elastic and Ogden; Johnson-Cook
// within 1.5x of elastic; the Ogden cycle within 2x of the elastic cycle.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <functional>
#include <map>
#include <stdexcept>
#include <memory>
#include <string>
#include <vector>

#include "bench/bench_common.hpp"
#include "engine/passes.hpp"
#include "engine/solver.hpp"
#include "io/materials.hpp"
#include "scenes/block.hpp"

namespace blunt::bench {
namespace {

constexpr double kDt = 1e-9;  // s, as in bench_passes.cpp

const char* const kNames[] = {"elastic", "johnson_cook", "ogden", "visco_ogden",
                              "elastic_physical_hg"};
constexpr int kPhysical = 4;  // the index of the physical-form variant

// The library entry each benchmark material is (scenes/materials/library.toml), read once.
const char* const kEntries[] = {"elastomer_cartilage", "resin_bone", "vinyl_skin",
                                "sebs_organ_gel", "elastomer_cartilage"};

MaterialParams material(int which) {
  static const std::vector<MaterialSpec> lib = read_material_library(default_material_library());
  for (const MaterialSpec& m : lib)
    if (m.name == kEntries[which]) return m.params;
  throw std::runtime_error(std::string("no library material ") + kEntries[which]);
}

struct Cached {
  Model model;
  AlignedVector<double> state0;  // the initial material state
  std::array<double, 3> extent{};
};

Cached& cached(int which) {
  static std::map<int, std::unique_ptr<Cached>> cache;
  auto it = cache.find(which);
  if (it == cache.end()) {
    const std::array<int, 3> div = block_divisions(kThoraxElements);
    auto c = std::make_unique<Cached>();
    c->extent = {kEdge * div[0], kEdge * div[1], kEdge * div[2]};
    const MaterialParams mat = material(which);
    ModelBuilder b;
    HexControl ctl;
    ctl.hourglass = which == kPhysical ? HourglassParams{0.0, 0.0, 1.0} : default_hourglass(mat);
    const int part = b.add_part("block", kNames[which], mat, ctl);
    add_block(b, part, {0.0, 0.0, 0.0}, c->extent, div);
    c->model = b.build();
    c->state0 = c->model.groups[0].mat_state;
    it = cache.emplace(which, std::move(c)).first;
  }
  return *it->second;
}

// The state of bench_common's reset_state() with the material state restored; for
// Johnson-Cook, every other element starts at 1.2 times the yield stress in uniaxial tension.
Model& reset(int which) {
  Cached& c = cached(which);
  Model& m = c.model;
  reset_block_state(m, c.extent);
  HexGroup& g = m.groups[0];
  std::copy(c.state0.begin(), c.state0.end(), g.mat_state.begin());  // no allocation
  if (which == 1)
    for (std::size_t e = 0; e < g.num_elem; e += 2)
      g.sig[0][e] = 1.2 * std::get<JohnsonCookParams>(material(1)).a;
  return m;
}

// One pass (or cycle) of a benchmark's model as a callable: the update benchmark's, and each side
// of a paired check.
using PassFn = std::function<void()>;

// The element pass of material `which` (SIMD or scalar) on its cached block, as a callable.
// `res` must outlive the callable. Returns an empty callable (and sets the error) if the warm-up
// pass inverts an element.
PassFn update_pass(benchmark::State& state, Executor& ex, int which, bool use_simd,
                   std::vector<HexChunkResult>& res) {
  Model& m = reset(which);
  res.assign(m.hex_chunks.size(), HexChunkResult{});
  HexChunkResult* r = res.data();
  const int pass = ex.pass_id("hex.internal_force");
  // why a std::function here: Executor::run takes one, and converting a lambda at every call
  // would allocate inside the timed loop
  const std::function<void(std::size_t)> body = [&m, r, use_simd](std::size_t c) {
    hex_force_chunk(m, m.hex_chunks[c], kDt, r[c], use_simd);
  };
  PassFn fn = [&ex, &m, pass, body, r] {
    ex.run(pass, m.hex_chunks.size(), body);
    benchmark::DoNotOptimize(r);
    benchmark::ClobberMemory();
  };
  fn();  // warm-up
  for (const HexChunkResult& x : res)
    if (x.bad >= 0) {
      state.SkipWithError("inverted element in the benchmark state");
      return {};
    }
  return fn;
}

void BM_MaterialUpdate(benchmark::State& state, int which, bool use_simd) {
  Executor& ex = executor(static_cast<int>(state.range(0)));
  std::vector<HexChunkResult> res;
  const PassFn pass = update_pass(state, ex, which, use_simd, res);
  if (!pass) return;  // the error is set
  const AllocProbe probe;
  for (auto _ : state) pass();
  probe.check(state);
  set_element_counters(state, kThoraxElements);
  state.counters["exec_threads"] = static_cast<double>(state.range(0));
}

// A solver of material which's block, two cycles in (the benchmarks' common start).
std::unique_ptr<Solver> cycle_solver(Executor& ex, int which) {
  SolverOptions opt;
  opt.t_end = 1e6;  // s: never reached
  auto solver = std::make_unique<Solver>(reset(which), ex, opt);
  solver->step();
  solver->step();
  return solver;
}

void BM_MaterialCycle(benchmark::State& state, int which) {
  Executor& ex = executor(static_cast<int>(state.range(0)));
  try {
    const std::unique_ptr<Solver> solver = cycle_solver(ex, which);
    ex.reset_stats();
    const AllocProbe probe;
    for (auto _ : state) solver->step();
    probe.check(state);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  set_element_counters(state, kThoraxElements);
  state.counters["exec_threads"] = static_cast<double>(state.range(0));
  const double it = static_cast<double>(state.iterations());
  for (const PassStat& p : ex.stats())
    if (p.calls > 0) state.counters["pass_us/" + p.name] = p.seconds * 1e6 / it;
}

// Passes of each side timed per iteration, after one untimed pass of that side: the two
// models together do not fit in the caches, so a side's first pass after the other's would pay
// for refilling them, which a stand-alone benchmark of that side does not.
constexpr int kTimedPasses = 3;

enum class PairKind { kUpdate, kCycle };
struct PairSpec {
  const char* name;
  PairKind kind;
  int num, den;          // material indices (kNames)
  bool num_simd, den_simd;
};
const PairSpec kPairs[] = {
    {"simd_over_scalar_elastic", PairKind::kUpdate, 0, 0, false, true},
    {"simd_over_scalar_ogden", PairKind::kUpdate, 2, 2, false, true},
    {"jc_over_elastic", PairKind::kUpdate, 1, 0, true, true},
    {"ogden_over_elastic_cycle", PairKind::kCycle, 2, 0, true, true},
};

void BM_MaterialPair(benchmark::State& state, const PairSpec& spec) {
  using Clock = std::chrono::steady_clock;
  Executor& ex = executor(static_cast<int>(state.range(0)));
  std::vector<HexChunkResult> res_num, res_den;
  std::unique_ptr<Solver> s_num, s_den;
  PassFn num, den;
  try {
    if (spec.kind == PairKind::kUpdate) {
      num = update_pass(state, ex, spec.num, spec.num_simd, res_num);
      // why not reset(den) when num == den: update_pass resets the shared model; the scalar
      // and SIMD paths then run on the same state, which is what the check compares
      den = update_pass(state, ex, spec.den, spec.den_simd, res_den);
    } else {
      s_num = cycle_solver(ex, spec.num);
      s_den = cycle_solver(ex, spec.den);
      num = [&s_num] { s_num->step(); };
      den = [&s_den] { s_den->step(); };
    }
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  if (!num || !den) return;  // the error is set
  std::vector<double> ratios;
  ratios.reserve(static_cast<std::size_t>(state.max_iterations));
  double t_num = 0.0, t_den = 0.0;  // s
  try {
    const AllocProbe probe;
    for (auto _ : state) {
      num();  // untimed: refills the caches the other side's passes evicted
      const Clock::time_point t0 = Clock::now();
      for (int k = 0; k < kTimedPasses; ++k) num();
      const Clock::time_point t1 = Clock::now();
      den();  // untimed, likewise
      const Clock::time_point t2 = Clock::now();
      for (int k = 0; k < kTimedPasses; ++k) den();
      const Clock::time_point t3 = Clock::now();
      const double a = std::chrono::duration<double>(t1 - t0).count();
      const double b = std::chrono::duration<double>(t3 - t2).count();
      t_num += a;
      t_den += b;
      ratios.push_back(a / b);
      state.SetIterationTime(a + b);
    }
    probe.check(state);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  if (ratios.empty() || t_den <= 0.0) return;
  const auto mid = ratios.begin() + static_cast<std::ptrdiff_t>(ratios.size() / 2);
  std::nth_element(ratios.begin(), mid, ratios.end());
  const double n = static_cast<double>(ratios.size()) * kTimedPasses *
                   static_cast<double>(kThoraxElements);
  state.counters["ratio"] = t_num / t_den;
  state.counters["ratio_median"] = *mid;
  state.counters["num_ns"] = 1e9 * t_num / n;
  state.counters["den_ns"] = 1e9 * t_den / n;
  state.counters["exec_threads"] = static_cast<double>(state.range(0));
}

const bool kRegistered = [] {
  for (const PairSpec& p : kPairs) {
    const std::string name = std::string("BM_MaterialPair/") + p.name;
    benchmark::RegisterBenchmark(name.c_str(), BM_MaterialPair, p)
        ->Arg(1)
        ->Arg(2)
        ->UseManualTime()
        ->Unit(benchmark::kMicrosecond);
  }
  for (int which = 0; which <= kPhysical; ++which) {
    for (bool simd : {true, false}) {
      const std::string name = std::string("BM_MaterialUpdate/") + kNames[which] +
                               (simd ? "/simd" : "/scalar");
      benchmark::RegisterBenchmark(name.c_str(), BM_MaterialUpdate, which, simd)
          ->Arg(1)
          ->Arg(2)
          ->UseRealTime()
          ->Unit(benchmark::kMicrosecond);
    }
    const std::string name = std::string("BM_MaterialCycle/") + kNames[which];
    benchmark::RegisterBenchmark(name.c_str(), BM_MaterialCycle, which)
        ->Arg(1)
        ->Arg(2)
        ->UseRealTime()
        ->Unit(benchmark::kMicrosecond);
  }
  return true;
}();

}  // namespace
}  // namespace blunt::bench
