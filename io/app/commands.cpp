#include "io/app/commands.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <sstream>
#include <optional>
#include <filesystem>
#include <limits>
#include <thread>

#include <fmt/format.h>

#include "engine/contact.hpp"
#include "engine/error.hpp"
#include "io/app/progress.hpp"
#include "io/bir_case.hpp"
#include "io/history_csv.hpp"
#include "io/homogenize.hpp"
#include "io/keyword.hpp"
#include "io/materials.hpp"
#include "io/render.hpp"
#include "io/report.hpp"
#include "io/run.hpp"
#include "io/scene_reader.hpp"
#include "io/specimen_io.hpp"
#include "io/thorax_scene.hpp"
#include "io/units.hpp"
#include "scenes/specimen.hpp"
#include "scenes/thorax.hpp"

#ifndef BLUNT_VERSION
#define BLUNT_VERSION "0"
#endif
#if __has_include("blunt_git_rev.h")
#include "blunt_git_rev.h"  // BLUNT_GIT_REV, written at build time (cmake/git_rev.cmake)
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
  const ParticleStore& ps = m.particles;
  double pmass = 0.0;
  for (std::size_t i = 0; i < ps.size(); ++i) pmass += ps.mass[i];
  std::string sph;
  if (ps.size() > 0)
    sph = fmt::format(", {} SPH particles in {} set(s) ({:.6g} kg)", ps.size(),
                      m.sph_materials.size(), pmass);
  const std::string shells =
      m.num_shells() > 0 ? fmt::format(", {} shells", m.num_shells()) : std::string();
  return fmt::format("{} part(s), {} hexahedra{}, {} nodes{}, mass {:.6g} kg",
                     m.registry.parts.size(), m.num_elements() - m.num_shells(), shells,
                     m.num_nodes(), sph, mass + pmass);
}

std::string host_name() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

