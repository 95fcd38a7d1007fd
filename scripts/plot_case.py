#!/usr/bin/python3
"""Plots the measurements of one impact case: force-time, deflection-time and VC-time PNGs.

Usage:
    scripts/plot_case.py MEASUREMENTS.csv OUTDIR [--corridors DIR --case a] [--title TEXT]

MEASUREMENTS.csv (written by blunt): lines starting with '#' are comments, then a header row and
one row per output time, comma separated, with exactly these columns in this order:

    time_ms           time [ms]
    force_contact_kN  impactor contact force at the sampled cycle [kN] (compression positive)
    force_ma_kN       impactor mass x mean deceleration over the history intervals [kN]
    deflection_mm     sternum deflection relative to the spine, antero-posterior [mm]
    vc_mps            viscous criterion VC(t) = scale * V * C [m/s]

Values may be 'nan' (a channel not measured). Columns are found by name, so a file missing one
of the last four just lacks that curve.

Outputs OUTDIR/<stem>_force.png, <stem>_deflection.png, <stem>_vc.png (<stem>: the measurements
file name without .csv). With --corridors DIR --case X, the corridor files DIR/bir_x_force.csv,
bir_x_deflection.csv, bir_x_vc.csv (format of io/corridor.hpp: '# units: time=..., value=...',
'# provenance: ...', header 'time,lower,upper') are drawn as shaded bands. A signal without a
corridor file says "corridor data not supplied"; for cases A, B, C its plausibility window
(shared/reference/bir2004.md, the same numbers as io/measure.cpp) is drawn as dashed lines labelled
"plausibility window, not a corridor" -- a range for the peak, never a validation.

Needs Debian's python3-matplotlib (run with /usr/bin/python3); Agg backend, no display.
"""
import argparse
import csv
import math
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: E402
except ImportError:  # pragma: no cover
    sys.exit("plot_case.py: matplotlib not found; install python3-matplotlib and run with "
             "/usr/bin/python3")

COLUMNS = ["time_ms", "force_contact_kN", "force_ma_kN", "deflection_mm", "vc_mps",
           "force_contact_cfc1000_kN", "force_ma_cfc1000_kN", "deflection_cfc180_mm"]

# Peak ranges of bir2004.md (general knowledge, NOT the paper): force kN, deflection mm.
PLAUSIBILITY = {
    "a": {"force": (2.0, 4.0), "deflection": (15.0, 25.0)},
    "b": {"force": (6.0, 12.0), "deflection": (35.0, 50.0)},
    "c": {"force": (4.0, 9.0), "deflection": (15.0, 25.0)},
}

# unit -> (scale to SI, quantity)
TIME_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6}
VALUE_UNITS = {"N": (1.0, "force"), "kN": (1e3, "force"), "m": (1.0, "length"),
               "mm": (1e-3, "length"), "m/s": (1.0, "velocity"), "mm/ms": (1.0, "velocity")}

# signal -> (measurement columns with labels, plot unit scale from SI, y label, quantity)
SIGNALS = {
    "force": ([("force_contact_kN", "sampled contact force"), ("force_ma_kN", "impactor m dv/dt"),
               ("force_contact_cfc1000_kN", "sampled contact force, CFC 1000"),
               ("force_ma_cfc1000_kN", "impactor m dv/dt, CFC 1000")],
              1e-3, "force [kN]", "force"),
    "deflection": ([("deflection_mm", "sternum deflection"),
                    ("deflection_cfc180_mm", "sternum deflection, CFC 180")],
                   1e3, "deflection [mm]", "length"),
    "vc": ([("vc_mps", "VC")], 1.0, "VC [m/s]", "velocity"),
}


def fail(msg):
    sys.exit("plot_case.py: " + msg)


def read_measurements(path):
    """Returns {column: [floats]} for the known columns present; comments are skipped."""
    try:
        with open(path, newline="") as f:
            lines = [(i + 1, ln) for i, ln in enumerate(f) if ln.strip() and not ln.lstrip().startswith("#")]
    except OSError as e:
        fail("%s: %s" % (path, e.strerror))
    if not lines:
        fail("%s: no header row" % path)
    header = [h.strip() for h in next(csv.reader([lines[0][1]]))]
    if "time_ms" not in header:
        fail("%s:%d: no time_ms column (expected %s)" % (path, lines[0][0], ",".join(COLUMNS)))
    idx = {c: header.index(c) for c in COLUMNS if c in header}
    data = {c: [] for c in idx}
    for lineno, ln in lines[1:]:
        row = next(csv.reader([ln]))
        if len(row) != len(header):
            fail("%s:%d: %d columns, header has %d" % (path, lineno, len(row), len(header)))
        for c, j in idx.items():
            try:
                data[c].append(float(row[j]))
            except ValueError:
                fail("%s:%d: bad number '%s' in column %s" % (path, lineno, row[j].strip(), c))
    return data


