#!/usr/bin/env python3
"""Runs the reference electrodes through their sintering stops and compares them (issue 4 study).

  tools/reference_study.py [--full] [--build build] [--out study] [--rerun] [CASE ...]

Without CASE: the five small variants (cases/*-small, about a minute in all); --full: the full-size
reference cases of docs/physics.md §8 (bench/RESULTS.md gives its time). Each case runs with `sinter run` (skipped if
its output already has an analysis.csv, unless --rerun). Writes into OUT:
  study.csv                  every analysed state of every case (the rows of each analysis.csv + case)
  timings.csv                wall time of each run
  surface_vs_porosity.png    pore surface E9 (and the E10 bound) vs porosity, all cases on shared axes
  tpb_vs_porosity.png        TPB total and active vs porosity, all cases
  profiles.png               porosity z-profiles, green and last stop, one panel per case (layers marked)
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SMALL = ["nio-ysz-small", "nio-ysz-35-small", "nio-ysz-pf-small", "nio-ysz-pf-35-small", "lsm-ysz-pf-small"]
FULL = ["nio-ysz", "nio-ysz-35", "nio-ysz-pf", "nio-ysz-pf-35", "lsm-ysz-pf"]


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(v):
    return float(v) if v not in ("", None) else float("nan")


def main():
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("cases", nargs="*")
    p.add_argument("--full", action="store_true", help="the full-size reference cases")
    p.add_argument("--build", default=os.path.join(here, "build"))
    p.add_argument("--out", default="study")
    p.add_argument("--rerun", action="store_true")
    a = p.parse_args()
    cases = a.cases or (FULL if a.full else SMALL)
    os.makedirs(a.out, exist_ok=True)
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    timings = []
    for c in cases:
        out = os.path.join(a.out, c)
        if a.rerun or not os.path.exists(os.path.join(out, "analysis.csv")):
            t0 = time.time()
            subprocess.run([os.path.join(a.build, "sinter"), "run", os.path.join(here, "cases", c), "--output", out,
                            "--quiet", "--no-figures"], check=True, env=env)
            timings.append((c, time.time() - t0))
            print("%-22s %8.1f s" % timings[-1])
    if timings:
        with open(os.path.join(a.out, "timings.csv"), "w") as f:
            f.write("case,wall_s\n" + "".join("%s,%.1f\n" % t for t in timings))
    rows = []
    for c in cases:
        for r in read_csv(os.path.join(a.out, c, "analysis.csv")):
            rows.append(dict(r, case=c))
    keys = ["case"] + [k for k in rows[0] if k != "case"]
    with open(os.path.join(a.out, "study.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)

    def per_case(c, key):
        rs = [r for r in rows if r["case"] == c]
        return [num(r["porosity"]) for r in rs], [num(r[key]) for r in rs]

    fig, ax = plt.subplots(figsize=(6, 4.5))
    for k, c in enumerate(cases):
        x, y = per_case(c, "pore_surface_per_m")
        ax.plot(x, [v * 1e-6 for v in y], "o-", color="C%d" % k, label=c)
        x, y = per_case(c, "pore_surface_bound_per_m")
        ax.plot(x, [v * 1e-6 for v in y], ":", color="C%d" % k)
    ax.set_xlabel("porosity")
    ax.set_ylabel("pore surface E9 (µm⁻¹); dotted: E10 bound")
    ax.invert_xaxis()
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "surface_vs_porosity.png"), dpi=130)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4.5))
    for k, c in enumerate(cases):
        x, y = per_case(c, "tpb_total_per_m2")
        ax.plot(x, [v * 1e-12 for v in y], "o-", color="C%d" % k, label=c + " total")
        x, y = per_case(c, "tpb_active_per_m2")
        ax.plot(x, [v * 1e-12 for v in y], "s--", color="C%d" % k, ms=3, label=c + " active")
    ax.set_xlabel("porosity")
    ax.set_ylabel("TPB length per volume (µm⁻²)")
    ax.invert_xaxis()
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "tpb_vs_porosity.png"), dpi=130)
    plt.close(fig)

    fig, axes = plt.subplots(1, len(cases), figsize=(2.6 * len(cases), 4.5), squeeze=False)
    for ax, c in zip(axes[0], cases):
        snaps = os.path.join(a.out, c, "snapshots")
        recs = sorted(f for f in os.listdir(snaps) if f.endswith(".analysis.json"))
        for f, style in ((recs[0], "-"), (recs[-1], "-")):
            rec = json.load(open(os.path.join(snaps, f)))
            prof = rec["porosity"]["profile"]
            z = [0.5 * (q["z_lo_m"] + q["z_hi_m"]) * 1e6 for q in prof]
            ax.plot([q["porosity"] for q in prof], z, style, label="green" if f == recs[0] else "last stop")
            for layer in rec["porosity"].get("layers", [])[1:]:
                ax.axhline(layer["z_lo_m"] * 1e6, color="grey", ls=":", lw=1)
        ax.set_title(c, fontsize=8)
        ax.set_xlabel("porosity")
    axes[0][0].set_ylabel("z (µm)")
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "profiles.png"), dpi=130)
    plt.close(fig)
    print("wrote", os.path.join(a.out, "study.csv"), "and the figures")


if __name__ == "__main__":
    sys.exit(main())
