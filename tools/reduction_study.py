#!/usr/bin/env python3
"""Reduction study (issue 5): NiO electrodes sintered to three porosities, each reduced to ΔV = 0.41.

  tools/reduction_study.py [--full] [--build build] [--out reduction-study] [--rerun] [CASE ...]

Without CASE: the four small NiO variants (cases/*-small, a minute or two); --full: the full-size
cases nio-ysz, nio-ysz-35, nio-ysz-pf, nio-ysz-pf-35 (about 1.5 h on a 2-core machine). Each case is
copied into OUT/cases/CASE with its sintering stops replaced by the study's and
`[reduction] from_stops = [1, 2, 3]`, then run with `sinter run` (skipped if OUT/CASE already has
its reductions, unless --rerun). Stops: 0.35, 0.27, 0.24 for the cases without pore former (the
issue asks for about 0.2, but sintering levels off above it: nio-ysz-small reaches its minimum,
0.228, at t/τ ≈ 0.009 and loosens after); the pore-former cases level off near ε = 0.32 (their
voids cannot close, docs/reference-electrodes.md), so they stop at 0.40, 0.35, 0.33. Writes into OUT:
  reduction_study.csv      every increment of every reduction (history.csv rows + case, stop, eps_i)
  sintering.csv            the analysed sintering states of every case (analysis.csv rows + case)
  timings.csv              wall time of each `sinter run` and of each reduction (from its log)
  porosity_vs_dv.png       porosity vs ΔV per case and stop, with E8 (no-shrinkage) as dashed lines
  tpb_vs_dv.png            TPB total (solid) and active (dotted) vs ΔV
  tpb_vs_porosity.png      TPB vs porosity through sintering, and each reduction from its start to ΔV 0.41
  shrinkage_vs_dv.png      sample shrinkage (1 − σ/σ0 of the centre coordinates) in z and x vs ΔV
"""
import argparse
import csv
import os
import re
import subprocess
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SMALL = ["nio-ysz-small", "nio-ysz-35-small", "nio-ysz-pf-small", "nio-ysz-pf-35-small"]
FULL = ["nio-ysz", "nio-ysz-35", "nio-ysz-pf", "nio-ysz-pf-35"]
DENSE_STOPS = [0.35, 0.27, 0.24]
PF_STOPS = [0.40, 0.35, 0.33]


def stops_for(case):
    return PF_STOPS if "-pf" in case else DENSE_STOPS


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def study_case(src, dst, stops):
    """Copies case.toml with the study's stops and from_stops; fails if it has no [reduction]."""
    text = open(os.path.join(src, "case.toml")).read()
    if not re.search(r"^\[reduction\]", text, re.M):
        raise SystemExit(f"{src}/case.toml has no [reduction] table")
    text, n = re.subn(r"^stops = \[[^\]]*\]", "stops = [" + ", ".join(f"{s:.2f}" for s in stops) + "]", text,
                      count=1, flags=re.M)
    if n != 1:
        raise SystemExit(f"{src}/case.toml: no 'stops = [...]' line in [sintering]")
    text, n = re.subn(r"^from_stops = \[[^\]]*\]", "from_stops = [1, 2, 3]", text, count=1, flags=re.M)
    if n != 1:
        raise SystemExit(f"{src}/case.toml: no 'from_stops = [...]' line in [reduction]")
    text = re.sub(r'^directory = ".*"', 'directory = "output"', text, flags=re.M)
    os.makedirs(dst, exist_ok=True)
    with open(os.path.join(dst, "case.toml"), "w") as f:
        f.write(text)