std::string summary_text(const RunResult& r, const RunArgs& a, const Model& m,
                         const std::vector<PartEnergy>& parts) {
  std::string s;
  const double elem_cycles =
      static_cast<double>(r.cycles - r.first_cycle) * static_cast<double>(r.num_elements);
  s += fmt::format("blunt {} (git {}), arch {}, simd {}\n", BLUNT_VERSION, BLUNT_GIT_REV,
                   BLUNT_ARCH_NAME, BLUNT_ENABLE_SIMD ? "on" : "off");
  s += fmt::format("scene: {}\nmachine: {} ({} hardware threads), threads used: {}\n", a.scene,
                   host_name(), std::thread::hardware_concurrency(), a.threads);
  s += fmt::format("model: {}\n", model_line(m));
  const std::string status =
      r.failed    ? "FAILED: " + r.failure
      : r.stopped ? fmt::format("{} at time {:.6g} s (checkpoint.h5 resumes it: --restart)",
                                r.signal != 0 ? fmt::format("interrupted by signal {}", r.signal)
                                              : std::string("stopped"),
                                r.time)
                  : std::string("completed");
  s += fmt::format("status: {}\n", status);
  if (!a.restart.empty())
    s += fmt::format("restarted from {} after cycle {}\n", a.restart, r.first_cycle - 1);
  s += fmt::format("cycles: {}{}, wall time {:.3f} s, {:.1f} ns per element-cycle\n", r.cycles,
                   r.first_cycle > 0 ? fmt::format(" ({} in this run)", r.cycles - r.first_cycle)
                                     : std::string(),
                   r.wall_seconds, elem_cycles > 0 ? 1e9 * r.wall_seconds / elem_cycles : 0.0);
  {
    const int dtc = r.histories.column("dt");
    const std::size_t rows = r.histories.num_rows();
    if (dtc >= 0 && rows > 1)
      s += fmt::format("time step: {:.4g} us at the start (set by {}), {:.4g} us at the end (set "
                       "by {}); no mass scaling\n",
                       1e6 * r.histories.at(1, static_cast<std::size_t>(dtc)), r.dt_part_first,
                       1e6 * r.histories.at(rows - 1, static_cast<std::size_t>(dtc)),
                       r.dt_part_last);
  }
  if (m.particles.size() > 0 && r.cycles > r.first_cycle) {
    const double sph = sph_pass_seconds(r.passes);
    s += fmt::format("SPH passes: {:.4g} s, {:.1f} ns per particle-cycle\n", sph,
                     1e9 * sph /
                         (static_cast<double>(r.cycles - r.first_cycle) *
                          static_cast<double>(m.particles.size())));
  }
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
  s += part_energy_report(parts);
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

namespace {
double quantity_arg(const std::string& text, const units::Dim& d, const std::string& what) {
  units::Quantity q;
  std::string err;
  if (!units::parse_quantity(text, q, err))
    throw InputError("error: " + what + " '" + text + "': " + err);
  if (!(q.dim == d))
    throw InputError("error: " + what + " '" + text + "' must be in " + units::si_name(d) +
                     " (or a multiple, with its unit)");
  return q.value;
}

// The interrupt flag of `blunt run`: the handler only stores the signal number; the time loop
// looks at it after each cycle (io/run.hpp). SA_RESETHAND: a second signal acts as usual.
std::atomic<int> g_interrupt{0};
static_assert(std::atomic<int>::is_always_lock_free);  // why: safe to store from a handler
extern "C" void on_interrupt(int sig) { g_interrupt.store(sig); }

// Installs the handler for SIGINT and SIGTERM for its lifetime.
class InterruptScope {
 public:
  InterruptScope() {
    g_interrupt.store(0);
    struct sigaction sa {};
    sa.sa_handler = on_interrupt;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~InterruptScope() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

// One line per contact (all, or only those with initial penetrations): slaves, how many
// penetrate, the deepest and its node.
void print_penetrations(std::FILE* out, Model& m, bool only_penetrating) {
  auto line = [&](const std::string& what, std::size_t slaves, const PenetrationReport& r) {
    if (only_penetrating && r.count == 0) return;
    fmt::print(out, "{}{}: {} slaves, {} initially penetrating{}\n",
               only_penetrating ? "warning: " : "", what, slaves, r.count,
               r.count > 0 ? fmt::format(" (deepest {:.4g} mm at node {}; initial_penetration = "
                                         "\"remove\" moves them out)",
                                         1e3 * r.depth, r.node)
                           : "");
  };
  for (std::size_t c = 0; c < m.contacts.size(); ++c)
    line(fmt::format("contact of parts' nodes with rigid body '{}'", m.contacts[c].name),
         m.contacts[c].nodes.size(), contact_penetrations(m, c));
  for (std::size_t c = 0; c < m.surface_contacts.size(); ++c)
    line(fmt::format("contact with the faces of '{}'", m.surface_contacts[c].name),
         m.surface_contacts[c].slaves.size(), surface_contact_penetrations(m, c));
}
}  // namespace

namespace {

std::vector<SceneOverride> parse_sets(const std::vector<std::string>& sets) {
  std::vector<SceneOverride> out;
  for (const std::string& s : sets) {
    const std::size_t eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError("error: --set '" + s + "': expected key=value, e.g. thorax.resolution=coarse");
    out.push_back({s.substr(0, eq), s.substr(eq + 1)});
  }
  return out;
}

// What a run left for `blunt validate`.
struct RunRecord {
  RunResult result;
  fs::path out;
  std::optional<CaseMeasurements> measurements;
  std::vector<std::string> plots;  // file names in out
  std::size_t elements = 0, particles = 0, nodes = 0;
  std::size_t shells = 0;  // of the elements
  double dt_first = 0.0, dt_last = 0.0;
  std::vector<PartEnergy> parts;  // the element energies by part at the end
};

// The measurements of a thorax impact (io/bir_case.hpp) into dir: measurements.csv and .md, and
// the plots by scripts/plot_case.py when Debian's matplotlib is there (a warning otherwise).
void write_case_outputs(const SceneSpec& spec, const BuiltScene& scene, const RunResult& r,
                        const RunArgs& a, const fs::path& dir, RunRecord& rec) {
  if (!spec.thorax || r.histories.num_rows() < 3) return;
  const RigidBody* imp = nullptr;
  for (const RigidBody& b : scene.model.rigid_bodies)
    if (b.name == "impactor") imp = &b;
  if (!imp) return;
  const auto& axis = spec.thorax->landmarks.impact_axis;
  double v0 = 0.0, face0 = std::numeric_limits<double>::quiet_NaN();
  for (const RigidSpec& rs : spec.rigid)
    if (rs.name == "impactor") {
      v0 = rs.velocity[0] * axis[0] + rs.velocity[1] * axis[1] + rs.velocity[2] * axis[2];
      // its front face, half its length ahead of the centre along the travel
      face0 = rs.centre[0] * axis[0] + rs.centre[1] * axis[1] + rs.centre[2] * axis[2] +
              rs.shape.half_length;
    }
  CaseMeasurements c;
  try {
    c = measure_case(r.histories, *spec.thorax, imp->mass, v0, face0);
    score_case(c, a.corridors);
  } catch (const InputError& e) {  // the run's own outputs are still written
    fmt::print(stderr, "warning: no measurements: {}\n", e.what());
    return;
  }
  write_measurements_csv(c, (dir / "measurements.csv").string());
  write_text_file((dir / "measurements.md").string(), measurements_markdown(c));
  if (a.plots) {
    const std::string script = std::string(BLUNT_SOURCE_DIR) + "/scripts/plot_case.py";
    std::string cmd = "/usr/bin/python3 '" + script + "' '" + (dir / "measurements.csv").string() +
                      "' '" + dir.string() + "' --title '" +
                      (spec.title.empty() ? a.scene : spec.title) + "'";
    if (!c.case_id.empty()) {
      std::string lower = c.case_id;
      for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      cmd += " --case " + lower;
      if (!a.corridors.empty()) cmd += " --corridors '" + a.corridors + "'";
    }
    cmd += " >/dev/null";
    if (std::system(cmd.c_str()) != 0) {
      fmt::print(stderr, "warning: the plots were not made ({} failed; it needs Debian's "
                         "python3-matplotlib)\n", script);
    } else {
      for (const char* sig : {"force", "deflection", "vc"})
        rec.plots.push_back(fmt::format("measurements_{}.png", sig));
    }
  }
  rec.measurements = std::move(c);
}

int execute_run(const RunArgs& a, RunRecord* record) {
  BuiltScene scene;
  RunRecord local;
  RunRecord& rec = record ? *record : local;
  {
    const SceneSpec spec = read_scene_file(a.scene, parse_sets(a.sets));
    scene = build_scene(spec);
    const fs::path out =
        a.out.empty() ? fs::path("out") / fs::path(a.scene).stem() : fs::path(a.out);
    if (fs::exists(out) && !fs::is_directory(out))
      throw InputError(out.string() + ": error: --out exists and is not a directory");
    double checkpoint_interval = spec.checkpoint_interval;
    if (!a.checkpoint_interval.empty()) {
      checkpoint_interval =
          quantity_arg(a.checkpoint_interval, units::kTime, "--checkpoint-interval");
      if (checkpoint_interval < 0.0)
        throw InputError("error: --checkpoint-interval must not be negative");
    }
    if (!a.end_time.empty()) {
      const double t_end = quantity_arg(a.end_time, units::kTime, "--end-time");
      if (!(t_end > 0.0)) throw InputError("error: --end-time must be positive");
      scene.options.t_end = t_end;  // (the history interval stays the scene's)
    }
    for (const std::string& w : spec.warnings) fmt::print(stderr, "{}\n", w);
    fmt::print(stderr, "blunt run {}: {}\n", a.scene, model_line(scene.model));
    fmt::print(stderr, "end time {:.6g} s, {} thread(s)\n", scene.options.t_end, a.threads);
    if (a.restart.empty()) print_penetrations(stderr, scene.model, true);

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
    // outputs go to a sibling temporary directory, renamed into place when complete (the
    // field output and the checkpoints are written there during the run)
    const fs::path tmp = out.string() + ".partial";
    RunConfig cfg;
    cfg.threads = a.threads;
    cfg.progress = [&](const Solver& s, double wall) {
      progress.update(s.time(), s.cycle(), s.dt(), wall);
    };
    cfg.checkpoint = (tmp / "checkpoint.h5").string();
    cfg.checkpoint_interval = checkpoint_interval;
    cfg.scene_text = spec.text;
    cfg.scene_file = a.scene;
    cfg.checkpoint_attrs = {{"blunt_version", BLUNT_VERSION},
                            {"git_revision", BLUNT_GIT_REV},
                            {"threads", std::to_string(a.threads)},
                            {"machine", host_name()}};
    cfg.interrupt = &g_interrupt;
    cfg.stop_at_cycle = a.stop_at_cycle;
    if (scene.field_interval > 0.0) {
      FieldOptions fo;
      fo.interval = scene.field_interval;
      fo.parts = scene.field_parts;
      fo.dir = tmp.string();
      fo.name = "fields";
      cfg.fields = fo;
    }
    ModelRun run(scene, cfg);
    if (!a.restart.empty()) {  // checked (and read) before anything is written
      run.restart(a.restart);
      fmt::print(stderr, "restart from {}: time {:.6g} s, cycle {}\n", a.restart,
                 run.solver().time(), run.solver().cycle());
      if (!a.end_time.empty() && !(scene.options.t_end > run.solver().time()))
        throw InputError(fmt::format(
            "error: --end-time {} ({:.6g} s) is not after the time of the checkpoint {} "
            "({:.6g} s)",
            a.end_time, scene.options.t_end, a.restart, run.solver().time()));
    }
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    RunResult r;
    {
      InterruptScope interrupts;
      r = run.run();
    }
    progress.finish();
    write_history_csv(r.histories, (tmp / "histories.csv").string());
    write_history_h5(r.histories, (tmp / "histories.h5").string(),
                     {{"blunt_version", BLUNT_VERSION},
                      {"git_revision", BLUNT_GIT_REV},
                      {"threads", std::to_string(a.threads)},
                      {"machine", host_name()}});
    write_text_file((tmp / "scene.toml").string(), spec.text);
    rec.parts = part_energies(scene.model);  // (the summary's table and the report's)
    const std::string summary = summary_text(r, a, scene.model, rec.parts);
    write_text_file((tmp / "summary.txt").string(), summary);
    write_case_outputs(spec, scene, r, a, tmp, rec);
    fs::remove_all(out);
    fs::rename(tmp, out);
    rec.out = out;
    rec.elements = scene.model.num_elements();
    rec.shells = scene.model.num_shells();
    rec.particles = scene.model.particles.size();
    rec.nodes = scene.model.nodes.size();
    {
      const int dtc = r.histories.column("dt");
      if (dtc >= 0 && r.histories.num_rows() > 1) {
        rec.dt_first = r.histories.at(1, static_cast<std::size_t>(dtc));
        rec.dt_last = r.histories.at(r.histories.num_rows() - 1, static_cast<std::size_t>(dtc));
      }
    }
    rec.result = r;
    const std::string ckpt =
        r.checkpoint.empty() ? "" : (out / fs::path(r.checkpoint).filename()).string();
    fmt::print(stdout, "{}{}output: {}/ (histories.csv, histories.h5, scene.toml, summary.txt{}{}{})\n",
               summary, rec.measurements ? "\n" + measurements_markdown(*rec.measurements) + "\n" : "",
               out.string(), ckpt.empty() ? "" : ", " + fs::path(ckpt).filename().string(),
               scene.field_interval > 0.0 ? ", fields.xmf for ParaView" : "",
               rec.measurements ? ", measurements.csv/.md" + std::string(rec.plots.empty() ? "" : " and plots") : "");
    if (r.failed) {
      fmt::print(stderr, "error: {}\n", r.failure);
      return 3;
    }
    if (r.stopped) {
      fmt::print(stderr, "{} at cycle {}, time {:.6g} s; resume with: blunt run {} --restart {}\n",
                 r.signal != 0 ? fmt::format("interrupted by signal {}", r.signal)
                               : std::string("stopped"),
                 r.cycles - 1, r.time, a.scene, ckpt);
      if (r.signal != 0) return 128 + r.signal;
    }
    return 0;
  }
}

}  // namespace

int cmd_run(const RunArgs& a) {
  return guarded([&] { return execute_run(a, nullptr); });
}

int cmd_validate(const ValidateArgs& a) {
  return guarded([&] {
    std::vector<std::string> cases;
    {
      std::stringstream ss(a.cases);
      for (std::string c; std::getline(ss, c, ',');) {
        for (char& ch : c) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
        if (c != "a" && c != "b" && c != "c")
          throw InputError("error: --cases: unknown case '" + c + "' (a, b, c)");
        cases.push_back(c);
      }
    }
    if (cases.empty()) throw InputError("error: --cases: no case given");
    // the thorax variants: the surhubyx scenes bir_case_<x>.toml, the hubyx ones
    // bir_case_<x>_hubyx.toml (outputs case_<x> and case_<x>_hubyx)
    std::vector<std::string> variants;
    if (a.variant == "both")
      variants = {"surhubyx", "hubyx"};
    else if (a.variant == "surhubyx" || a.variant == "hubyx")
      variants = {a.variant};
    else
      throw InputError("error: --variant: unknown variant '" + a.variant +
                       "' (surhubyx, hubyx or both)");
    const fs::path scenes =
        a.scenes.empty() ? fs::path(BLUNT_SOURCE_DIR) / "scenes" : fs::path(a.scenes);
    const fs::path out(a.out);
    fs::create_directories(out);
    std::vector<CaseRun> runs;
    int rc = 0;
    for (const std::string& variant : variants)
    for (const std::string& c : cases) {
      const std::string stem = "case_" + c + (variant == "hubyx" ? "_hubyx" : "");
      RunArgs ra;
      ra.scene = (scenes / ("bir_" + stem + ".toml")).string();
      ra.threads = a.threads;
      ra.out = (out / stem).string();
      ra.quiet = a.quiet;
      ra.corridors = a.corridors;
      ra.sets = {"thorax.resolution=" + a.resolution, "thorax.variant=" + variant};
      if (!a.end_time.empty()) ra.sets.push_back("run.end_time=" + a.end_time);
      fmt::print(stderr, "validate: case {} ({}, {}, {} thread(s))\n",
                 static_cast<char>(std::toupper(static_cast<unsigned char>(c[0]))), variant,
                 a.resolution, a.threads);
      RunRecord rec;
      const int code = execute_run(ra, &rec);
      if (code != 0) rc = code;
      CaseRun cr;
      cr.name = std::string(1, static_cast<char>(std::toupper(static_cast<unsigned char>(c[0]))));
      cr.scene = ra.scene;
      cr.dir = stem;
      cr.variant = variant;
      cr.resolution = a.resolution;
      if (rec.measurements) cr.m = *rec.measurements;
      for (const std::string& p : rec.plots) cr.plots.push_back(cr.dir + "/" + p);
      cr.cycles = rec.result.cycles;
      cr.end_time = rec.result.time;
      cr.wall = rec.result.wall_seconds;
      cr.dt_first = rec.dt_first;
      cr.dt_last = rec.dt_last;
      cr.dt_part = rec.result.dt_part_first;
      cr.passes = rec.result.passes;
      cr.energy = rec.result.final_energy;
      cr.parts = rec.parts;
      cr.elements = rec.elements;
      cr.shells = rec.shells;
      cr.particles = rec.particles;
      cr.nodes = rec.nodes;
      cr.threads = a.threads;
      cr.failed = rec.result.failed;
      cr.failure = rec.result.failure;
      runs.push_back(std::move(cr));
    }
    ReportInfo info;
    info.version = BLUNT_VERSION;
    info.git_rev = BLUNT_GIT_REV;
    info.machine = fmt::format("{} ({} hardware threads)", host_name(),
                               std::thread::hardware_concurrency());
    {
      const std::time_t now = std::time(nullptr);
      char buf[64];
      std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
      info.date = buf;
    }
    info.corridors = a.corridors;
    const std::string report = validation_report(runs, info);
    write_text_file((out / "report.md").string(), report);
    fmt::print("{}\nreport: {}\n", report, (out / "report.md").string());
    return rc;
  });
}

int cmd_export(const std::string& path, const std::string& format, const std::string& out,
               const std::string& units, const std::vector<std::string>& sets) {
  return guarded([&] {
    if (format != "keyword") throw InputError("export: unknown format '" + format + "' (keyword)");
    const SceneSpec spec = read_scene_file(path, parse_sets(sets));
    const BuiltScene scene = build_scene(spec);
    for (const std::string& w : write_keyword(scene.model, spec, out, units))
      fmt::print(stderr, "{}\n", w);
    fmt::print("wrote {} ({}, {})\n", out, model_line(scene.model), units);
    return 0;
  });
}

int cmd_check(const std::string& path, const std::vector<std::string>& sets) {
  return guarded([&] {
    const SceneSpec spec = read_scene_file(path, parse_sets(sets));
    BuiltScene scene = build_scene(spec);
    Model& m = scene.model;
    fmt::print("scene {}: {}\n", path, spec.title.empty() ? "(untitled)" : spec.title);
    for (const std::string& w : spec.warnings) fmt::print("{}\n", w);
    fmt::print("model: {}\n", model_line(m));
    Executor exec(1);
    Solver solver(m, exec, scene.options);
    const std::vector<double> dt_group = solver.element_time_steps();
    const std::vector<double> dt_shell = solver.shell_time_steps();  // shell parts
    // elements: hexahedra, or shells for a shell part (no scaled Jacobian: "-")
    fmt::print("{:<20}{:>12}{:>10}{:>14}{:>16}{:>9}  {}\n", "part", "elements", "nodes",
               "mass [kg]", "dt_crit [s]", "min SJ", "material");
    double dt_min = std::numeric_limits<double>::infinity();
    std::string dt_part;
    // mesh quality: the scaled Jacobian (scenes/thorax.hpp) of every element, binned
    const std::array<double, 5> sj_edges{0.3, 0.5, 0.7, 0.9, 0.99};
    std::array<std::size_t, 6> sj_bins{};
    double mass_total = 0.0, sj_all = std::numeric_limits<double>::infinity();
    for (const Part& p : m.registry.parts) {
      double dt = std::numeric_limits<double>::infinity();
      for (int g : p.groups) dt = std::min(dt, dt_group[static_cast<std::size_t>(g)]);
      for (int g : p.shell_groups) dt = std::min(dt, dt_shell[static_cast<std::size_t>(g)]);
      double sj_min = std::numeric_limits<double>::infinity();
      for (int g : p.groups) {
        const HexGroup& hg = m.groups[static_cast<std::size_t>(g)];
        for (std::size_t e = 0; e < hg.num_elem; ++e) {
          std::array<std::array<double, 3>, 8> x{};
          for (std::size_t k = 0; k < 8; ++k) {
            const auto n = static_cast<std::size_t>(hg.conn[k][e]);
            x[k] = {m.nodes.x0[n], m.nodes.y0[n], m.nodes.z0[n]};
          }
          const double sj = scaled_jacobian(x);
          sj_min = std::min(sj_min, sj);
          std::size_t b = 0;
          while (b < sj_edges.size() && sj >= sj_edges[b]) ++b;
          ++sj_bins[b];
        }
      }
      sj_all = std::min(sj_all, sj_min);
      mass_total += p.mass;
      std::string mat = p.material;
      for (const MaterialSpec& ms : spec.materials)
        if (ms.name == p.material)
          mat = fmt::format("{} ({}{})", ms.name, ms.model,
                            ms.library.empty() ? "" : ", library " + ms.library);
      if (!p.shell_groups.empty()) mat += ", shells";
      fmt::print("{:<20}{:>12}{:>10}{:>14.6g}{:>16}{:>9}  {}\n", p.name, p.num_elem,
                 p.nodes.size(), p.mass, std::isfinite(dt) ? fmt::format("{:.4e}", dt) : "rigid",
                 std::isfinite(sj_min) ? fmt::format("{:.3f}", sj_min) : "-", mat);
      if (dt < dt_min) {
        dt_min = dt;
        dt_part = p.name;
      }
    }
    for (std::size_t k = 0; k < m.sph_materials.size(); ++k) {  // particle sets: cfl h / c0
      const SphMaterial& sm = m.sph_materials[k];
      const ParticleStore& ps = m.particles;
      std::size_t count = 0;
      double mass = 0.0, h = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < ps.size(); ++i)
        if (ps.material[i] == static_cast<std::int32_t>(k)) {
          ++count;
          mass += ps.mass[i];
          h = std::min(h, ps.h[i]);
        }
      const double dt = m.sph_options.cfl * h / sm.wave_speed();
      fmt::print("{:<20}{:>12}{:>10}{:>14.6g}{:>16.4e}  {} (SPH, {})\n", sm.name,
                 "particles:", count, mass, dt,
                 spec.materials[static_cast<std::size_t>(spec.particles[k].material)].name,
                 sm.shear_modulus > 0.0 ? "elastic" : "fluid");
      // the particles' step has its own Courant factor: compare it with the elements' safe step
      if (dt < scene.options.dt_safety * dt_min) {
        dt_min = dt / scene.options.dt_safety;
        dt_part = sm.name + " (particles)";
      }
    }
    if (!m.sph_materials.empty() && m.sph_options.subcycles > 1)
      fmt::print("SPH: the particles' internal forces every {} cycles at most, extrapolated "
                 "linearly from the last two evaluations in between (sph.subcycles)\n",
                 m.sph_options.subcycles);
    double mass_particles = 0.0;
    for (std::size_t i = 0; i < m.particles.size(); ++i) mass_particles += m.particles.mass[i];
    fmt::print("total: {} hexahedra, {} shells, {} particles, mass {:.6g} kg ({:.6g} kg in "
               "particles)\n",
               m.num_elements() - m.num_shells(), m.num_shells(), m.particles.size(),
               mass_total + mass_particles, mass_particles);
    if (m.num_elements() > 0) {
      std::string hist;
      for (std::size_t b = 0; b < sj_bins.size(); ++b)
        hist += fmt::format("{}{}{}: {}", b ? ", " : "",
                            b == 0 ? "< " : fmt::format("{:.2f}-", sj_edges[b - 1]),
                            b < sj_edges.size() ? fmt::format("{:.2f}", sj_edges[b]) : "1",
                            sj_bins[b]);
      fmt::print("scaled Jacobian: min {:.3f}; elements per range: {}\n", sj_all, hist);
    }
    // the solver's own step: safety x the smallest limit x the contact springs' factor
    const double cf = solver.contact_dt_factor();
    const double dt = scene.options.dt_fixed > 0.0 ? scene.options.dt_fixed
                                                   : scene.options.dt_safety * dt_min * cf;
    fmt::print("initial time step {:.4e} s ({}), limited by part '{}' (stable limit {:.4e} s)\n",
               dt,
               scene.options.dt_fixed > 0.0
                   ? "fixed"
                   : fmt::format("safety {:.2f}{}", scene.options.dt_safety,
                                 cf < 1.0 ? fmt::format(", contact springs x {:.3f}", cf) : ""),
               dt_part, dt_min);
    if (scene.options.dt_fixed > dt_min)
      fmt::print(
          "warning: the fixed time step exceeds the stable limit; the run will be unstable\n");
    fmt::print("end time {:.6g} s: about {:.0f} cycles\n", scene.options.t_end,
               std::ceil(scene.options.t_end / dt));
    for (const RigidBody& b : m.rigid_bodies) {
      const std::string what =
          b.part >= 0
              ? fmt::format("part '{}'", m.registry.parts[static_cast<std::size_t>(b.part)].name)
          : b.shape.kind == RigidShapeKind::Plane  ? "plane"
          : b.shape.kind == RigidShapeKind::Sphere ? "sphere"
                                                   : "cylinder";
      fmt::print("rigid body '{}': {}, {}\n", b.name, what,
                 b.fixed ? "fixed" : fmt::format("mass {:.6g} kg", b.mass));
      if (b.part >= 0)
        fmt::print(
            "  centre of mass ({:.6g}, {:.6g}, {:.6g}) mm, inertia diag ({:.6g}, {:.6g}, "
            "{:.6g}) kg mm^2{}\n",
            1e3 * b.x[0], 1e3 * b.x[1], 1e3 * b.x[2], 1e6 * b.inertia0[0], 1e6 * b.inertia0[4],
            1e6 * b.inertia0[8], b.rotates ? "" : ", translation only");
    }
    print_penetrations(stdout, m, false);
    fmt::print("node sets: {}, element sets: {}, boundary conditions: {}, histories: {}\n",
               m.registry.node_sets.size(), m.registry.element_sets.size(), m.velocity_bcs.size(),
               scene.probes.size());
    return 0;
  });
}

int cmd_render(const std::string& path, const std::string& out, int size) {
  return guarded([&] {
    const SceneSpec spec = read_scene_file(path);
    const BuiltScene scene = build_scene(spec);
    const fs::path dir = out.empty() ? fs::path("out") / fs::path(path).stem() / "views" : fs::path(out);
    RenderOptions ro;
    ro.width = ro.height = size;
    ro.title = spec.title.empty() ? fs::path(path).stem().string() : spec.title;
    for (const std::string& f : render_views(scene.model, ro, dir.string()))
      fmt::print("wrote {}\n", f);
    return 0;
  });
}

int cmd_anthropometry(const std::string& path) {
  return guarded([&] {
    const SceneSpec spec = read_scene_file(path);
    if (!spec.thorax) throw InputError(path + ": error: the scene has no [thorax] section");
    const BuiltScene scene = build_scene(spec);
    double mass = 0.0;
    for (const Part& p : scene.model.registry.parts)  // (shell parts have no hex groups)
      if (p.groups.empty() || !scene.model.groups[static_cast<std::size_t>(p.groups[0])].rigid)
        mass += p.mass;
    for (std::size_t i = 0; i < scene.model.particles.size(); ++i)
      mass += scene.model.particles.mass[i];
    const ThoraxModel& t = *spec.thorax;
    fmt::print("thorax of {}: variant {}, resolution {}, percentile {} (length scale {:.4f})\n",
               path, t.params.variant, t.params.resolution, t.params.percentile, t.length_scale);
    fmt::print("{:<44}{:>10}{:>20}  {}\n", "quantity", "model", "accepted", "source");
    bool all_ok = true;
    for (const AnthropometryCheck& c : anthropometry_checks(t, mass)) {
      const double f = c.unit == "mm" ? 1e3 : 1.0;
      fmt::print("{:<44}{:>10.1f}{:>20}  {}{}\n", c.quantity, f * c.value,
                 fmt::format("{:.1f}-{:.1f} {}", f * c.lo, f * c.hi, c.unit), c.source,
                 c.ok() ? "" : "   << OUTSIDE");
      all_ok = all_ok && c.ok();
    }
    fmt::print("breadth {:.1f} mm, rib-cage height {:.1f} mm (rib 1 to rib 12 heads)\n",
               1e3 * t.anthropometry.chest_breadth, 1e3 * t.anthropometry.cage_height);
    fmt::print("{}\n", all_ok ? "all within range" : "some quantities are outside their range");
    return all_ok ? 0 : 1;
  });
}

int cmd_homogenize(const std::string& file, bool json) {
  return guarded([&] {
    const HomogenizeResult r = homogenize(read_homogenize_file(file));
    fmt::print("{}", json ? homogenize_json(r) : homogenize_table(r));
    return 0;
  });
}

int cmd_materials(const std::string& library, const std::string& name) {
  return guarded([&] {
    const std::string path = library.empty() ? default_material_library() : library;
    const std::vector<MaterialSpec> all = read_material_library(path);
    if (!name.empty()) {
      for (const MaterialSpec& m : all)
        if (m.name == name) {
          fmt::print("{} ({}:{})\n  {}\n", m.name, m.loc.file, m.loc.line, material_summary(m));
          fmt::print("  source: {}\n", m.source.empty() ? "(none given)" : m.source);
          if (!m.assumption.empty()) fmt::print("  assumption: {}\n", m.assumption);
          return 0;
        }
      std::string names;
      for (const MaterialSpec& m : all) names += (names.empty() ? "" : ", ") + m.name;
      throw InputError(path + ": error: no material '" + name + "' (known: " + names + ")");
    }
    fmt::print("material library {}: {} materials\n", path, all.size());
    for (const MaterialSpec& m : all)
      fmt::print("  {:<24}{}{}\n", m.name, material_summary(m),
                 m.assumption.empty() ? "" : "  [has assumed values]");
    return 0;
  });
}

namespace {

const MaterialSpec& find_material(const std::vector<MaterialSpec>& all, const std::string& name,
                                  const std::string& path) {
  for (const MaterialSpec& m : all)
    if (m.name == name) return m;
  std::string names;
  for (const MaterialSpec& m : all) names += (names.empty() ? "" : ", ") + m.name;
  throw InputError(path + ": error: no material '" + name + "' (known: " + names + ")");
}

// The paper tests hard materials in tension, soft ones in compression (Sec. 2.2).
bool is_soft(const MaterialSpec& m) { return m.young < 100e6; }

double default_strain(const MaterialSpec& m, bool compression) {
  if (std::holds_alternative<JohnsonCookParams>(m.params)) return 0.05;
  if (std::holds_alternative<ElasticParams>(m.params)) return 0.05;
  return compression ? 0.4 : 0.8;
}

}  // namespace

int cmd_specimen(const SpecimenArgs& a) {
  return guarded([&] {
    const std::string path = a.library.empty() ? default_material_library() : a.library;
    const std::vector<MaterialSpec> lib = read_material_library(path);
    struct Job {
      const MaterialSpec* m;
      bool compression;
      double rate;
    };
    std::vector<Job> jobs;
    if (a.all) {
      for (const MaterialSpec& m : lib)
        for (double rate : {0.02, 20.0}) jobs.push_back({&m, is_soft(m), rate});
    } else {
      if (a.material.empty()) throw InputError("error: name a material, or give --all");
      jobs.push_back({&find_material(lib, a.material, path), a.compression,
                      quantity_arg(a.rate, units::kRate, "--rate")});
    }
    std::filesystem::create_directories(a.out);
    fmt::print("{:<24}{:<13}{:>9}{:>8}{:>10}{:>12}{:>14}{:>14}{:>10}\n", "material", "mode", "rate",
               "strain", "cycles", "mass scale", "sig_max [MPa]", "closed [MPa]", "diff [%]");
    for (const Job& j : jobs) {
      UniaxialTest t;
      t.tension = !j.compression;
      t.rate = j.rate;
      t.strain = a.strain.empty() ? default_strain(*j.m, j.compression)
                                  : quantity_arg(a.strain, units::kDimensionless, "--strain");
      t.threads = a.threads;
      const SpecimenResult r = run_uniaxial(j.m->params, t);
      const std::string stem =
          fmt::format("{}_{}_{}", j.m->name, j.compression ? "compression" : "tension",
                      j.rate < 1.0 ? "0.02" : fmt::format("{:g}", j.rate));
      const std::string csv = (fs::path(a.out) / (stem + ".csv")).string();
      write_specimen_csv(r,
                         fmt::format("blunt specimen: {} ({}), {} at {:g} /s to {:g}", j.m->name,
                                     material_summary(*j.m),
                                     j.compression ? "compression" : "tension", j.rate, t.strain),
                         csv);
      // peak against peak: the end of the curve, or the largest stress before failure
      double s_end = 0.0, c_end = std::numeric_limits<double>::quiet_NaN();
      for (const SpecimenPoint& p : r.points) {
        if (std::abs(p.true_stress) > std::abs(s_end)) s_end = p.true_stress;
        if (!std::isnan(p.closed_form) && !(std::abs(p.closed_form) < std::abs(c_end)))
          c_end = p.closed_form;
      }
      fmt::print("{:<24}{:<13}{:>9.3g}{:>8.3g}{:>10}{:>12.3g}{:>14.5g}{:>14.5g}{:>10.3f}{}\n",
                 j.m->name, j.compression ? "compression" : "tension", j.rate, t.strain, r.cycles,
                 r.mass_scale, 1e-6 * s_end, 1e-6 * c_end, 100.0 * (s_end - c_end) / c_end,
                 r.failed ? "  (stopped: " + r.failure + ")" : "");
      if (a.plot) {
        std::string why;
        const std::string png = (fs::path(a.out) / (stem + ".png")).string();
        if (!plot_specimen(fmt::format("'{}'", csv), png, stem, why))
          fmt::print(stderr, "warning: no plot: {}\n", why);
      }
    }
    if (a.all && a.plot)  // both rates of a material in one figure, as the paper's Figure 3
      for (const MaterialSpec& m : lib) {
        const std::string stem = m.name + (is_soft(m) ? "_compression" : "_tension");
        const fs::path o(a.out);
        std::string why;
        const std::string list = fmt::format("'{}' '{}'", (o / (stem + "_0.02.csv")).string(),
                                             (o / (stem + "_20.csv")).string());
        if (!plot_specimen(list, (o / (stem + ".png")).string(),
                           fmt::format("{}: 0.02 /s and 20 /s", stem), why))
          fmt::print(stderr, "warning: no plot: {}\n", why);
      }
    fmt::print("output: {}/ (CSV{} per test)\n", a.out, a.plot ? " and PNG" : "");
    return 0;
  });
}

int cmd_bending(const BendingArgs& a) {
  return guarded([&] {
    const std::string path = a.library.empty() ? default_material_library() : a.library;
    const std::vector<MaterialSpec> lib = read_material_library(path);
    const MaterialSpec& m = find_material(lib, a.material, path);
    BendingTest t;
    t.diameter = quantity_arg(a.diameter, units::kLength, "--diameter");
    t.span = quantity_arg(a.span, units::kLength, "--span");
    t.threads = a.threads;
    t.core_cells = a.core_cells;
    t.ring_cells = a.ring_cells;
    t.layers = a.layers;
    if (!a.hourglass.empty()) {
      const std::size_t colon = a.hourglass.find(':');
      std::optional<double> c;
      if (colon != std::string::npos) {
        const std::string num = a.hourglass.substr(colon + 1);
        char* end = nullptr;
        c = std::strtod(num.c_str(), &end);
        if (num.empty() || end != num.c_str() + num.size() || !std::isfinite(*c))
          throw InputError("bending: --hourglass: '" + num + "' is not a number");
      }
      const HourglassChoice hc = hourglass_choice(a.hourglass.substr(0, colon), c);
      if (!hc.bad_key.empty()) throw InputError("bending: --hourglass " + hc.bad_key + ": " + hc.why);
      t.hourglass = hc.params;
    }
    const MaterialSpec* cor = nullptr;
    if (!a.cortical.empty()) {
      if (a.cortical_thickness.empty())
        throw InputError("bending: --cortical needs --cortical-thickness");
      cor = &find_material(lib, a.cortical, path);
      t.cortical = cor->params;
      t.cortical_thickness =
          quantity_arg(a.cortical_thickness, units::kLength, "--cortical-thickness");
    } else if (!a.cortical_thickness.empty()) {
      throw InputError("bending: --cortical-thickness needs --cortical");
    }
    const BendingResult r = run_three_point_bending(m.params, t);
    const HourglassParams& hg = t.hourglass;
    fmt::print("three-point bending of {} ({}), D {:g} mm, span {:g} mm, {} elements, {} cycles; "
               "hourglass {} {:g}\n",
               m.name, material_summary(m), 1e3 * t.diameter, 1e3 * t.span, r.elements, r.cycles,
               hg.kappa_phys > 0.0 ? "physical" : hg.kappa_stiff > 0.0 ? "stiffness" : "viscous",
               hg.kappa_phys > 0.0 ? hg.kappa_phys : hg.kappa_stiff > 0.0 ? hg.kappa_stiff : hg.kappa_visc);
    if (cor)
      fmt::print("cortical shell: {} ({}), thickness {:g} mm on the core's surface, {} shells\n",
                 cor->name, material_summary(*cor), 1e3 * t.cortical_thickness, r.shells);
    fmt::print(
        "F/delta: blunt {:.6g} N/m, 48 E I / L^3 {:.6g} N/m ({:+.2f} %), with shear "
        "(Timoshenko) {:.6g} N/m ({:+.2f} %)\n",
        r.stiffness, r.euler_bernoulli,
        100.0 * (r.stiffness - r.euler_bernoulli) / r.euler_bernoulli, r.timoshenko,
        100.0 * (r.stiffness - r.timoshenko) / r.timoshenko);
    return 0;
  });
}

}  // namespace blunt::app
