#!/usr/bin/env bash
# The main job of the README: installs what is missing, builds (Release) and runs the default
# scene (for now the block-impact demo of the solver core) on 2 threads.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/setup.sh"
bash "$root/scripts/build.sh"
cd "$root"
"${BUILD_DIR:-$root/build}/blunt" run scenes/block_impact.toml --threads 2 --out out/block_impact "$@"