def main():
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("cases", nargs="*")
    p.add_argument("--full", action="store_true", help="the full-size reference cases")
    p.add_argument("--build", default=os.path.join(here, "build"))
    p.add_argument("--out", default="reduction-study")
    p.add_argument("--rerun", action="store_true")
    a = p.parse_args()
    cases = a.cases or (FULL if a.full else SMALL)
    os.makedirs(a.out, exist_ok=True)
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    timings = []
    for c in cases:
        work, out = os.path.join(a.out, "cases", c), os.path.join(a.out, c)
        study_case(os.path.join(here, "cases", c), work, stops_for(c))
        done = all(os.path.exists(os.path.join(out, f"reduction_stop{k}", "history.csv")) for k in (1, 2, 3))
        if a.rerun or not done:
            t0 = time.time()
            subprocess.run([os.path.join(a.build, "sinter"), "run", work, "--output", out, "--quiet", "--no-figures"],
                           check=True, env=env)
            timings.append((c, "sinter run (pack, sinter, 3 reductions, analyses)", time.time() - t0))
        # Reduction times: from the run's log, or from each reduction's own log when the reductions
        # were run separately (`sinter reduce CASE SNAPSHOT --output OUT/CASE/reduction_stopK`).
        logs = [os.path.join(out, "log.txt")] + [os.path.join(out, f"reduction_stop{k}", "log.txt") for k in (1, 2, 3)]
        found = []
        for log in filter(os.path.exists, logs):
            for line in open(log):
                m = re.match(r"reduction done: .* ([0-9.]+) s$", line.strip())
                if m:
                    found.append(float(m.group(1)))
        timings += [(c, "reduction", t) for t in found[:3]]

    rows, sint = [], []
    for c in cases:
        out = os.path.join(a.out, c)
        for r in read_csv(os.path.join(out, "analysis.csv")):
            sint.append(dict(case=c, **r))
        for k in (1, 2, 3):
            h = read_csv(os.path.join(out, f"reduction_stop{k}", "history.csv"))
            for r in h:
                rows.append(dict(case=c, stop=k, eps_i=h[0]["porosity"], **r))
    for name, table in (("reduction_study.csv", rows), ("sintering.csv", sint)):
        keys = list(dict.fromkeys(k for r in table for k in r))
        with open(os.path.join(a.out, name), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=keys)
            w.writeheader()
            w.writerows(table)
    with open(os.path.join(a.out, "timings.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["case", "what", "seconds"])
        w.writerows(timings)

    def series(c, k, key):
        return [float(r[key]) for r in rows if r["case"] == c and r["stop"] == k]

    def grid(title):
        n = len(cases)
        fig, axes = plt.subplots(1, n, figsize=(max(4.2 * n, 8.0), 3.8), squeeze=False)
        fig.suptitle(title)
        return fig, axes[0]

    colors = ["tab:blue", "tab:orange", "tab:green"]

    def dv_figure(name, title, ylabel, solid, other, style, scale=1.0, marker="", xlabel="ΔV"):
        """One panel per case: column `solid` (and `other`, in `style`) vs ΔV for each of the 3 stops."""
        fig, axes = grid(title)
        for ax, c in zip(axes, cases):
            for k in (1, 2, 3):
                dv = series(c, k, "volume_loss")
                ax.plot(dv, [scale * v for v in series(c, k, solid)], "-" + marker, ms=3, color=colors[k - 1],
                        label=f"from ε = {series(c, k, 'porosity')[0]:.3f}")
                ax.plot(dv, [scale * v for v in series(c, k, other)], style, color=colors[k - 1])
            ax.set(title=c, xlabel=xlabel, ylabel=ylabel)
            ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(a.out, name), dpi=120)

    dv_figure("porosity_vs_dv.png", "Porosity during reduction (solid) and E8 no-shrinkage estimate (dashed)",
              "porosity", "porosity", "e8_porosity", "--", marker="o", xlabel="ΔV (NiO volume loss)")
    dv_figure("tpb_vs_dv.png", "TPB during reduction: total (solid), active (dotted)", "TPB (µm⁻²)",
              "tpb_total_per_m2", "tpb_active_per_m2", ":", scale=1e-12)
    dv_figure("shrinkage_vs_dv.png", "Sample shrinkage during reduction: z (solid), x (dashed)", "shrinkage (%)",
              "shrink_z", "shrink_x", "--", scale=100.0)

    fig, axes = grid("TPB vs porosity: sintering (grey) and reduction to ΔV 0.41 (arrows)")
    for ax, c in zip(axes, cases):
        s = [r for r in sint if r["case"] == c and r.get("stage") == "sintering"]
        ax.plot([float(r["porosity"]) for r in s], [float(r["tpb_total_per_m2"]) * 1e-12 for r in s], "o-",
                color="grey", ms=3, label="sintering stops")
        for k in (1, 2, 3):
            e, t = series(c, k, "porosity"), series(c, k, "tpb_total_per_m2")
            ax.annotate("", xy=(e[-1], t[-1] * 1e-12), xytext=(e[0], t[0] * 1e-12),
                        arrowprops=dict(arrowstyle="->", color=colors[k - 1]))
            ax.plot([e[-1]], [t[-1] * 1e-12], "s", color=colors[k - 1], label=f"reduced from {e[0]:.3f}")
        ax.set(title=c, xlabel="porosity", ylabel="TPB total (µm⁻²)")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "tpb_vs_porosity.png"), dpi=120)

    print(f"reduction study of {len(cases)} cases: {a.out}/reduction_study.csv and 4 figures")


if __name__ == "__main__":
    main()