def read_corridor(path):
    """Reads a corridor file; returns (t [s], lower, upper [SI], quantity, provenance)."""
    tscale = vscale = quantity = None
    provenance = []
    header = False
    t, lo, hi = [], [], []
    with open(path, newline="") as f:
        for lineno, raw in enumerate(f, 1):
            s = raw.strip()
            if not s:
                continue
            if s.startswith("#"):
                body = s[1:].strip()
                key, sep, val = body.partition(":")
                if not sep:
                    continue
                key, val = key.strip().lower(), val.strip()
                if key == "units":
                    for item in val.split(","):
                        k, eq, u = item.partition("=")
                        k, u = k.strip().lower(), u.strip()
                        if not eq:
                            fail("%s:%d: units: expected key=unit, got '%s'" % (path, lineno, item.strip()))
                        if k == "time" and u in TIME_UNITS:
                            tscale = TIME_UNITS[u]
                        elif k == "value" and u in VALUE_UNITS:
                            vscale, quantity = VALUE_UNITS[u]
                        else:
                            fail("%s:%d: unknown unit '%s=%s'" % (path, lineno, k, u))
                elif key == "provenance":
                    if not val:
                        fail("%s:%d: empty provenance" % (path, lineno))
                    provenance.append(val)
                continue
            if not header:
                if [c.strip().lower() for c in s.split(",")] != ["time", "lower", "upper"]:
                    fail("%s:%d: expected the header row 'time,lower,upper'" % (path, lineno))
                if tscale is None or vscale is None:
                    fail("%s:%d: missing '# units: time=..., value=...'" % (path, lineno))
                if not provenance:
                    fail("%s:%d: missing '# provenance: ...'" % (path, lineno))
                header = True
                continue
            cols = [c.strip() for c in s.split(",")]
            if len(cols) != 3:
                fail("%s:%d: expected 3 columns" % (path, lineno))
            try:
                tv, lv, uv = (float(c) for c in cols)
            except ValueError:
                fail("%s:%d: bad number" % (path, lineno))
            if lv > uv:
                fail("%s:%d: lower > upper" % (path, lineno))
            if t and not tv * tscale > t[-1]:
                fail("%s:%d: time not increasing" % (path, lineno))
            t.append(tv * tscale)
            lo.append(lv * vscale)
            hi.append(uv * vscale)
    if not header or len(t) < 2:
        fail("%s: needs the header row and at least 2 rows" % path)
    return t, lo, hi, quantity, " ".join(provenance)


def case_key(case):
    c = case.strip().lower()
    return c[4:] if c.startswith("bir_") else c


def plot_signal(signal, data, args, stem):
    columns, scale, ylabel, quantity = SIGNALS[signal]
    present = [(c, label) for c, label in columns
               if c in data and any(not math.isnan(v) for v in data[c])]
    if not present:
        return None
    t = data["time_ms"]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    corridor_drawn = False
    if args.corridors and args.case:
        path = os.path.join(args.corridors, "bir_%s_%s.csv" % (case_key(args.case), signal))
        if os.path.isfile(path):
            ct, clo, chi, q, prov = read_corridor(path)
            if q != quantity:
                fail("%s: a %s corridor needs a %s unit" % (path, signal, quantity))
            label = "corridor: " + (prov if len(prov) <= 60 else prov[:57] + "...")
            ax.fill_between([x * 1e3 for x in ct], [v * scale for v in clo], [v * scale for v in chi],
                            color="0.8", alpha=0.7, label=label, zorder=1)
            corridor_drawn = True
    if not corridor_drawn:
        ax.plot([], [], " ", label="corridor data not supplied")  # a legend line, no curve
        window = PLAUSIBILITY.get(case_key(args.case), {}).get(signal) if args.case else None
        if window:
            for k, v in enumerate(window):
                ax.axhline(v, ls="--", lw=1, color="C3",
                           label="plausibility window, not a corridor" if k == 0 else None,
                           zorder=2)
    for i, (c, label) in enumerate(present):
        ax.plot(t, data[c], color="C%d" % i, lw=1.5, label=label, zorder=3)
    ax.set_xlabel("time [ms]")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    title = args.title or stem
    if args.case:
        title += " (case %s)" % case_key(args.case).upper()
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    out = os.path.join(args.outdir, "%s_%s.png" % (stem, signal))
    fig.savefig(out, dpi=120, format="png")
    plt.close(fig)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("measurements", help="the case's measurements CSV")
    ap.add_argument("outdir", help="folder for the PNGs (created if missing)")
    ap.add_argument("--corridors", help="folder with corridor files bir_<case>_<signal>.csv")
    ap.add_argument("--case", help="case name (a, b, c or bir_a...): corridor files and plausibility windows")
    ap.add_argument("--title", default="", help="plot title (default: the file name)")
    args = ap.parse_args()
    if args.corridors and not args.case:
        fail("--corridors needs --case")
    data = read_measurements(args.measurements)
    os.makedirs(args.outdir, exist_ok=True)
    stem = os.path.splitext(os.path.basename(args.measurements))[0]
    written = [p for p in (plot_signal(s, data, args, stem) for s in SIGNALS) if p]
    if not written:
        fail("%s: no signal columns (%s)" % (args.measurements, ",".join(COLUMNS[1:])))
    for p in written:
        print(p)


if __name__ == "__main__":
    main()
