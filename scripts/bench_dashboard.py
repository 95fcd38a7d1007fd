#!/usr/bin/python3
"""Render a blunt_bench Google Benchmark JSON into bench/dashboard.md and bench/dashboard.png.

Usage:
    /usr/bin/python3 scripts/bench_dashboard.py [RESULTS.json] [--out-dir DIR] [--label TEXT]

RESULTS.json defaults to bench/results/latest.json. The Markdown holds one row per benchmark
(family, elements, threads, ns per element-cycle, Melem/s, 2-thread speed-up over 1 thread), the
whole-cycle per-pass split, the target check and the machine; the PNG plots ns per element-cycle
against the element count (log x), one line per family and thread count, with the 40 ns target.

When the JSON holds repetitions, the median aggregate is used (or the median of the repetitions
when only those are present). Needs Debian's python3-matplotlib (call /usr/bin/python3: the
pyenv python3 on PATH does not see Debian's modules).
"""

import argparse
import json
import math
import os
import re
import statistics
import sys

TARGET_NS = 40.0  # whole cycle, 37 000 elements, 2 threads: <= 40 ns per element-cycle
TARGET_SPEEDUP = 1.8  # 2 threads >= 1.8x faster than 1
TARGET_ELEMENTS = 37000
FAMILY_ORDER = ["BM_WholeCycle", "BM_HexForce", "BM_Assembly", "BM_Integrate"]
FAMILY_TEXT = {
    "BM_WholeCycle": "whole cycle (Solver::step)",
    "BM_HexForce": "hex.internal_force",
    "BM_Assembly": "node.assemble",
    "BM_Integrate": "node.integrate",
}
PASS_PREFIX = "pass_ns/"  # whole-cycle counters: executor wall time of one pass per element-cycle
NAME_RE = re.compile(r"^(?P<family>[A-Za-z0-9_]+)/(?P<elements>\d+)/(?P<threads>\d+)(?:/.*)?$")

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def fail(msg, code=2):
    print(f"bench_dashboard.py: error: {msg}", file=sys.stderr)
    sys.exit(code)


def load_results(path):
    if not os.path.isfile(path):
        fail(f"no benchmark results at '{path}'. Run scripts/bench.sh (or blunt_bench with "
             f"--benchmark_out=FILE --benchmark_out_format=json) first.")
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except json.JSONDecodeError as e:
        fail(f"'{path}' is not valid JSON ({e}); was the benchmark run interrupted?")
    if not isinstance(data, dict) or "benchmarks" not in data:
        fail(f"'{path}' is not a Google Benchmark JSON file (no 'benchmarks' list)")
    return data


def collect(data):
    """Returns {(family, elements, threads): row}, a row being a dict of the counters used."""
    groups = {}
    for b in data["benchmarks"]:
        name = b.get("run_name") or b.get("name", "")
        m = NAME_RE.match(name)
        if not m:
            continue
        key = (m["family"], int(m["elements"]), int(m["threads"]))
        g = groups.setdefault(key, {"median": None, "cv": None, "iterations": [],
                                    "error": None, "reps": 0})
        if b.get("error_occurred"):
            g["error"] = b.get("error_message", "error")
            continue
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") == "median":
                g["median"] = b
            elif b.get("aggregate_name") == "cv":
                g["cv"] = b.get("ns_per_elem_cycle", b.get("real_time"))
            if b.get("aggregate_name") in ("median", "mean"):
                g["reps"] = max(g["reps"], int(b.get("repetitions", 0) or 0))
        else:
            g["iterations"].append(b)
            g["reps"] = max(g["reps"], int(b.get("repetitions", 1) or 1))

    rows = {}
    for key, g in groups.items():
        src = [g["median"]] if g["median"] is not None else g["iterations"]
        row = {"error": g["error"], "reps": g["reps"], "cv": g["cv"]}
        if src:
            fields = ["ns_per_elem_cycle", "Melem_per_s", "cycles_per_s", "real_time",
                      "cpu_time"]
            fields += sorted({k for s in src for k in s if k.startswith(PASS_PREFIX)})
            for field in fields:
                vals = [s[field] for s in src if isinstance(s.get(field), (int, float))]
                row[field] = statistics.median(vals) if vals else None
            row["time_unit"] = src[0].get("time_unit", "ns")
            if row.get("ns_per_elem_cycle") is None and row.get("real_time") is not None:
                scale = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}[row["time_unit"]]
                row["ns_per_elem_cycle"] = row["real_time"] * scale / key[1]
            if row.get("Melem_per_s") is None and row.get("ns_per_elem_cycle"):
                row["Melem_per_s"] = 1e3 / row["ns_per_elem_cycle"]
            if row["cv"] is None and len(src) > 1:  # repetitions without aggregates
                vals = [s["ns_per_elem_cycle"] for s in src if s.get("ns_per_elem_cycle")]
                if len(vals) > 1:
                    row["cv"] = statistics.stdev(vals) / statistics.mean(vals)
        elif row["error"] is None:
            continue
        rows[key] = row
    return rows


