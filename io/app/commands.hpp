// io/app/commands.hpp -- the subcommands of the blunt tool. Each returns the process exit code:
// 0 success, 2 bad input (scene, options), 3 the run failed (inverted element, NaN), 1 other;
// `run` interrupted by SIGINT or SIGTERM: 128 + the signal number (after its last checkpoint).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace blunt::app {

struct RunArgs {
  std::string scene;
  int threads = 1;
  std::string out;  // empty: out/<scene stem>
  bool quiet = false;
  std::string restart;              // checkpoint to resume from (empty: start at t = 0)
  std::string checkpoint_interval;  // overrides [output] checkpoint_interval, e.g. "1 ms"
  std::int64_t stop_at_cycle = -1;  // stop after this cycle, writing a checkpoint (-1: never)
  // run to this time instead of the scene's run.end_time, e.g. "12 ms" (empty: the scene's);
  // not part of the scene text, so a restart may take it to continue a run past its end
  std::string end_time;
  std::vector<std::string> sets;    // scene overrides "key=value" (io/scene_reader.hpp)
  std::string corridors;            // corridor directory for a thorax impact (io/corridor.hpp)
  bool plots = true;                // a thorax impact's PNG plots (scripts/plot_case.py)
};

// Validation of the Bir cases on the thorax model (issue 8): `blunt validate`.
struct ValidateArgs {
  std::string cases = "a,b,c";
  int threads = 2;
  std::string resolution = "default";
  std::string variant = "surhubyx";
  std::string corridors;
  std::string out = "out/validate";
  std::string end_time;  // empty: each case's own
  std::string scenes;    // directory of bir_case_<x>.toml (empty: the source tree's scenes/)
  bool quiet = false;
};

struct SpecimenArgs {
  std::string material;  // library entry; empty with all = true
  std::string library;   // empty: the shipped library
  bool all = false;      // the paper's characterisation set for every library material
  bool compression = false;
  std::string rate = "20 1/s";
  std::string strain;  // empty: a default per model
  std::string out = "out/specimens";
  int threads = 1;
  bool plot = true;
};

struct BendingArgs {
  std::string material;
  std::string library;
  std::string diameter = "10 mm";
  std::string span = "160 mm";
  std::string cortical;            // library material of a cortical shell on the beam; empty: none
  std::string cortical_thickness;  // the shell's thickness (required with `cortical`)
  int core_cells = 2, ring_cells = 2;  // the section's mesh (BendingTest)
  int layers = 0;                      // along the span (even); 0: BendingTest's default
  std::string hourglass;  // the bricks' form: "stiffness", "viscous" or "physical", optionally
                          // ":COEFFICIENT"; empty: BendingTest's (stiffness 0.1)
  int threads = 1;
};

int cmd_run(const RunArgs& a);
// Runs the Bir cases and writes OUT/report.md with each case's directory and plots.
int cmd_validate(const ValidateArgs& a);
// Uniaxial tension or compression of a cylindrical specimen (scenes/specimen.hpp).
int cmd_specimen(const SpecimenArgs& a);
// Three-point bending of a circular beam against 48 E I / L^3; with a cortical shell the
// material is the core's (scenes/specimen.hpp, BendingTest::cortical).
int cmd_bending(const BendingArgs& a);
int cmd_check(const std::string& scene, const std::vector<std::string>& sets = {});
// Writes the scene's model as an LS-DYNA keyword deck (io/keyword.hpp) in a unit system.
int cmd_export(const std::string& scene, const std::string& format, const std::string& out,
               const std::string& units, const std::vector<std::string>& sets = {});
int cmd_homogenize(const std::string& file, bool json);
// Lists the material library (one entry in full when `name` is given).
int cmd_materials(const std::string& library, const std::string& name);
// PNG views of a scene's model (io/render.hpp) into `out` (default out/<scene name>/views).
int cmd_render(const std::string& scene, const std::string& out, int size);
// The anthropometric checks of a [thorax] scene (io/thorax_scene.hpp); exit 1 when one fails.
int cmd_anthropometry(const std::string& scene);

}  // namespace blunt::app
