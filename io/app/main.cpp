// blunt -- explicit dynamics for blunt impact on the thorax. See README.md.
#include <CLI/CLI.hpp>

#include "io/app/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"blunt: explicit solver for blunt impact on the human thorax"};
  app.require_subcommand(1);

  blunt::app::RunArgs run;
  CLI::App* run_cmd = app.add_subcommand("run", "run a scene and write its histories");
  run_cmd->add_option("scene", run.scene, "scene file (TOML)")->required();
  run_cmd->add_option("--threads,-t", run.threads, "worker threads")->check(CLI::Range(1, 256));
  run_cmd->add_option("--out,-o", run.out, "output directory (default out/<scene name>)");
  run_cmd->add_flag("--quiet,-q", run.quiet, "no progress output");
  run_cmd->add_option("--restart", run.restart,
                      "resume from a checkpoint of the same scene (e.g. OUT/checkpoint.h5)");
  run_cmd->add_option("--checkpoint-interval", run.checkpoint_interval,
                      "checkpoint every this much simulated time, e.g. \"1 ms\" (overrides "
                      "[output] checkpoint_interval)");
  run_cmd
      ->add_option("--stop-at-cycle", run.stop_at_cycle,
                   "stop after this cycle, writing a checkpoint to resume from")
      ->check(CLI::NonNegativeNumber);

  run_cmd->add_option("--end-time", run.end_time,
                      "run to this time instead of the scene's run.end_time, e.g. \"12 ms\" "
                      "(with --restart: continue a run past its end; the scene's history "
                      "interval is kept)");
  run_cmd->add_option("--set", run.sets,
                      "override a scene value, key=value (e.g. thorax.resolution=coarse); "
                      "repeatable");
  run_cmd->add_option("--corridors", run.corridors,
                      "directory of corridor files bir_<case>_<signal>.csv (thorax impacts)");
  run_cmd->add_flag("!--no-plots", run.plots, "no PNG plots of a thorax impact's measurements");
  bool run_strict = false;
  run_cmd->add_flag("--strict", run_strict, "unsupported keywords of a keyword deck are errors");

  blunt::app::ValidateArgs val;
  CLI::App* val_cmd = app.add_subcommand(
      "validate", "run the Bir cases A, B, C on the thorax model and write a report");
  val_cmd->add_option("--cases", val.cases, "comma-separated cases (default a,b,c)");
  val_cmd->add_option("--threads,-t", val.threads, "worker threads")->check(CLI::Range(1, 256));
  val_cmd->add_option("--resolution", val.resolution, "thorax resolution: coarse, default, fine");
  val_cmd->add_option("--variant", val.variant, "thorax variant: surhubyx (default), hubyx or both");
  val_cmd->add_option("--corridors", val.corridors, "directory of corridor files");
  val_cmd->add_option("--out,-o", val.out, "output directory (default out/validate)");
  val_cmd->add_option("--end-time", val.end_time, "override each case's end time, e.g. \"1 ms\"");
  val_cmd->add_option("--scenes", val.scenes, "directory of bir_case_<x>.toml");
  val_cmd->add_flag("--quiet,-q", val.quiet, "no progress output");

  std::string check_scene;
  CLI::App* check_cmd = app.add_subcommand("check", "validate a scene and report its model");
  check_cmd->add_option("scene", check_scene, "scene file (TOML)")->required();
  std::vector<std::string> check_sets;
  bool check_strict = false;
  check_cmd->add_option("--set", check_sets, "override a scene value, key=value; repeatable");
  check_cmd->add_flag("--strict", check_strict,
                      "unsupported keywords of a keyword deck are errors (scene.deck_strict)");

  std::string exp_scene, exp_format = "keyword", exp_out, exp_units = "mm-ms-kg";
  CLI::App* exp_cmd = app.add_subcommand(
      "export", "write a scene's model as an LS-DYNA keyword deck (for LS-DYNA or OpenRadioss)");
  exp_cmd->add_option("scene", exp_scene, "scene file (TOML)")->required();
  exp_cmd->add_option("out", exp_out, "output deck (.k)")->required();
  exp_cmd->add_option("--format", exp_format, "keyword (the only format)")
      ->check(CLI::IsMember({"keyword"}));
  exp_cmd->add_option("--units", exp_units, "unit system of the deck (SI, mm-ms-kg, mm-s-t)");
  std::vector<std::string> exp_sets;
  bool exp_strict = false;
  exp_cmd->add_option("--set", exp_sets, "override a scene value, key=value; repeatable");
  exp_cmd->add_flag("--strict", exp_strict, "unsupported keywords of a keyword deck are errors");

  std::string homog_file;
  bool homog_json = false;
  CLI::App* homog_cmd = app.add_subcommand(
      "homogenize", "bone and cartilage homogenisation chain (Chaufer et al. 2023, Eqs. 1-6)");
  homog_cmd->add_option("file", homog_file, "homogenisation input (TOML)")->required();
  homog_cmd->add_flag("--json", homog_json, "machine-readable output");

  std::string mat_library, mat_name;
  CLI::App* mat_cmd =
      app.add_subcommand("materials", "list the material library (Tables 1-2 of the paper)");
  mat_cmd->add_option("name", mat_name, "show one material in full, with its sources");
  mat_cmd->add_option("--library", mat_library, "library file (default: the shipped one)");

  blunt::app::SpecimenArgs spec;
  CLI::App* spec_cmd = app.add_subcommand(
      "specimen", "uniaxial tension/compression of a cylindrical specimen of a library material");
  spec_cmd->add_option("material", spec.material, "library material");
  spec_cmd->add_flag("--all", spec.all,
                     "every library material at 0.02 and 20 /s (hard in tension, soft in "
                     "compression, as the paper)");
  spec_cmd->add_flag("--compression", spec.compression, "compression (default tension)");
  spec_cmd->add_option("--rate", spec.rate, "engineering strain rate, e.g. \"0.02 1/s\"");
  spec_cmd->add_option("--strain", spec.strain, "final engineering strain");
  spec_cmd->add_option("--library", spec.library, "material library file");
  spec_cmd->add_option("--out,-o", spec.out, "output directory");
  spec_cmd->add_option("--threads,-t", spec.threads, "worker threads")->check(CLI::Range(1, 256));
  bool no_plot = false;
  spec_cmd->add_flag("--no-plot", no_plot, "CSV only");

  std::string render_scene, render_out;
  int render_size = 1000;
  CLI::App* render_cmd = app.add_subcommand(
      "render", "PNG views of a scene's model coloured by part (front, side, cut-aways)");
  render_cmd->add_option("scene", render_scene, "scene file (TOML)")->required();
  render_cmd->add_option("--out,-o", render_out, "output directory (default out/<scene name>/views)");
  render_cmd->add_option("--size", render_size, "image width and height, pixels")
      ->check(CLI::Range(300, 8000));

  std::string anthro_scene;
  CLI::App* anthro_cmd = app.add_subcommand(
      "anthropometry", "a thorax scene's lung, chest and sternum sizes against human data");
  anthro_cmd->add_option("scene", anthro_scene, "scene file with a [thorax] section")->required();

  blunt::app::BendingArgs bend;
  CLI::App* bend_cmd =
      app.add_subcommand("bending", "three-point bending of a circular beam (rib specimen)");
  bend_cmd->add_option("material", bend.material, "library material")->required();
  bend_cmd->add_option("--diameter", bend.diameter, "beam diameter, e.g. \"10 mm\"");
  bend_cmd->add_option("--span", bend.span, "span between the supports, e.g. \"160 mm\"");
  bend_cmd->add_option("--library", bend.library, "material library file");
  bend_cmd->add_option("--cortical", bend.cortical,
                       "library material of a cortical shell on the beam (the material is then "
                       "the core's)");
  bend_cmd->add_option("--cortical-thickness", bend.cortical_thickness,
                       "the cortical shell's thickness, e.g. \"0.6 mm\"");
  bend_cmd
      ->add_option("--core-cells", bend.core_cells,
                   "cells per side of the section's core square (even; 4 draws the shell "
                   "as 16 facets around, 2 as an octagon)")
      ->check(CLI::Range(2, 64));
  bend_cmd->add_option("--ring-cells", bend.ring_cells, "radial cells of the section's ring")
      ->check(CLI::Range(1, 64));
  bend_cmd->add_option("--layers", bend.layers, "elements along the span (even; default span / (D / 4))")
      ->check(CLI::Range(4, 4096));
  bend_cmd->add_option("--hourglass", bend.hourglass,
                       "the bricks' hourglass form, FORM[:COEFFICIENT]: stiffness (default, 0.1), "
                       "viscous (0.1) or physical (1)");
  bend_cmd->add_option("--threads,-t", bend.threads, "worker threads")->check(CLI::Range(1, 256));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  // --strict: the scene's keyword deck (if any) is read with deck_strict = true
  const std::string strict = "scene.deck_strict=true";
  if (run_strict) run.sets.push_back(strict);
  if (check_strict) check_sets.push_back(strict);
  if (exp_strict) exp_sets.push_back(strict);
  if (*run_cmd) return blunt::app::cmd_run(run);
  if (*val_cmd) return blunt::app::cmd_validate(val);
  if (*check_cmd) return blunt::app::cmd_check(check_scene, check_sets);
  if (*exp_cmd) return blunt::app::cmd_export(exp_scene, exp_format, exp_out, exp_units, exp_sets);
  if (*homog_cmd) return blunt::app::cmd_homogenize(homog_file, homog_json);
  if (*mat_cmd) return blunt::app::cmd_materials(mat_library, mat_name);
  if (*spec_cmd) {
    spec.plot = !no_plot;
    return blunt::app::cmd_specimen(spec);
  }
  if (*bend_cmd) return blunt::app::cmd_bending(bend);
  if (*render_cmd) return blunt::app::cmd_render(render_scene, render_out, render_size);
  if (*anthro_cmd) return blunt::app::cmd_anthropometry(anthro_scene);
  return 2;
}