def family_rank(family):
    return FAMILY_ORDER.index(family) if family in FAMILY_ORDER else len(FAMILY_ORDER)


def fmt(v, digits=1):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    if abs(v) >= 100:
        return f"{v:.0f}"
    return f"{v:.{digits}f}"


def speedup(rows, family, elements, threads):
    if threads == 1:
        return None
    one = rows.get((family, elements, 1), {}).get("ns_per_elem_cycle")
    many = rows.get((family, elements, threads), {}).get("ns_per_elem_cycle")
    if one and many:
        return one / many
    return None


def machine_lines(ctx, path):
    lines = []
    lines.append(f"- host: `{ctx.get('host_name', '?')}`, CPU: {ctx.get('cpu_model', '?')}, "
                 f"{ctx.get('num_cpus', '?')} CPUs at {ctx.get('mhz_per_cpu', '?')} MHz")
    isa = ctx.get("blunt_isa")
    if ctx.get("blunt_blocks"):
        lines.append(f"- models: {ctx['blunt_blocks']}")
    if isa:
        lines.append(f"- build: {ctx.get('blunt_build', '?')}, arch `{ctx.get('blunt_arch', '?')}`, "
                     f"ISA {isa}, SIMD {ctx.get('blunt_simd', '?')} "
                     f"({ctx.get('blunt_simd_lanes', '?')} doubles per lane batch)")
    load = ctx.get("load_avg")
    if load:
        lines.append("- load average at start: " + ", ".join(f"{x:.2f}" for x in load))
    lines.append(f"- date: {ctx.get('date', '?')}")
    lines.append(f"- source: `{os.path.relpath(path, REPO_ROOT) if path.startswith(REPO_ROOT) else path}`"
                 f" (Google Benchmark library build: {ctx.get('library_build_type', '?')})")
    return lines


