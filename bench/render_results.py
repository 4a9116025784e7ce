#!/usr/bin/env python3
"""Rewrites the generated blocks of bench/RESULTS.md from the raw results of bench/make_results.sh.

    bench/render_results.py OUT RESULTS.md

A block is the text between "<!-- BEGIN generated:NAME -->" and "<!-- END generated:NAME -->".
Blocks whose results are missing in OUT are left as they are.
"""
import csv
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
    rows, fits = [], []
    for sub in ("scaling", "large"):
        p = os.path.join(out, sub, "scaling.csv")
        if os.path.exists(p):
            rows += read_csv(p)
        log = os.path.join(out, sub + ".log")
        if os.path.exists(log):
            fits += [f"- {sub}: {l.strip()}" for l in open(log) if "~ N^" in l]
    if not rows:
        return None
    order = list(NAMES)
    rows.sort(key=lambda r: (order.index(r["backend"]) if r["backend"] in order else 99, int(r["particles"])))
    lines = ["| backend | N | contacts (s) | assembly (s) | solve (s) | iterations | peak RSS | step in a run (s) | setups in those steps | peak RSS in the run |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r.get("note") == "failed":
            lines.append(f"| {NAMES.get(r['backend'], r['backend'])} | {int(r['particles']):,} | failed | | | | | | | |")
            continue
        setups = f"{r['steps_setups']} in {r['steps']} steps" if r.get("steps") else ""
        lines.append("| {} | {:,} | {} | {} | {} | {} | {} MB ({} kB/particle) | {} | {} | {} |".format(
            NAMES.get(r["backend"], r["backend"]), int(r["particles"]), num(r["t_contacts_s"], ".3g"),
            num(r["t_assembly_s"], ".3g"), num(r["t_solve_s"], ".3g"), r["iterations"], num(r["peak_rss_mb"], ",.0f"),
            num(r["peak_rss_kb_per_particle"], ".1f"), num(r.get("t_step_in_run_s"), ".3g"), setups,
            (num(r.get("steps_peak_rss_mb"), ",.0f") + " MB") if r.get("steps_peak_rss_mb") else ""))
    return "\n".join(lines + [""] + fits)


def explicit_block(out):
    parts = []
    for sub, title in (("explicit_small", "cases/small (500 particles)"), ("explicit_10k", "cases/nio-ysz (10,000 particles)")):
        p = os.path.join(out, sub, "results.csv")
        if not os.path.exists(p):
            continue
        lines = [f"{title}:", "", "| run | macro steps | solves / substeps | sintering wall time (s) | t/τ at ε = 0.35 | max deviation from the reference |",
                 "|---|---|---|---|---|---|"]
        for r in read_csv(p):
            lines.append(f"| {r['run']} | {r['steps']} | {int(float(r['substeps_or_iterations'])):,} | {num(r['sinter_wall_s'], '.3g')} | {r['t_over_tau_at_0.35']} | {r['max_porosity_deviation']} |")
        parts.append("\n".join(lines))
    return "\n\n".join(parts) if parts else None


def text_block(path):
    if not os.path.exists(path):
        return None
    return "```\n" + open(path).read().rstrip() + "\n```"


def main():
    out, md = sys.argv[1], sys.argv[2]
    blocks = {"machine": text_block(os.path.join(out, "machine.txt")),
              "reference": text_block(os.path.join(out, "reference.txt")),
              "scaling": scaling_block(out), "explicit": explicit_block(out)}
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
