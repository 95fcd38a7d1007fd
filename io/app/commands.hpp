// io/app/commands.hpp -- the subcommands of the blunt tool. Each returns the process exit code:
// 0 success, 2 bad input (scene, options), 3 the run failed (inverted element, NaN), 1 other.
#pragma once

#include <string>

namespace blunt::app {

struct RunArgs {
  std::string scene;
  int threads = 1;
  std::string out;  // empty: out/<scene stem>
  bool quiet = false;
};

int cmd_run(const RunArgs& a);
int cmd_check(const std::string& scene);
int cmd_homogenize(const std::string& file, bool json);

}  // namespace blunt::app
