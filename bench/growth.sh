#!/usr/bin/env bash
# How the cost of a sintering step grows with N, measured against this machine's drift (issue 8's
# N^1.1 target). bench/scaling.sh measures each size once, minutes apart; on the 2-core
# development machine the same 10,000-particle step takes 0.066 s in one run and 0.096 s in
# another, which alone moves the fitted exponent by 0.1. Here the sizes alternate within each
# round (10,000, 100,000, 300,000, then again), every run is build/sinter_bench with the case's
# PETSc settings (CG + GAMG, matrix-free K·x, lagged setups) for STEPS steps from the green column of
# bench/scaling.sh, and the digest gives per size and process count the median step in a run
# (the mean of the steps after the first) over the rounds, the exponent fitted to the medians, and
# the range of the exponents fitted within each round.
#
# Usage: bench/growth.sh [BUILD_DIR]   environment: SIZES="10000 100000 300000", ROUNDS=5,
#        STEPS=4, PROCS="1" (e.g. "1 2": each size also under mpirun -n 2 in every round),
#        PACKINGS=DIR (reuse the columns of bench/scaling.sh kept in DIR/nN; packs missing ones there), OUT=DIR (default
#        bench/results/growth). About 65 s per round on one process for the default sizes.
set -euo pipefail
source "$(dirname "$0")/column_packing.sh"
build=${1:-build}
sizes=${SIZES:-"10000 100000 300000"}
rounds=${ROUNDS:-5}
steps=${STEPS:-4}
procs=${PROCS:-1}
work=${PACKINGS:-$(mktemp -d)}
out=${OUT:-bench/results/growth}
mkdir -p "$out"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
jsonl="$out/growth.jsonl"
: > "$jsonl"
for r in $(seq "$rounds"); do
  for n in $sizes; do
    dir=$(column_packing "$build" "$work" "$n")
    for p in $procs; do
      launch=()
      [ "$p" -gt 1 ] && launch=(mpirun -n "$p")
      line=$("${launch[@]}" "$build/sinter_bench" --case "$dir" --state "$dir/output/snapshots/000_green.h5" \
               --repeat 1 --steps "$steps" --backend petsc 2>&1 | tail -1) || true
      [[ $line == \{* ]] || line=$(python3 -c 'import json,sys; print(json.dumps({"error": sys.argv[1]}))' "$line")
      echo "{\"n\": $n, \"processes\": $p, \"round\": $r, \"result\": $line}" >> "$jsonl"
    done
  done
done
python3 - "$jsonl" "$(dirname "$0")" <<'PY'
import json, statistics, sys
sys.path.insert(0, sys.argv[2])
from render_results import fit  # least-squares slope of log y against log x
rows = [json.loads(l) for l in open(sys.argv[1])]
ok = [r for r in rows if "t_step_mean_later_s" in r["result"]]
table, fits = [], []
for p in sorted({r["processes"] for r in ok}):
    by = {}
    for r in ok:
        if r["processes"] == p:
            by.setdefault(r["n"], []).append(r)
    med = {}
    for n in sorted(by):
        t = [x["result"]["t_step_mean_later_s"] for x in by[n]]
        its = statistics.median(x["result"]["steps_iterations"] / x["result"]["steps"] for x in by[n])
        med[n] = statistics.median(t)
        table.append(f"| {p} | {n:,} | {len(t)} | {med[n]:.3g} | {min(t):.3g}–{max(t):.3g} | {med[n] / n * 1e6:.3g} | {its:.0f} |")
    per = []  # the exponent fitted within each round that ran every size
    for rd in sorted({x["round"] for v in by.values() for x in v}):
        pts = [(x["n"], x["result"]["t_step_mean_later_s"]) for v in by.values() for x in v if x["round"] == rd]
        if len(pts) == len(by) and len(pts) >= 2:
            per.append(fit(pts))
    if len(med) >= 2:
        line = f"- {p} process{'es' if p > 1 else ''}: N^{fit(sorted(med.items())):.2f} over the medians from {min(med):,} to {max(med):,}"
        if per:
            line += f"; within the rounds N^{min(per):.2f} to N^{max(per):.2f}"
        fits.append(line)
print("| processes | N | rounds | step in a run, median (s) | range (s) | per particle-step (µs) | CG iterations per step |")
print("|---|---|---|---|---|---|---|")
print("\n".join(table) + "\n")
print("\n".join(fits))
failed = [r for r in rows if "t_step_mean_later_s" not in r["result"]]
for r in failed:
    print(f"- failed: {r['n']:,} particles, {r['processes']} processes, round {r['round']}: {r['result'].get('error', '')}")
PY