def write_markdown(rows, ctx, path, out_md, png_name, label, data):
    keys = sorted(rows, key=lambda k: (family_rank(k[0]), k[0], k[1], k[2]))
    reps = max((r["reps"] for r in rows.values()), default=0)
    out = []
    out.append("# blunt benchmark dashboard")
    out.append("")
    out.append(f"Generated by `scripts/bench_dashboard.py` from a `blunt_bench` run"
               f"{f' ({label})' if label else ''}. Times are wall time (UseRealTime); "
               f"{'medians of ' + str(reps) + ' repetitions' if reps > 1 else 'single runs'}. "
               "ns per element-cycle is wall time per pass (or per cycle) divided by the element "
               "count, also for the per-node passes.")
    out.append("")
    out.append("## Machine")
    out.append("")
    out.extend(machine_lines(ctx, path))
    out.append("")

    out.append("## Target")
    out.append("")
    t2 = rows.get(("BM_WholeCycle", TARGET_ELEMENTS, 2), {})
    ns2 = t2.get("ns_per_elem_cycle")
    sp = speedup(rows, "BM_WholeCycle", TARGET_ELEMENTS, 2)
    out.append("| check | target | measured | status |")
    out.append("|---|---|---|---|")
    if ns2 is None:
        out.append(f"| BM_WholeCycle/{TARGET_ELEMENTS}/2 ns per element-cycle | <= {TARGET_NS:.0f} | "
                   "not run | – |")
    else:
        out.append(f"| BM_WholeCycle/{TARGET_ELEMENTS}/2 ns per element-cycle | <= {TARGET_NS:.0f} | "
                   f"{ns2:.1f} | {'PASS' if ns2 <= TARGET_NS else 'FAIL'} |")
    if sp is None:
        out.append(f"| speed-up 2 threads over 1 ({TARGET_ELEMENTS} elements) | >= {TARGET_SPEEDUP} | "
                   "not run | – |")
    else:
        out.append(f"| speed-up 2 threads over 1 ({TARGET_ELEMENTS} elements) | >= {TARGET_SPEEDUP} | "
                   f"{sp:.2f}x | {'PASS' if sp >= TARGET_SPEEDUP else 'FAIL'} |")
    out.append("")

    out.append("## All benchmarks")
    out.append("")
    out.append("| benchmark | pass | elements | threads | ns / element-cycle | Melem/s | "
               "speed-up vs 1 thread | cv |")
    out.append("|---|---|---:|---:|---:|---:|---:|---:|")
    for k in keys:
        fam, ne, th = k
        r = rows[k]
        name = f"{fam}/{ne}/{th}"
        if r.get("error") and r.get("ns_per_elem_cycle") is None:
            out.append(f"| `{name}` | {FAMILY_TEXT.get(fam, fam)} | {ne} | {th} | "
                       f"error: {r['error']} | – | – | – |")
            continue
        s = speedup(rows, fam, ne, th)
        cv = "–" if r.get("cv") is None else f"{100 * r['cv']:.1f} %"
        out.append(f"| `{name}` | {FAMILY_TEXT.get(fam, fam)} | {ne} | {th} | "
                   f"{fmt(r.get('ns_per_elem_cycle'))} | {fmt(r.get('Melem_per_s'))} | "
                   f"{'–' if s is None else f'{s:.2f}x'} | "
                   f"{cv} |")
    out.append("")
    out.append("cv: coefficient of variation of ns per element-cycle over the repetitions "
               "(spread within this run only; on shared 2-vCPU machines, runs minutes apart "
               "differ by more, see bench/README.md).")
    out.append("")

    wc = [k for k in keys if k[0] == "BM_WholeCycle"]
    if wc:
        passes = sorted({f[len(PASS_PREFIX):] for k in wc for f in rows[k] if f.startswith(PASS_PREFIX)},
                        key=lambda p: (not p.startswith("hex."), p))
        out.append("## Whole cycle, where the time goes")
        out.append("")
        out.append("The executor's own pass timers inside `Solver::step()`, ns per element-cycle; "
                   "'other' is the rest of the cycle (serial work between the passes: dt "
                   "reduction, failure check, energy sums, fork/join).")
        out.append("")
        out.append("| benchmark | total | " + " | ".join(passes) + " | other | cycles/s |")
        out.append("|---|---:|" + "---:|" * len(passes) + "---:|---:|")
        for k in wc:
            r = rows[k]
            tot = r.get("ns_per_elem_cycle")
            parts = [r.get(PASS_PREFIX + p) for p in passes]
            known = [v for v in parts if v is not None]
            # why: each column is a median of its own, so a tiny negative rest is noise: show 0
            other = max(tot - sum(known), 0.0) if tot is not None and known else None
            out.append(f"| `{k[0]}/{k[1]}/{k[2]}` | {fmt(tot)} | "
                       + " | ".join(fmt(v) for v in parts)
                       + f" | {fmt(other)} | {fmt(r.get('cycles_per_s'), 0)} |")
        out.append("")

    out.extend(material_lines(collect_materials(data)[0], data))
    out.extend(contact_lines(data))
    out.extend(sph_lines(data))
    out.extend(thorax_lines(data))

    out.append("## Plot")
    out.append("")
    out.append(f"![ns per element-cycle against elements]({png_name})")
    out.append("")
    with open(out_md, "w", encoding="utf-8") as f:
        f.write("\n".join(out))


MATERIAL_RE = re.compile(r"^BM_Material(?P<kind>Update|Cycle)/(?P<mat>[a-z_]+)/"
                         r"(?:(?P<path>simd|scalar)/)?(?P<threads>\d+)(?:/.*)?$")
