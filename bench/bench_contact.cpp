// bench/bench_contact.cpp -- the cost of node-to-segment contact (engine/contact.hpp) in a whole
// cycle: two elastic steel blocks, 40 x 37 x 12 and 40 x 37 x 13 elements (37 000 in all),
// touching on a 40 x 37 face and pressed together (initial velocities, outer faces driven), two-way
// contact between all their exterior surfaces (about 10 000 slave nodes):
//
//   BM_ContactCycle/37000/<threads>   Solver::step(); counters pass_ns/<pass> per element-cycle,
//                                      contact_ns_per_slave (contact passes per slave node) and
//                                      contact_over_hex (contact passes / hex.internal_force)
//   BM_ContactSearch/37000/<threads>  the broad phase alone (surface_contact_search of both
//                                      contacts: boxes, binning, candidates, references) at the
//                                      initial positions; counter ns_per_slave (per search)
// Target (issue 4): the contact passes cost at most 30 % of the hex internal-force pass.
#include <benchmark/benchmark.h>

#include <cmath>
#include <exception>
#include <memory>

#include "bench/bench_common.hpp"
#include "engine/contact.hpp"
#include "engine/solver.hpp"
#include "scenes/block.hpp"

namespace blunt::bench {
namespace {

struct ContactModel {
  Model model;
  std::size_t slaves = 0;
};

ContactModel& contact_model() {
  static std::unique_ptr<ContactModel> c;
  if (!c) {
    c = std::make_unique<ContactModel>();
    ModelBuilder b;
    HexControl ctl;
    ctl.hourglass = {0.1, 0.0};
    const ElasticParams steel = ElasticParams::from_young(7850.0, 210e9, 0.3);
    const int lo = b.add_part("lower", "steel", steel, ctl);
    const int up = b.add_part("upper", "steel", steel, ctl);
    add_block(b, lo, {0.0, 0.0, 0.0}, {40 * kEdge, 37 * kEdge, 12 * kEdge}, {40, 37, 12});
    add_block(b, up, {0.0, 0.0, 12 * kEdge}, {40 * kEdge, 37 * kEdge, 13 * kEdge}, {40, 37, 13});
    c->model = b.build();
    Model& m = c->model;
    // held in contact: the outer faces pressed together at 0.05 m/s each (the initial 1 m/s
    // alone would part them again after about 30 cycles)
    for (const double zf : {0.0, 25 * kEdge}) {
      VelocityBC bc;
      bc.name = zf == 0.0 ? "base" : "top";
      bc.dofs = kDofZ;
      for (std::size_t i = 0; i < m.num_nodes(); ++i)
        if (std::abs(m.nodes.z0[i] - zf) < 1e-9) bc.nodes.push_back(static_cast<std::int32_t>(i));
      bc.vx.assign(bc.nodes.size(), 0.0);
      bc.vy.assign(bc.nodes.size(), 0.0);
      bc.vz.assign(bc.nodes.size(), zf == 0.0 ? 0.05 : -0.05);
      m.velocity_bcs.push_back(std::move(bc));
    }
    apply_velocity_bcs(m);
    for (const auto& [masters, slaves] : {std::pair{0, 1}, std::pair{1, 0}}) {
      SurfaceContact sc;
      sc.name = m.registry.parts[static_cast<std::size_t>(masters)].name;
      sc.segments = exterior_segments(m, {masters});
      sc.slaves = exterior_nodes(m, {slaves});
      c->slaves += sc.slaves.size();
      m.surface_contacts.push_back(std::move(sc));
    }
  }
  return *c;
}

void BM_ContactCycle(benchmark::State& state) {
  ContactModel& c = contact_model();
  Model& m = c.model;
  Executor& ex = executor(static_cast<int>(state.range(1)));
  NodeStore& n = m.nodes;
  for (std::size_t i = 0; i < n.size(); ++i) {  // the blocks pressed together at 1 m/s each
    n.x[i] = n.x0[i];
    n.y[i] = n.y0[i];
    n.z[i] = n.z0[i];
    n.vx[i] = n.vy[i] = 0.0;
    n.vz[i] = n.z0[i] < 12 * kEdge - 1e-9 ? 1.0 : -1.0;
  }
  // every run starts from the same state (the model is shared by the runs: a run that inherited
  // the last one's hourglass forces and contact history, its entry depths above all, found the
  // blocks apart)
  for (HexGroup& g : m.groups) {
    for (auto& s : g.sig) std::fill(s.begin(), s.end(), 0.0);
    for (auto& s : g.hgs) std::fill(s.begin(), s.end(), 0.0);
    std::fill(g.e_int.begin(), g.e_int.end(), 0.0);
    std::fill(g.e_hg.begin(), g.e_hg.end(), 0.0);
  }
  for (SurfaceContact& sc : m.surface_contacts) {
    sc.searches = 0;
    std::fill(sc.hit.begin(), sc.hit.end(), -1);
    std::fill(sc.hit_pen.begin(), sc.hit_pen.end(), 0.0);
    std::fill(sc.hit_pen0.begin(), sc.hit_pen0.end(), 0.0);
  }
  SolverOptions opt;
  opt.t_end = 1.0;
  try {
    Solver solver(m, ex, opt);
    // why 100 cycles: the blocks' initial 1 m/s bounces them apart twice (no node in contact
    // in cycles 20-38 and 68-76 after the start) before the driven faces hold them together
    // (2 000-3 100 slaves in contact from about cycle 80 on); a short run timed from the start
    // ended apart
    for (int i = 0; i < 100; ++i) solver.step();
    ex.reset_stats();
    const AllocProbe probe;
    for (auto _ : state) solver.step();
    probe.check(state);
    if (solver.contact_active() == 0) state.SkipWithError("no node in contact");
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  if (state.error_occurred()) return;
  set_element_counters(state, static_cast<std::int64_t>(m.num_elements()));
  state.counters["exec_threads"] = static_cast<double>(state.range(1));
  const double it = static_cast<double>(state.iterations());
  const double per = 1e9 / (it * static_cast<double>(m.num_elements()));
  double hex = 0.0, contact = 0.0;
  for (const PassStat& p : ex.stats()) {
    if (p.calls == 0) continue;
    state.counters["pass_ns/" + p.name] = p.seconds * per;
    if (p.name == "hex.internal_force") hex = p.seconds;
    if (p.name.rfind("contact.", 0) == 0) contact += p.seconds;
  }
  state.counters["contact_ns_per_slave"] = 1e9 * contact / (it * static_cast<double>(c.slaves));
  state.counters["contact_over_hex"] = hex > 0.0 ? contact / hex : 0.0;
  state.counters["slaves"] = static_cast<double>(c.slaves);
}

void BM_ContactSearch(benchmark::State& state) {
  ContactModel& c = contact_model();
  Model& m = c.model;
  Executor& ex = executor(static_cast<int>(state.range(1)));
  const int pass = ex.pass_id("contact.search");
  NodeStore& n = m.nodes;
  for (std::size_t i = 0; i < n.size(); ++i) {
    n.x[i] = n.x0[i];
    n.y[i] = n.y0[i];
    n.z[i] = n.z0[i];
  }
  std::size_t cand = 0;
  for (auto _ : state)
    for (SurfaceContact& sc : m.surface_contacts) {
      surface_contact_search(m, sc, &ex, pass);
      cand += sc.cand.size();
    }
  benchmark::DoNotOptimize(cand);
  const double it = static_cast<double>(state.iterations());
  state.counters["ns_per_slave"] = benchmark::Counter(
      it * static_cast<double>(c.slaves), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["candidates_per_slave"] =
      static_cast<double>(cand) / (it * static_cast<double>(c.slaves));
  state.counters["exec_threads"] = static_cast<double>(state.range(1));
  state.counters["slaves"] = static_cast<double>(c.slaves);
}

}  // namespace

BENCHMARK(BM_ContactSearch)
    ->Args({kThoraxElements, 1})
    ->Args({kThoraxElements, 2})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ContactCycle)
    ->Args({kThoraxElements, 1})
    ->Args({kThoraxElements, 2})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace blunt::bench
