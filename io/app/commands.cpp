#include "io/app/commands.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <thread>

#include <fmt/format.h>

#include "engine/error.hpp"
#include "io/app/progress.hpp"
#include "io/history_csv.hpp"
#include "io/homogenize.hpp"
#include "io/run.hpp"
#include "io/scene_reader.hpp"

#ifndef BLUNT_VERSION
#define BLUNT_VERSION "0"
#endif
#ifndef BLUNT_GIT_REV
#define BLUNT_GIT_REV "unknown"
#endif

namespace fs = std::filesystem;

namespace blunt::app {

namespace {

std::string model_line(const Model& m) {
  double mass = 0.0;
  for (const Part& p : m.registry.parts) mass += p.mass;
  return fmt::format("{} part(s), {} hexahedra, {} nodes, mass {:.6g} kg", m.registry.parts.size(),
                     m.num_elements(), m.num_nodes(), mass);
}

std::string host_name() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

std::string summary_text(const RunResult& r, const RunArgs& a, const Model& m) {
  std::string s;
  const double elem_cycles = static_cast<double>(r.cycles) * static_cast<double>(r.num_elements);
  s += fmt::format("blunt {} (git {}), arch {}, simd {}\n", BLUNT_VERSION, BLUNT_GIT_REV,
                   BLUNT_ARCH_NAME, BLUNT_ENABLE_SIMD ? "on" : "off");
  s += fmt::format("scene: {}\nmachine: {} ({} hardware threads), threads used: {}\n", a.scene,
                   host_name(), std::thread::hardware_concurrency(), a.threads);
  s += fmt::format("model: {}\n", model_line(m));
  s += fmt::format("status: {}\n", r.failed ? "FAILED: " + r.failure : "completed");
  s += fmt::format("cycles: {}, wall time {:.3f} s, {:.1f} ns per element-cycle\n", r.cycles,
                   r.wall_seconds, elem_cycles > 0 ? 1e9 * r.wall_seconds / elem_cycles : 0.0);
  s += fmt::format("{:<22}{:>10}{:>12}{:>8}{:>16}\n", "pass", "calls", "time [s]", "share",
                   "ns/elem-cycle");
  for (const PassStat& p : r.passes) {
    if (p.calls == 0) continue;
    s += fmt::format("{:<22}{:>10}{:>12.4f}{:>7.1f}%{:>16.2f}\n", p.name, p.calls, p.seconds,
                     r.wall_seconds > 0 ? 100.0 * p.seconds / r.wall_seconds : 0.0,
                     elem_cycles > 0 ? 1e9 * p.seconds / elem_cycles : 0.0);
  }
  const EnergyBalance& e = r.final_energy;
  s += fmt::format(
      "energy balance [J]: kinetic {:.6g}, internal {:.6g}, hourglass {:.6g}, external work "
      "{:.6g}, error {:.3g} ({:.3g} %)\n",
      e.kinetic, e.internal, e.hourglass, e.external_work, e.error, 100.0 * e.relative_error);
  return s;
}

// Runs a command body, mapping bad input to exit code 2 and any other error to 1.
template <class F>
int guarded(F&& body) {
  try {
    return body();
  } catch (const InputError& e) {
    fmt::print(stderr, "{}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 1;
  }
}

}  // namespace

int cmd_run(const RunArgs& a) {
  BuiltScene scene;
  return guarded([&] {
    const SceneSpec spec = read_scene_file(a.scene);
    scene = build_scene(spec);
    const fs::path out =
        a.out.empty() ? fs::path("out") / fs::path(a.scene).stem() : fs::path(a.out);
    if (fs::exists(out) && !fs::is_directory(out))
      throw InputError(out.string() + ": error: --out exists and is not a directory");
    fmt::print(stderr, "blunt run {}: {}\n", a.scene, model_line(scene.model));
    fmt::print(stderr, "end time {:.6g} s, {} thread(s)\n", scene.options.t_end, a.threads);

    if (scene.options.dt_fixed > 0.0) {
      Executor probe(1);
      Solver s(scene.model, probe, scene.options);
      double dt_crit = std::numeric_limits<double>::infinity();
      for (double d : s.element_time_steps()) dt_crit = std::min(dt_crit, d);
      if (scene.options.dt_fixed > dt_crit)
        fmt::print(stderr,
                   "warning: the fixed time step {:.4e} s exceeds the stable limit {:.4e} s\n",
                   scene.options.dt_fixed, dt_crit);
    }
    Progress progress(stderr, scene.options.t_end, !a.quiet);
    RunConfig cfg;
    cfg.threads = a.threads;
    cfg.progress = [&](const Solver& s, double wall) {
      progress.update(s.time(), s.cycle(), s.dt(), wall);
    };
    const RunResult r = run_model(scene, cfg);
    progress.finish();

    // outputs go to a sibling temporary directory, renamed into place when complete
    const fs::path tmp = out.string() + ".partial";
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    write_history_csv(r.histories, (tmp / "histories.csv").string());
    write_text_file((tmp / "scene.toml").string(), spec.text);
    const std::string summary = summary_text(r, a, scene.model);
    write_text_file((tmp / "summary.txt").string(), summary);
    fs::remove_all(out);
    fs::rename(tmp, out);
    fmt::print(stdout, "{}output: {}/ (histories.csv, scene.toml, summary.txt)\n", summary,
               out.string());
    if (r.failed) {
      fmt::print(stderr, "error: {}\n", r.failure);
      return 3;
    }
    return 0;
  });
}

int cmd_check(const std::string& path) {
  return guarded([&] {
    const SceneSpec spec = read_scene_file(path);
    BuiltScene scene = build_scene(spec);
    Model& m = scene.model;
    fmt::print("scene {}: {}\n", path, spec.title.empty() ? "(untitled)" : spec.title);
    fmt::print("model: {}\n", model_line(m));
    Executor exec(1);
    Solver solver(m, exec, scene.options);
    const std::vector<double> dt_group = solver.element_time_steps();
    fmt::print("{:<20}{:>12}{:>10}{:>14}{:>16}\n", "part", "hexahedra", "nodes", "mass [kg]",
               "dt_crit [s]");
    double dt_min = std::numeric_limits<double>::infinity();
    std::string dt_part;
    for (const Part& p : m.registry.parts) {
      double dt = std::numeric_limits<double>::infinity();
      for (int g : p.groups) dt = std::min(dt, dt_group[static_cast<std::size_t>(g)]);
      fmt::print("{:<20}{:>12}{:>10}{:>14.6g}{:>16.4e}\n", p.name, p.num_elem, p.nodes.size(),
                 p.mass, dt);
      if (dt < dt_min) {
        dt_min = dt;
        dt_part = p.name;
      }
    }
    const double dt =
        scene.options.dt_fixed > 0.0 ? scene.options.dt_fixed : scene.options.dt_safety * dt_min;
    fmt::print("initial time step {:.4e} s ({}), limited by part '{}' (stable limit {:.4e} s)\n",
               dt,
               scene.options.dt_fixed > 0.0 ? "fixed"
                                            : fmt::format("safety {:.2f}", scene.options.dt_safety),
               dt_part, dt_min);
    if (scene.options.dt_fixed > dt_min)
      fmt::print(
          "warning: the fixed time step exceeds the stable limit; the run will be unstable\n");
    fmt::print("end time {:.6g} s: about {:.0f} cycles\n", scene.options.t_end,
               std::ceil(scene.options.t_end / dt));
    fmt::print("node sets: {}, element sets: {}, boundary conditions: {}, histories: {}\n",
               m.registry.node_sets.size(), m.registry.element_sets.size(), m.velocity_bcs.size(),
               scene.probes.size());
    return 0;
  });
}

int cmd_homogenize(const std::string& file, bool json) {
  return guarded([&] {
    const HomogenizeResult r = homogenize(read_homogenize_file(file));
    fmt::print("{}", json ? homogenize_json(r) : homogenize_table(r));
    return 0;
  });
}

}  // namespace blunt::app