# issue 3 targets on the AVX-512 machine
MATERIAL_TARGETS = [
    ("SIMD over scalar, elastic update", "ge", 3.0),
    ("SIMD over scalar, Ogden update", "ge", 3.0),
    ("Johnson-Cook (mixed lanes) over elastic update", "le", 1.5),
    ("Ogden cycle over elastic cycle", "le", 2.0),
]


def collect_materials(data):
    """{(kind, material, path, threads): ns per element} from medians (or single runs), and the
    errors reported by material benchmarks."""
    vals, errors = {}, []
    for b in data["benchmarks"]:
        m = MATERIAL_RE.match(b.get("run_name") or b.get("name", ""))
        if not m:
            continue
        key = (m["kind"], m["mat"], m["path"] or "simd", int(m["threads"]))
        if b.get("error_occurred"):
            errors.append(f"BM_Material{key[0]}/{key[1]}: {b.get('error_message', 'error')}")
            continue
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        if b.get("run_type") != "aggregate" and key in vals:
            continue
        vals[key] = b.get("ns_per_elem_cycle")
    return vals, errors


def material_lines(vals, data):
    """The dashboard's Materials section: the table of the separate benchmarks, the issue-3
    checks from them, and the same checks from the paired benchmarks (BM_MaterialPair)."""
    paired = collect_material_pairs(data)
    if not vals and not paired:
        return []
    out = ["## Materials (37 000-element block)", ""]
    if vals:
        out += ["`BM_MaterialUpdate`: the element pass alone; `BM_MaterialCycle`: "
                "`Solver::step()`. ns per element (update) or per element-cycle (cycle).", "",
                "| material | update simd 1 t | update simd 2 t | update scalar 1 t | "
                "update scalar 2 t | cycle 1 t | cycle 2 t |",
                "|---|---:|---:|---:|---:|---:|---:|"]
    mats = sorted({k[1] for k in vals}, key=lambda m: ["elastic", "johnson_cook", "ogden",
                                                       "visco_ogden"].index(m)
                  if m in ("elastic", "johnson_cook", "ogden", "visco_ogden") else 9)
    for m in mats:
        cells = [vals.get(("Update", m, "simd", 1)), vals.get(("Update", m, "simd", 2)),
                 vals.get(("Update", m, "scalar", 1)), vals.get(("Update", m, "scalar", 2)),
                 vals.get(("Cycle", m, "simd", 1)), vals.get(("Cycle", m, "simd", 2))]
        out.append(f"| {m} | " + " | ".join(fmt(c) for c in cells) + " |")
    if vals:
        out.append("")

    def ratio(a, b, t):
        x, y = vals.get(a + (t,)), vals.get(b + (t,))
        return x / y if x and y else None

    pairs = [(("Update", "elastic", "scalar"), ("Update", "elastic", "simd")),
             (("Update", "ogden", "scalar"), ("Update", "ogden", "simd")),
             (("Update", "johnson_cook", "simd"), ("Update", "elastic", "simd")),
             (("Cycle", "ogden", "simd"), ("Cycle", "elastic", "simd"))]
    if vals:
        out += check_table("from separate benchmarks" if paired else "",
                           [[ratio(a, b, t) for t in (1, 2)] for a, b in pairs])
    if paired:
        out += ["`BM_MaterialPair`: the two sides of each check timed in alternation in one "
                "loop, so both see the same host (ratios from separate benchmarks, timed up to "
                "minutes apart, carry this VM's drift).", ""]
        out += check_table("paired", [[paired.get((c, t)) for t in (1, 2)]
                                      for c in MATERIAL_PAIR_CHECKS])
    return out


def check_table(kind, ratios):
    """The issue-3 checks as a table: one row per MATERIAL_TARGETS entry, `ratios` its
    [1-thread, 2-thread] values (None where not run)."""
    head = "check (per thread count)" + (f", {kind}" if kind else "")
    out = [f"| {head} | target | 1 thread | 2 threads | status |", "|---|---|---:|---:|---|"]
    for (text, sense, target), r in zip(MATERIAL_TARGETS, ratios):
        ok = [x is not None and (x >= target if sense == "ge" else x <= target) for x in r]
        status = "–" if all(x is None for x in r) else ("PASS" if all(ok) else "FAIL")
        out.append(f"| {text} | {'>=' if sense == 'ge' else '<='} {target} | "
                   + " | ".join("not run" if x is None else f"{x:.2f}x" for x in r)
                   + f" | {status} |")
    out.append("")
    return out


