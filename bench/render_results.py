#!/usr/bin/env python3
"""Rewrites the generated blocks of bench/RESULTS.md from the raw results of bench/make_results.sh.

    bench/render_results.py OUT RESULTS.md

A block is the text between "<!-- BEGIN generated:NAME -->" and "<!-- END generated:NAME -->".
Blocks whose results are missing in OUT are left as they are.
"""
import csv
import math
import os
import re
import sys


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def num(x, fmt):
    try:
        return format(float(x), fmt)
    except (TypeError, ValueError):
        return ""


NAMES = {"cholmod": "CHOLMOD (node-metis)", "gamg": "PETSc CG + GAMG", "hypre": "PETSc CG + hypre BoomerAMG",
         "icc": "PETSc CG + ICC", "eigen-cg": "Eigen CG + IC"}


def scaling_block(out):
    rows = []
    for sub in ("scaling", "large", "large_others"):
        p = os.path.join(out, sub, "scaling.csv")
        if os.path.exists(p):
            rows += read_csv(p)
    if not rows:
        return None
    order = list(NAMES)
    rows.sort(key=lambda r: (order.index(r["backend"]) if r["backend"] in order else 99, int(r["particles"])))
    lines = ["| backend | N | contacts (s) | assembly (s) | solve (s) | iterations | peak RSS | step in a run (s) | per particle-step (µs) | setups in those steps | peak RSS in the run |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r.get("note") == "failed":
            lines.append(f"| {NAMES.get(r['backend'], r['backend'])} | {int(r['particles']):,} | failed | | | | | | | | |")
            continue
        setups = f"{r['steps_setups']} in {r['steps']} steps" if r.get("steps") else ""
        try:  # the step in a run per particle, in microseconds
            per_particle = float(r["t_step_in_run_s"]) / int(r["particles"]) * 1e6
        except (KeyError, TypeError, ValueError):
            per_particle = ""
        lines.append("| {} | {:,} | {} | {} | {} | {} | {} MB ({} kB/particle) | {} | {} | {} | {} |".format(
            NAMES.get(r["backend"], r["backend"]), int(r["particles"]), num(r["t_contacts_s"], ".3g"),
            num(r["t_assembly_s"], ".3g"), num(r["t_solve_s"], ".3g"), r["iterations"], num(r["peak_rss_mb"], ",.0f"),
            num(r["peak_rss_kb_per_particle"], ".1f"), num(r.get("t_step_in_run_s"), ".3g"),
            num(per_particle, ".3g"), setups,
            (num(r.get("steps_peak_rss_mb"), ",.0f") + " MB") if r.get("steps_peak_rss_mb") else ""))
    return "\n".join(lines + [""] + fitted(rows))


def fit(pts):
    """Least-squares slope of log y against log x."""
    lx = [math.log(x) for x, _ in pts]
    ly = [math.log(y) for _, y in pts]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sum((a - mx) ** 2 for a in lx)


def fitted(rows):
    """Exponents of the cost per step against N (log-log least squares), 10,000 to 300,000 (the
    issue's range) and over every size from 10,000 up."""
    out = []
    for b in NAMES:
        for col, what in (("t_step_in_run_s", "step in a run"), ("t_solve_s", "one fresh solve")):
            pts = [(int(r["particles"]), float(r[col])) for r in rows
                   if r["backend"] == b and r.get("note") != "failed" and r.get(col) not in ("", None)
                   and int(r["particles"]) >= 10000]
            mid = [p for p in pts if p[0] <= 300000]
            if len(mid) >= 2:
                line = f"- {NAMES[b]}, {what}: N^{fit(mid):.2f} from 10,000 to {max(p[0] for p in mid):,}"
                if len(pts) > len(mid):
                    line += f"; N^{fit(pts):.2f} from 10,000 to {max(p[0] for p in pts):,}"
                out.append(line)
    return out


def limit_block(out):
    """The matrix-vector product against a plain copy of the same bytes, and the solve and the step
    in a run expressed in matrix-vector products, from the JSON lines of scaling.sh."""
    import json
    rows = []
    for sub in ("scaling", "large", "large_others"):
        p = os.path.join(out, sub, "scaling.jsonl")
        if not os.path.exists(p):
            continue
        for line in open(p):
            try:
                d = json.loads(line)
            except json.JSONDecodeError:
                continue
            r = d.get("result") or {}
            if d["label"] in ("cholmod", "gamg") and "t_spmv_s" in r:
                rows.append((d["n"], d["label"], r))
    if not rows:
        return None
    rows.sort(key=lambda x: (x[0], x[1]))
    lines = ["| N | backend | nonzeros of K | K·x (ms) | K·x (GB/s) | plain copy (GB/s) | one fresh solve, in K·x | a step in a run, in K·x |",
             "|---|---|---|---|---|---|---|---|"]
    for n, b, r in rows:
        step = r.get("t_step_mean_later_s")
        lines.append("| {:,} | {} | {:,} | {:.3g} | {:.1f} | {:.1f} | {:.0f} | {} |".format(
            n, NAMES[b], r["matrix_nonzeros"], r["t_spmv_s"] * 1e3, r["spmv_gb_per_s"], r["copy_gb_per_s"],
            r["solve_in_spmv"], f"{step / r['t_spmv_s']:.0f}" if step else ""))
    return "\n".join(lines)


def explicit_block(out):
    parts = []
    for sub, title in (("explicit_small", "cases/small (500 particles)"), ("explicit_10k", "cases/nio-ysz (10,000 particles)")):
        p = os.path.join(out, sub, "results.csv")
        if not os.path.exists(p):
            continue
        lines = [f"{title}:", "", "| run | macro steps | solves / substeps | sintering wall time (s) | t/τ at ε = 0.35 | max deviation from the reference |",
                 "|---|---|---|---|---|---|"]
        for r in read_csv(p):
            lines.append(f"| {r['run']} | {r['steps']} | {int(float(r['substeps_or_iterations'])):,} | {num(r['sinter_wall_s'], '.4g')} | {r['t_over_tau_at_0.35']} | {r['max_porosity_deviation']} |")
        parts.append("\n".join(lines))
    return "\n\n".join(parts) if parts else None


def text_block(path):
    if not os.path.exists(path):
        return None
    return "```\n" + open(path).read().rstrip() + "\n```"


def markdown_block(path):
    """A table a benchmark script printed as markdown (bench/growth.sh, bench/vcycle_levels.sh, bench/analysis_scaling.sh)."""
    if not os.path.exists(path):
        return None
    return open(path).read().rstrip()


def main():
    out, md = sys.argv[1], sys.argv[2]
    blocks = {"machine": text_block(os.path.join(out, "machine.txt")),
              "reference": text_block(os.path.join(out, "reference.txt")),
              "scaling": scaling_block(out), "limit": limit_block(out), "explicit": explicit_block(out),
              "growth": markdown_block(os.path.join(out, "growth.md")),
              "levels": markdown_block(os.path.join(out, "vcycle_levels.md")),
              "analysis": markdown_block(os.path.join(out, "analysis_scaling.md"))}
    text = open(md).read()
    for name, body in blocks.items():
        if body is None:
            continue
        pat = re.compile(r"(<!-- BEGIN generated:%s -->\n).*?(<!-- END generated:%s -->)" % (name, name), re.S)
        if not pat.search(text):
            print(f"{md}: no block '{name}'", file=sys.stderr)
            continue
        text = pat.sub(lambda m: m.group(1) + body + "\n" + m.group(2), text)
    tmp = md + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, md)
    print("rewrote", md)


if __name__ == "__main__":
    main()
