#!/usr/bin/env bash
# scripts/bench.sh -- build (if needed) and run blunt_bench, write the JSON into bench/results/,
# then render bench/dashboard.md and bench/dashboard.png.
#
#   scripts/bench.sh            full sweep: every benchmark, min time 0.5 s, 3 repetitions, medians
#   scripts/bench.sh --short    CI: a few small cases, BM_WholeCycle/37000/{1,2}, the material
#                               checks (elastic, Johnson-Cook, Ogden, separate and paired),
#                               BM_ContactCycle/37000, BM_SphCycle/26100, BM_ThoraxCycle/*/{1,2},
#                               min time 0.05 s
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
    -h|--help) sed -n '2,16p' "$root/scripts/bench.sh" | sed 's/^# \{0,1\}//'; exit 0 ;;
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

# Both modes: 3 repetitions, medians only, repetitions randomly interleaved across benchmarks.
# why interleaved: the speed of these shared VMs drifts over seconds to minutes (bench/README.md,
# "Noise"); interleaving spreads the drift over the 1- and 2-thread runs alike, so the speed-up
# is not biased by when each was measured.
common=(--benchmark_repetitions=3 --benchmark_report_aggregates_only=true
        --benchmark_enable_random_interleaving=true)
if [[ $mode == short ]]; then
  # why: 1.7.1 takes plain seconds (0.05), not "0.05s"; the filter is matched against the
  # internal name, which ends in /real_time, so it is not anchored after the thread count
  args=(
    "--benchmark_filter=^BM_(HexForce|Assembly|Integrate|WholeCycle)/1000/|^BM_(HexForce|WholeCycle)/37000/|^BM_Material(Update|Cycle)/(elastic|johnson_cook|ogden)/|^BM_MaterialPair/|^BM_ContactCycle/|^BM_SphCycle/26100/|^BM_ThoraxCycle/"
    --benchmark_min_time=0.05 "${common[@]}"
  )
  label="short: min time 0.05 s, medians of 3 interleaved repetitions"
else
  args=(--benchmark_min_time=0.5 "${common[@]}")
  label="full: min time 0.5 s, medians of 3 interleaved repetitions"
fi

results="bench/results"
mkdir -p "$results"
stamp="$(date -u +%Y%m%dT%H%M%SZ)"
out="$results/blunt_bench-$mode-$stamp.json"
# why: written under a temporary name (ignored by git like the results) and moved when complete,
# so an interrupted run never leaves a truncated JSON where the dashboard would read it
partial="$results/.partial-$mode-$stamp.json"
trap 'rm -f "$partial"' EXIT

# CPU use by other processes over one second, before the run (%): the load average would still
# count the build that just ran.
cpu_busy() {
  local a b
  read -r -a a < /proc/stat
  sleep 1
  read -r -a b < /proc/stat
  local busy=0 total=0 i
  for i in 1 2 3 6 7 8; do busy=$((busy + b[i] - a[i])); done
  for i in 1 2 3 4 5 6 7 8; do total=$((total + b[i] - a[i])); done
  echo $((total > 0 ? 100 * busy / total : 0))
}
busy="$(cpu_busy 2>/dev/null || echo 0)"
echo "bench.sh: $mode run, $(nproc 2>/dev/null || echo '?') CPUs, ${busy}% busy before the start"
if [[ "$busy" -gt 10 ]]; then
  echo "bench.sh: warning: other processes use ${busy}% of the CPUs; a 2-thread benchmark then" \
       "measures them too (see bench/README.md, 'Noise')" >&2
fi
"$bin" "${args[@]}" --benchmark_out="$partial" --benchmark_out_format=json ${extra[@]+"${extra[@]}"}
mv "$partial" "$out"
cp "$out" "$results/latest-$mode.json"
cp "$out" "$results/latest.json"
echo "bench.sh: results in $out"

# --strict: exit non-zero when a benchmark reported an error (an allocation in a timed loop, an
# inverted element, a solver failure); a missed performance target is reported, not fatal.
"$PYTHON" scripts/bench_dashboard.py "$out" --out-dir bench --label "$label" --strict
