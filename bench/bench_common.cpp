#include "bench/bench_common.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

#include "kernels/hex8_element.hpp"
#include "kernels/materials/elastic.hpp"
#include "scenes/block.hpp"

namespace blunt::bench {

const std::vector<std::int64_t>& element_counts() {
  static const std::vector<std::int64_t> counts = {1000,  8000,   27000, kThoraxElements,
                                                   64000, 125000, 200000};
  return counts;
}

const std::vector<std::int64_t>& thread_counts() {
  static const std::vector<std::int64_t> threads = {1, 2};
  return threads;
}

std::array<int, 3> block_divisions(std::int64_t num_elem) {
  if (num_elem < 1) throw std::invalid_argument("block_divisions: element count must be >= 1");
  std::array<std::int64_t, 3> best = {1, 1, num_elem};
  double best_ratio = static_cast<double>(num_elem);
  for (std::int64_t a = 1; a * a * a <= num_elem; ++a) {
    if (num_elem % a != 0) continue;
    const std::int64_t rest = num_elem / a;
    for (std::int64_t b = a; b * b <= rest; ++b) {
      if (rest % b != 0) continue;
      const std::int64_t c = rest / b;  // a <= b <= c
      const double ratio = static_cast<double>(c) / static_cast<double>(a);
      if (ratio < best_ratio) {
        best_ratio = ratio;
        best = {a, b, c};
      }
    }
  }
  // Largest extent along x (nodes are numbered x fastest, so rows are long and contiguous).
  return {static_cast<int>(best[2]), static_cast<int>(best[1]), static_cast<int>(best[0])};
}

namespace {

struct CachedModel {
  Model model;
  std::array<double, 3> extent{};  // block size, m
};

std::map<std::int64_t, std::unique_ptr<CachedModel>>& model_cache() {
  static std::map<std::int64_t, std::unique_ptr<CachedModel>> cache;
  return cache;
}

// Block extents of a cached model, looked up by the model's address (for reset_state()).
const CachedModel* find_cached(const Model& m) {
  for (const auto& [n, c] : model_cache())
    if (&c->model == &m) return c.get();
  return nullptr;
}

}  // namespace

Model& block_model(std::int64_t num_elem) {
  auto& cache = model_cache();
  auto it = cache.find(num_elem);
  if (it == cache.end()) {
    const std::array<int, 3> div = block_divisions(num_elem);
    const std::array<double, 3> size = {kEdge * div[0], kEdge * div[1], kEdge * div[2]};
    // Steel: 7850 kg/m^3, 210 GPa, nu = 0.3; viscous hourglass control 0.1, default bulk viscosity.
    const ElasticParams steel = ElasticParams::from_young(7850.0, 210e9, 0.3);
    HexControl ctl;
    ctl.hourglass = {0.1, 0.0};
    auto entry = std::make_unique<CachedModel>();
    entry->model = make_block_model(div, size, steel, ctl);
    entry->extent = size;
    if (static_cast<std::int64_t>(entry->model.num_elements()) != num_elem)
      throw std::logic_error("block model has " + std::to_string(entry->model.num_elements()) +
                             " elements, expected " + std::to_string(num_elem));
    it = cache.emplace(num_elem, std::move(entry)).first;
  }
  return it->second->model;
}

void reset_state(Model& m) {
  const CachedModel* c = find_cached(m);
  reset_block_state(m, c ? c->extent : std::array<double, 3>{1.0, 1.0, 1.0});
}

void reset_block_state(Model& m, const std::array<double, 3>& ext) {
  NodeStore& n = m.nodes;
  const double kx = 2.0 * std::numbers::pi / ext[0];
  const double ky = 2.0 * std::numbers::pi / ext[1];
  const double kz = 2.0 * std::numbers::pi / ext[2];
  const double shear = 1e-2;  // 1/s, linear part: stress
  const double wave = 5e-3;   // m/s, non-linear part: hourglass modes
  for (std::size_t i = 0; i < n.size(); ++i) {
    n.x[i] = n.x0[i];
    n.y[i] = n.y0[i];
    n.z[i] = n.z0[i];
    const double x = n.x0[i], y = n.y0[i], z = n.z0[i];
    n.vx[i] = shear * y + wave * std::sin(kx * x) * std::sin(ky * y) * std::sin(kz * z);
    n.vy[i] = shear * z + wave * std::cos(kx * x) * std::sin(ky * y);
    n.vz[i] = shear * x + wave * std::sin(kx * x + kz * z);
    n.fx[i] = n.fy[i] = n.fz[i] = 0.0;
    n.rx[i] = n.ry[i] = n.rz[i] = 0.0;
  }
  for (HexGroup& g : m.groups) {
    for (auto& s : g.sig) std::fill(s.begin(), s.end(), 0.0);
    for (auto& s : g.hgs) std::fill(s.begin(), s.end(), 0.0);
    std::fill(g.e_int.begin(), g.e_int.end(), 0.0);
    std::fill(g.e_hg.begin(), g.e_hg.end(), 0.0);
    std::copy(g.vol0.begin(), g.vol0.end(), g.vol.begin());
  }
  std::fill(m.cfx.begin(), m.cfx.end(), 0.0);
  std::fill(m.cfy.begin(), m.cfy.end(), 0.0);
  std::fill(m.cfz.begin(), m.cfz.end(), 0.0);
}

double hourglass_energy(const Model& m) {
  double e = 0.0;
  for (const HexGroup& g : m.groups)
    for (std::size_t i = 0; i < g.num_elem; ++i) e += g.e_hg[i];
  return e;
}

Executor& executor(int threads) {
  static std::map<int, std::unique_ptr<Executor>> cache;
  auto it = cache.find(threads);
  if (it == cache.end()) {
    auto ex = std::make_unique<Executor>(threads);
    // why: the TBB arena starts its workers lazily; start them outside any timing loop
    const int warm = ex->pass_id("bench.warmup");
    ex->run(warm, 64, [](std::size_t) {});
    it = cache.emplace(threads, std::move(ex)).first;
  }
  return *it->second;
}

void set_element_counters(benchmark::State& state, std::int64_t num_elem) {
  using benchmark::Counter;
  const double ne = static_cast<double>(num_elem);
  // rate = ne * iterations / seconds; inverted and scaled: wall ns per element per iteration
  state.counters["ns_per_elem_cycle"] =
      Counter(ne * 1e-9, Counter::kIsIterationInvariantRate | Counter::kInvert);
  state.counters["Melem_per_s"] = Counter(ne * 1e-6, Counter::kIsIterationInvariantRate);
  state.counters["elements"] = Counter(ne);
}

void time_executor_pass(benchmark::State& state, Executor& exec, int pass, std::size_t n,
                        const std::function<void(std::size_t)>& body, const void* results) {
  exec.run(pass, n, body);  // warm-up
  const AllocProbe probe;
  for (auto _ : state) {
    exec.run(pass, n, body);
    benchmark::DoNotOptimize(results);
    benchmark::ClobberMemory();
  }
  probe.check(state);
}

void apply_sweep(benchmark::internal::Benchmark* b) {
  b->ArgsProduct({element_counts(), thread_counts()})->UseRealTime()->Unit(benchmark::kMicrosecond);
}

}  // namespace blunt::bench
