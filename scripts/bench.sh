#!/usr/bin/env bash
# scripts/bench.sh -- build (if needed) and run blunt_bench, write the JSON into bench/results/,
# then render bench/dashboard.md and bench/dashboard.png.
#
#   scripts/bench.sh            full sweep: every benchmark, min time 0.5 s, 3 repetitions, medians
#   scripts/bench.sh --short    CI: a few small cases plus BM_WholeCycle/37000/{1,2}, min time 0.05 s
#   scripts/bench.sh --no-build run the existing binary as it is
#   scripts/bench.sh -- ARGS    extra arguments for blunt_bench (e.g. -- --benchmark_filter=HexForce)
#
# Environment: BUILD_DIR (default: build, relative to the repository root), PYTHON (default:
# /usr/bin/python3; pyenv's python3 on PATH does not see Debian's matplotlib).
# Works from any directory. Results: bench/results/blunt_bench-<mode>-<UTC time>.json and a copy
# as bench/results/latest.json (and latest-<mode>.json).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

mode=full
build=1
extra=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --short) mode=short ;;
    --full) mode=full ;;
    --no-build) build=0 ;;
    -h|--help) sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --) shift; extra=("$@"); break ;;
    *) echo "bench.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done

BUILD_DIR="${BUILD_DIR:-build}"
PYTHON="${PYTHON:-/usr/bin/python3}"
bin="$BUILD_DIR/bench/blunt_bench"

if [[ $build -eq 1 ]]; then
  if [[ ! -f "$BUILD_DIR/CMakeCache.txt" ]]; then
    echo "bench.sh: configuring $BUILD_DIR (Release, benchmarks on)"
    cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DBLUNT_ENABLE_BENCH=ON
  elif ! grep -q '^BLUNT_ENABLE_BENCH:BOOL=ON' "$BUILD_DIR/CMakeCache.txt"; then
    echo "bench.sh: turning BLUNT_ENABLE_BENCH on in $BUILD_DIR"
    cmake -S . -B "$BUILD_DIR" -DBLUNT_ENABLE_BENCH=ON
  fi
  build_type="$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$BUILD_DIR/CMakeCache.txt")"
  if [[ "$build_type" != "Release" ]]; then
    echo "bench.sh: warning: $BUILD_DIR is a '$build_type' build; timings want Release" >&2
  fi
  cmake --build "$BUILD_DIR" --target blunt_bench -j "$(nproc 2>/dev/null || echo 2)"
fi
if [[ ! -x "$bin" ]]; then
  echo "bench.sh: error: no benchmark binary at $bin (build it, or drop --no-build)" >&2
  exit 1
fi

if [[ $mode == short ]]; then
  # why: 1.7.1 takes plain seconds (0.05), not "0.05s"; the filter is matched against the
  # internal name, which ends in /real_time, so it is not anchored after the thread count
  args=(
    "--benchmark_filter=^BM_(HexForce|Assembly|Integrate|WholeCycle)/1000/|^BM_(HexForce|WholeCycle)/37000/"
    --benchmark_min_time=0.05
    --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
  )
else
  args=(
    --benchmark_min_time=0.5
    --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
  )
fi

results="bench/results"
mkdir -p "$results"
stamp="$(date -u +%Y%m%dT%H%M%SZ)"
out="$results/blunt_bench-$mode-$stamp.json"
# why: written under a temporary name (ignored by git like the results) and moved when complete,
# so an interrupted run never leaves a truncated JSON where the dashboard would read it
partial="$results/.partial-$mode-$stamp.json"
trap 'rm -f "$partial"' EXIT

load1="$(cut -d' ' -f1 /proc/loadavg 2>/dev/null || echo 0)"
echo "bench.sh: $mode run, $(nproc 2>/dev/null || echo '?') CPUs, load average $load1"
if awk -v l="$load1" 'BEGIN { exit !(l > 0.5) }'; then
  echo "bench.sh: warning: load average $load1: other processes share the CPUs, and a 2-thread" \
       "benchmark then measures them too (see bench/README.md)" >&2
fi
"$bin" "${args[@]}" --benchmark_out="$partial" --benchmark_out_format=json ${extra[@]+"${extra[@]}"}
mv "$partial" "$out"
cp "$out" "$results/latest-$mode.json"
cp "$out" "$results/latest.json"
echo "bench.sh: results in $out"

"$PYTHON" scripts/bench_dashboard.py "$out" --out-dir bench --label "$mode"
