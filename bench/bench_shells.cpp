// bench/bench_shells.cpp -- the shell internal-force pass (kernels/shell4.hpp) through the
// executor exactly as the solver runs it (same chunks, same task bodies):
//
//   BM_ShellForce/<threads>   shell.internal_force on a 280 x 280 plate of 78 400 elastic steel
//                             shells (1 mm thick, 5 Gauss points, stiffness hourglass 0.05),
//                             dt = 1 ns; counter ns_per_shell_cycle (wall ns per shell per pass)
//   BM_ShellForceJC/<threads> the same plate in the HUByx-like thorax's cortical bone (library
//                             cortical_bone: Johnson-Cook with erosion, 5 plane-stress return
//                             points), which its rib, sternum and spine shells are; the state
//                             stays elastic (below yield), as it does in nearly all of those
//                             shells during a Bir case
//
// The state is non-trivial: in-plane shear and a bending wave (translations and rotations), small
// enough that nothing degenerates over many passes.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <functional>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "bench/bench_common.hpp"
#include "engine/passes.hpp"
#include "io/materials.hpp"
#include "scenes/shapes.hpp"

namespace blunt::bench {
namespace {

constexpr int kPlateDiv = 280;  // 78 400 shells
constexpr double kCell = 5e-3;  // m

enum class PlateMaterial { kSteel, kCorticalBone };

Model& plate_model(PlateMaterial which) {
  static std::unique_ptr<Model> models[2];
  std::unique_ptr<Model>& m = models[which == PlateMaterial::kSteel ? 0 : 1];
  if (!m) {
    ModelBuilder b;
    ShellControl ctl;
    ctl.thickness = 1e-3;
    int p = 0;
    if (which == PlateMaterial::kSteel) {
      p = b.add_shell_part("plate", "steel", ElasticParams::from_young(7850, 210e9, 0.3), ctl);
    } else {
      const std::vector<MaterialSpec> lib = read_material_library(default_material_library());
      const auto it = std::find_if(lib.begin(), lib.end(),
                                   [](const MaterialSpec& s) { return s.name == "cortical_bone"; });
      if (it == lib.end()) throw std::runtime_error("no library material cortical_bone");
      p = b.add_shell_part("plate", it->name, it->params, ctl);
    }
    const double l = kPlateDiv * kCell;
    add_plate(b, p, {0, 0, 0}, {l, 0, 0}, {0, l, 0}, kPlateDiv, kPlateDiv);
    m = std::make_unique<Model>(b.build());
  }
  return *m;
}

void reset_plate(Model& m) {
  const double k = 2.0 * std::numbers::pi / (kPlateDiv * kCell / 4.0);
  NodeStore& n = m.nodes;
  for (std::size_t i = 0; i < n.size(); ++i) {
    n.x[i] = n.x0[i];
    n.y[i] = n.y0[i];
    n.z[i] = n.z0[i];
    n.vx[i] = 1e-2 * n.y0[i];
    n.vy[i] = 5e-3 * std::sin(k * n.x0[i]);
    n.vz[i] = 1e-2 * std::sin(k * n.x0[i]) * std::cos(k * n.y0[i]);
  }
  RotationStore& r = m.rot;
  for (std::size_t d = 0; d < r.size(); ++d) {
    const auto i = static_cast<std::size_t>(r.node[d]);
    r.wx[d] = -1e-2 * k * std::sin(k * n.x0[i]) * std::sin(k * n.y0[i]);
    r.wy[d] = -1e-2 * k * std::cos(k * n.x0[i]) * std::cos(k * n.y0[i]);
    r.wz[d] = 0.0;
  }
  for (ShellGroup& g : m.shells) {
    std::fill(g.state.begin(), g.state.end(), 0.0);
    // the initial state of each material (the Johnson-Cook points start alive, at room
    // temperature)
    std::visit(
        [&g](const auto& mat) {
          if constexpr (kShellMaterial<std::decay_t<decltype(mat)>>) {
            std::vector<double> s0(static_cast<std::size_t>(g.control.layout.count));
            shell_initial_state(mat, g.control.layout, s0.data());
            for (std::size_t e = 0; e < g.num_elem; ++e)
              for (int i = 0; i < g.control.layout.count; ++i)
                g.at(i, e) = s0[static_cast<std::size_t>(i)];
          }
        },
        g.material);
    std::fill(g.e_int.begin(), g.e_int.end(), 0.0);
    std::fill(g.e_hg.begin(), g.e_hg.end(), 0.0);
  }
}

void BM_ShellForce(benchmark::State& state, PlateMaterial which) {
  Model* mp = nullptr;
  try {
    mp = &plate_model(which);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  Model& m = *mp;
  Executor& ex = executor(static_cast<int>(state.range(0)));
  reset_plate(m);
  std::vector<ShellChunkResult> res(m.shell_chunks.size());
  const int pass = ex.pass_id("shell.internal_force");
  ShellChunkResult* rp = res.data();
  // why: built once, so that run() does not construct a std::function (and allocate) per call
  const std::function<void(std::size_t)> body = [&m, rp](std::size_t c) {
    shell_force_chunk(m, m.shell_chunks[c], 1e-9, rp[c]);
  };
  const std::size_t n = m.shell_chunks.size();
  time_executor_pass(state, ex, pass, n, body, rp);
  for (const ShellChunkResult& r : res)
    if (r.bad >= 0 && !state.error_occurred())
      state.SkipWithError("degenerate shell in the benchmark");
  using benchmark::Counter;
  const double ns = static_cast<double>(m.num_shells());
  state.counters["ns_per_shell_cycle"] =
      Counter(ns * 1e-9, Counter::kIsIterationInvariantRate | Counter::kInvert);
  state.counters["shells"] = Counter(ns);
  state.counters["exec_threads"] = static_cast<double>(state.range(0));
}

}  // namespace

// BM_ShellForce (elastic steel) and BM_ShellForceJC (cortical bone), 1 and 2 threads
const bool kRegistered = [] {
  for (const auto& [name, which] : {std::pair{"BM_ShellForce", PlateMaterial::kSteel},
                                    std::pair{"BM_ShellForceJC", PlateMaterial::kCorticalBone}})
    benchmark::RegisterBenchmark(name, BM_ShellForce, which)
        ->Arg(1)
        ->Arg(2)
        ->UseRealTime()
        ->Unit(benchmark::kMicrosecond);
  return true;
}();

}  // namespace blunt::bench