MATERIAL_PAIR_RE = re.compile(r"^BM_MaterialPair/(?P<check>[a-z_]+)/(?P<threads>\d+)(?:/.*)?$")
# the BM_MaterialPair check of each MATERIAL_TARGETS row, in order
MATERIAL_PAIR_CHECKS = ["simd_over_scalar_elastic", "simd_over_scalar_ogden", "jc_over_elastic",
                        "ogden_over_elastic_cycle"]


def collect_material_pairs(data):
    """{(check, threads): ratio} of the BM_MaterialPair benchmarks (medians, or single runs)."""
    rows = median_rows(data, MATERIAL_PAIR_RE, key=lambda m: (m["check"], int(m["threads"])))
    return {k: b["ratio"] for k, b in rows.items() if not b.get("error_occurred") and "ratio" in b}


def median_rows(data, regex, key=lambda m: m.groups()):
    """{key(match): benchmark} of the benchmarks whose name matches, medians (or the first of
    single runs)."""
    rows = {}
    for b in data["benchmarks"]:
        m = regex.match(b.get("run_name") or b.get("name", ""))
        if not m:
            continue
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        k = key(m)
        if b.get("run_type") != "aggregate" and k in rows:
            continue
        rows[k] = b
    return rows


CONTACT_RE = re.compile(r"^BM_ContactCycle/(\d+)/(\d+)(?:/.*)?$")
CONTACT_TARGET = 0.30  # issue 4: the contact passes at most 30 % of the hex internal-force pass


def contact_lines(data):
    """The contact passes against the hex pass (bench/bench_contact.cpp), per thread count."""
    rows = median_rows(data, CONTACT_RE)
    if not rows:
        return []
    passes = ["hex.internal_force", "contact.surface", "contact.serial", "contact.search"]
    out = ["## Contact (issue 4)", "",
           "`BM_ContactCycle`: two steel blocks pressed together, two-way node-to-segment contact "
           "between their exterior surfaces; passes in ns per element-cycle; target: the contact "
           f"passes at most {CONTACT_TARGET:.2f} of the hex pass.", "",
           "| elements | threads | slaves | " + " | ".join(passes) +
           " | ns per slave-cycle | contact / hex | status |",
           "|---:|---:|---:|" + "---:|" * len(passes) + "---:|---:|---|"]
    for (elems, t), r in sorted(rows.items(), key=lambda kv: (int(kv[0][0]), int(kv[0][1]))):
        if r.get("error_occurred"):
            out.append(f"| {elems} | {t} | error: {r.get('error_message', 'error')} |")
            continue
        ratio = r.get("contact_over_hex")
        status = "–" if ratio is None else ("PASS" if ratio <= CONTACT_TARGET else "FAIL")
        out.append(f"| {elems} | {t} | {fmt(r.get('slaves'), 0)} | "
                   + " | ".join(fmt(r.get("pass_ns/" + p), 2) for p in passes)
                   + f" | {fmt(r.get('contact_ns_per_slave'))} | {fmt(ratio, 3)} | {status} |")
    out.append("")
    return out


SPH_RE = re.compile(r"^BM_SphCycle/(\d+)/(\d+)(?:/.*)?$")
SPH_TARGET = 250.0  # issue 5: the full SPH cycle at most 250 ns per particle-cycle on 2 threads


