#!/usr/bin/env bash
# The main job of the README: installs what is missing, builds (Release) and runs Bir case A
# (140 g at 20 m/s) on the default procedural thorax on 2 threads, writing out/validate/report.md
# and the case's measurements and plots: the whole 6 ms of the paper (about 30 s on 2 threads
# after the build; the first build takes a few minutes).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/setup.sh"
bash "$root/scripts/build.sh"
cd "$root"
"${BUILD_DIR:-$root/build}/blunt" validate --cases a --threads 2 --out out/validate "$@"
