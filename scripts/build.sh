#!/usr/bin/env bash
# Configures and builds blunt (Release) in $BUILD_DIR (default: build). Extra arguments go to
# cmake's configure step, e.g. scripts/build.sh -DBLUNT_ARCH=portable.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DBLUNT_WERROR=$werror "$@" >/dev/null
cmake --build "$build" -j"$(nproc)"