def sph_lines(data):
    """The full SPH cycle (bench/bench_sph.cpp) per size and thread count."""
    rows = median_rows(data, SPH_RE)
    if not rows:
        return []
    out = ["## SPH (issue 5)", "",
           "`BM_SphCycle`: a block of the mediastinum gel in its lattice fill order, as the "
           "solver runs it, the full SPH cycle (amortised "
           "neighbour rebuild, rate, force, integration); ns per particle-cycle; target: at most "
           f"{SPH_TARGET:.0f} on 2 threads.", "",
           "| particles | threads | neighbours | rate | force | neighbour search | total | status |",
           "|---:|---:|---:|---:|---:|---:|---:|---|"]
    for (n, t), r in sorted(rows.items(), key=lambda kv: (int(kv[0][0]), int(kv[0][1]))):
        if r.get("error_occurred"):
            out.append(f"| {n} | {t} | error: {r.get('error_message', 'error')} |")
            continue
        total = r.get("ns_per_particle_cycle")
        status = "–" if t != "2" or total is None else ("PASS" if total <= SPH_TARGET else "FAIL")
        out.append(f"| {n} | {t} | {fmt(r.get('neighbours'))} | {fmt(r.get('rate_ns'))} | "
                   f"{fmt(r.get('force_ns'))} | {fmt(r.get('nbr_ns'))} | {fmt(total)} | {status} |")
    out.append("")
    return out


# BM_ThoraxCycle/<variant>/<threads>; results from before issue 9 have no variant (surhubyx)
THORAX_RE = re.compile(r"^BM_ThoraxCycle/(?:(?P<variant>[a-z]+)/)?(?P<threads>\d+)(?:/.*)?$")


def thorax_lines(data):
    """The whole cycle of the default thorax model (bench/bench_thorax.cpp), per variant and
    thread count: ms per cycle, ns per element- and item-cycle, and the passes in us per cycle
    (medians)."""
    rows = median_rows(data, THORAX_RE, lambda m: (m["variant"] or "surhubyx", int(m["threads"])))
    if not rows:
        return []
    passes = sorted({k[len("pass_us/"):] for r in rows.values() for k in r if k.startswith("pass_us/")})
    out = ["## Thorax model, whole cycle (issues 7 and 9)", "",
           "`BM_ThoraxCycle`: `Solver::step()` of the default procedural thorax with the case-A "
           "impactor (elements, SPH, contacts, ties), variants surhubyx (all bricks) and hubyx "
           "(cortical shells on trabecular cores, shell spine, 109 000 particles; scenes/thorax.hpp); "
           "elements are hexahedra and shells; passes in microseconds per cycle. Since 2026-12-22 "
           "the mediastinum's forces are evaluated every 8 cycles, as in the Bir scenes "
           "(`[sph] subcycles`), so the SPH passes are that average.", "",
           "| variant | threads | elements | particles | ms / cycle | ns / element-cycle | "
           "ns / (element + particle)-cycle | " + " | ".join(passes) + " |",
           "|---|---:|---:|---:|---:|---:|---:|" + "---:|" * len(passes)]
    for key in sorted(rows, key=lambda k: (k[0] != "surhubyx", k)):  # surhubyx first
        variant, t = key
        r = rows[key]
        if r.get("error_occurred"):
            out.append(f"| {variant} | {t} | error: {r.get('error_message', 'error')} |")
            continue
        cyc = r.get("ns_per_cycle")
        out.append(f"| {variant} | {t} | {fmt(r.get('elements'), 0)} | {fmt(r.get('particles'), 0)} | "
                   f"{fmt(None if cyc is None else cyc * 1e-6, 2)} | {fmt(r.get('ns_per_elem_cycle'))} | "
                   f"{fmt(r.get('ns_per_item_cycle'))} | "
                   + " | ".join(fmt(r.get('pass_us/' + p), 0) for p in passes) + " |")
    out.append("")
    return out


