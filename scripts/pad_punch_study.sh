#!/usr/bin/env bash
# scripts/pad_punch_study.sh -- the mesh study of the soft-tissue pad under the flat face
# (scenes/pad_punch.toml: the Bir case-A projectile on a 17 mm pad of the muscle gel, bonded to a
# rigid base; bench/README.md "The soft-tissue pad under the face"). Runs the pad with cubic
# cells of 10, 5, 2.5 and 1.25 mm, then with 2 bricks through its thickness (the thorax ring's
# layers at every ring_refinement) and the same cells across, each with the thorax's hourglass
# form (stiffness 0.1) and the physical form, on a bonded and on a sliding base (x and y free),
# and prints the peak force (full model: 4 m dv/dt of the quarter model's projectile, over the
# two 5 us history intervals around each row), the largest indentation, the force at 3 and 6 mm
# of indentation, the hourglass share of the pad's energy at the largest indentation and the
# energy balance error. About 20 s on 2 threads (a failed run is reported in the table).
#
#   scripts/pad_punch_study.sh [OUT]   (default OUT: out/pad_punch; needs a built build/blunt)
#
# Environment: BUILD_DIR (default: build), PYTHON (default: /usr/bin/python3).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
blunt="${BUILD_DIR:-$root/build}/blunt"
py="${PYTHON:-/usr/bin/python3}"
out="${1:-$root/out/pad_punch}"
[[ -x "$blunt" ]] || { echo "pad_punch_study: $blunt not found (bash scripts/build.sh)" >&2; exit 1; }
mkdir -p "$out"
"$py" - "$root/scenes/pad_punch.toml" "$out/pad_punch_sliding.toml" <<'PY'
import sys
s = open(sys.argv[1]).read()
old = 'node_set = "back"\ntype = "fixed"\n'
if s.count(old) != 1:
    sys.exit("pad_punch_study: the back face's boundary is not where the script expects it")
open(sys.argv[2], 'w').write(s.replace(old, old + 'dofs = "z"\n'))
PY
runs=()
for base in bonded sliding; do
  scene="$root/scenes/pad_punch.toml"
  [[ $base == sliding ]] && scene="$out/pad_punch_sliding.toml"
  for form in stiffness physical; do
    coef=0.1; [[ $form == physical ]] && coef=1.0
    for mesh in "10 6 6 2" "5 12 12 4" "2.5 24 24 7" "1.25 48 48 14" \
                "5 12 12 2" "2.5 24 24 2" "1.25 48 48 2"; do
      read -r h nx ny nz <<<"$mesh"
      name="${base}_${form}_${h}mm_${nz}layers"
      # a run that fails (an inverted element) is reported as such, and the study goes on
      "$blunt" run "$scene" -t 2 -q --no-plots -o "$out/$name" \
        --set "parts.pad.hourglass.form=\"$form\"" --set "parts.pad.hourglass.coefficient=$coef" \
        --set "parts.pad.block.divisions=[$nx,$ny,$nz]" >"$out/$name.log" 2>&1 || true
      runs+=("$name")
    done
  done
done
"$py" - "$out" "${runs[@]}" <<'PY'
import csv, os, sys
out, runs = sys.argv[1], sys.argv[2:]
m = 0.035  # kg, the quarter model's projectile
print("| base | hourglass | cells | layers | peak force [kN] | largest indentation [mm] |"
      " F at 3 mm [kN] | F at 6 mm [kN] | hourglass / internal | energy error |")
print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
for name in runs:
    base, form, h, layers = name.split("_")
    row = f"| {base} | {form} | {h[:-2]} mm | {layers[:-6]} |"
    path = os.path.join(out, name, "histories.csv")
    log = open(os.path.join(out, name + ".log")).read()
    if "error:" in log or not os.path.exists(path):
        why = next((l for l in log.splitlines() if l.startswith("error:")), "no histories")
        print(row + f" failed: {why[6:].strip()[:90]} | | | | | |")
        continue
    r = list(csv.DictReader(open(path)))
    t = [float(x["time [s]"]) for x in r]
    z = [float(x["projectile.z [m]"]) for x in r]
    v = [float(x["projectile.vz [m/s]"]) for x in r]
    f = [0.0] + [4 * m * (v[i + 1] - v[i - 1]) / (t[i + 1] - t[i - 1])
                 for i in range(1, len(t) - 1)] + [0.0]
    ind = [z[0] - zi for zi in z]
    k = max(range(len(ind)), key=lambda i: ind[i])
    def f_at(d):
        i = next((i for i in range(k + 1) if ind[i] >= d), None)
        return f"{f[i] / 1e3:.2f}" if i is not None else "-"
    hg = float(r[k]["E_hourglass [J]"]) / float(r[k]["E_internal [J]"])
    err = float(r[-1]["E_error_rel [-]"])
    print(row + f" {max(f) / 1e3:.2f} | {ind[k] * 1e3:.2f} | {f_at(0.003)} | {f_at(0.006)} |"
          f" {hg * 100:.0f} % | {err * 100:+.2f} % |")
PY
