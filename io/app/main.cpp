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

  std::string check_scene;
  CLI::App* check_cmd = app.add_subcommand("check", "validate a scene and report its model");
  check_cmd->add_option("scene", check_scene, "scene file (TOML)")->required();

  std::string homog_file;
  bool homog_json = false;
  CLI::App* homog_cmd = app.add_subcommand(
      "homogenize", "bone and cartilage homogenisation chain (Chaufer et al. 2023, Eqs. 1-6)");
  homog_cmd->add_option("file", homog_file, "homogenisation input (TOML)")->required();
  homog_cmd->add_flag("--json", homog_json, "machine-readable output");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  if (*run_cmd) return blunt::app::cmd_run(run);
  if (*check_cmd) return blunt::app::cmd_check(check_scene);
  if (*homog_cmd) return blunt::app::cmd_homogenize(homog_file, homog_json);
  return 2;
}