def write_plot(rows, ctx, out_png, label):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        fail("matplotlib is not available to this interpreter "
             f"({sys.executable}). Install Debian's package (apt-get install -y "
             "python3-matplotlib python3-numpy) and run with /usr/bin/python3.")

    colours = {"BM_WholeCycle": "black", "BM_HexForce": "tab:red", "BM_Assembly": "tab:blue",
               "BM_Integrate": "tab:green"}
    styles = {1: ("-", "o"), 2: ("--", "s")}
    fig, ax = plt.subplots(figsize=(9, 5.5), dpi=110)
    series = {}
    for (fam, ne, th), r in rows.items():
        v = r.get("ns_per_elem_cycle")
        if v is not None:
            series.setdefault((fam, th), []).append((ne, v))
    for (fam, th) in sorted(series, key=lambda s: (family_rank(s[0]), s[0], s[1])):
        pts = sorted(series[(fam, th)])
        ls, mk = styles.get(th, (":", "^"))
        ax.plot([p[0] for p in pts], [p[1] for p in pts], linestyle=ls, marker=mk,
                color=colours.get(fam), linewidth=1.6, markersize=4,
                label=f"{FAMILY_TEXT.get(fam, fam)}, {th} thread{'s' if th > 1 else ''}")
    ax.axhline(TARGET_NS, color="tab:orange", linewidth=1.2, linestyle="-.",
               label=f"target {TARGET_NS:.0f} ns (whole cycle, {TARGET_ELEMENTS}, 2 threads)")
    ax.axvline(TARGET_ELEMENTS, color="grey", linewidth=0.8, linestyle=":")
    ax.text(TARGET_ELEMENTS, 0.5, "thorax, 37 000", transform=ax.get_xaxis_transform(),
            rotation=90, va="center", ha="center", fontsize=7.5, color="dimgrey",
            bbox=dict(facecolor="white", edgecolor="none", alpha=0.8, pad=1.5))
    # why: log y, so that the per-node passes (a few ns) and the whole cycle (tens of ns) both read
    ax.set_xscale("log")
    ax.set_yscale("log")
    # plain-number ticks on the log y axis (1, 2, 5, 10, 20, 40, ...), so values read directly
    from matplotlib.ticker import FixedLocator, NullFormatter, ScalarFormatter
    lo, hi = ax.get_ylim()
    ticks = [t for t in (0.5, 1, 2, 5, 10, 20, 40, 100, 200, 500, 1000, 2000) if lo <= t <= hi]
    ax.yaxis.set_major_locator(FixedLocator(ticks))
    ax.yaxis.set_major_formatter(ScalarFormatter())
    ax.yaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("elements")
    ax.set_ylabel("wall ns per element-cycle")
    title = f"blunt_bench on {ctx.get('host_name', '?')} ({ctx.get('cpu_model', 'CPU ?')}, " \
            f"{ctx.get('num_cpus', '?')} CPUs), {str(ctx.get('date', ''))[:10]}"
    if label:
        title += f"\n{label}"
    ax.set_title(title, fontsize=9.5)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7.5, ncol=2, loc="upper left", bbox_to_anchor=(0.0, -0.13),
              frameon=False)
    fig.tight_layout()
    fig.savefig(out_png)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("json", nargs="?", default=os.path.join(REPO_ROOT, "bench", "results",
                                                            "latest.json"),
                    help="Google Benchmark JSON (default: bench/results/latest.json)")
    ap.add_argument("--out-dir", default=os.path.join(REPO_ROOT, "bench"),
                    help="where dashboard.md and dashboard.png go (default: bench/)")
    ap.add_argument("--label", default="", help="run label shown in the dashboard, e.g. 'full'")
    ap.add_argument("--strict", action="store_true",
                    help="exit with status 3 when a benchmark reported an error")
    args = ap.parse_args()

    path = os.path.abspath(args.json)
    data = load_results(path)
    rows = collect(data)
    if not rows:
        fail(f"'{path}' holds no BM_<family>/<elements>/<threads> results")
    ctx = data.get("context", {})
    os.makedirs(args.out_dir, exist_ok=True)
    out_md = os.path.join(args.out_dir, "dashboard.md")
    out_png = os.path.join(args.out_dir, "dashboard.png")
    write_plot(rows, ctx, out_png, args.label)
    write_markdown(rows, ctx, path, out_md, os.path.basename(out_png), args.label, data)
    print(f"bench_dashboard.py: wrote {out_md} and {out_png} ({len(rows)} benchmarks)")
    errors = sorted(f"{k[0]}/{k[1]}/{k[2]}: {r['error']}" for k, r in rows.items() if r.get("error"))
    errors += collect_materials(data)[1]
    errors += [f"{b.get('run_name') or b.get('name')}: {b.get('error_message', 'error')}"
               for b in data["benchmarks"] if b.get("error_occurred")
               and MATERIAL_PAIR_RE.match(b.get("run_name") or b.get("name", ""))]
    for e in errors:
        print(f"bench_dashboard.py: benchmark error: {e}", file=sys.stderr)
    if errors and args.strict:
        sys.exit(3)


if __name__ == "__main__":
    main()
