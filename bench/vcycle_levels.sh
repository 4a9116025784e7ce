#!/usr/bin/env bash
# Where a GAMG V-cycle's time goes, level by level, against N (issue 8: why the step grows faster
# than N). For each N it runs build/sinter_bench on the green column of bench/scaling.sh (one fresh
# solve, then STEPS steps as a run takes them) with PETSc's -log_view -pc_mg_log -ksp_view, keeps
# both logs in OUT, and prints one table: per level its rows and nonzeros (from -ksp_view), its time
# per V-cycle (smoothing, residual and interpolation, from -pc_mg_log) and its flop rate (PETSc's
# own flop counts over that time); then per N the flops per particle and V-cycle, the flop rate of
# the whole cycle, and the operator complexity (all levels' nonzeros over the fine matrix's).
#
# Usage: bench/vcycle_levels.sh [BUILD_DIR]   environment: SIZES="10000 100000 300000",
#        STEPS=3, PACKINGS=DIR (reuse the columns of bench/scaling.sh kept in DIR/nN; packs missing ones there), OUT=DIR
#        (default bench/results/vcycle_levels). About 3 minutes for the default sizes.
set -euo pipefail
source "$(dirname "$0")/column_packing.sh"
build=${1:-build}
sizes=${SIZES:-"10000 100000 300000"}
steps=${STEPS:-3}
work=${PACKINGS:-$(mktemp -d)}
out=${OUT:-bench/results/vcycle_levels}
mkdir -p "$out"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
for n in $sizes; do
  dir=$(column_packing "$build" "$work" "$n")
  "$build/sinter_bench" --case "$dir" --state "$dir/output/snapshots/000_green.h5" --repeat 1 --steps "$steps" \
    --backend petsc -- -ksp_type cg -pc_type gamg -log_view ":$out/n$n.log_view.txt" -pc_mg_log \
    -ksp_view ":$out/n$n.ksp_view.txt" 2>&1 | tail -1 > "$out/n$n.json"
done
python3 - "$out" $sizes <<'PY'
import json, re, sys
out, sizes = sys.argv[1], [int(x) for x in sys.argv[2:]]
print("| N | level | rows | nonzeros | ms per V-cycle | Gflop/s |")
print("|---|---|---|---|---|---|")
summary = []
for n in sizes:
    kv = open(f"{out}/n{n}.ksp_view.txt").read()
    # each level's matrix as -ksp_view prints it: rows, then its nonzeros (coarse level first)
    mats = {}
    for rows, nnz in re.findall(r"rows=(\d+), cols=\d+, bs=3\n\s+total: nonzeros=(\d+)", kv):
        mats.setdefault(int(rows), int(nnz))
    levels = sorted(mats)  # by rows: level 0 (coarsest) first
    fine = levels[-1]
    lv, cycles = {}, None
    for line in open(f"{out}/n{n}.log_view.txt"):
        m = re.match(r"^MG(Smooth|Resid|Interp) Level (\d+)\s+(\d+)\s+\S+\s+(\S+)\s+\S+\s+(\S+)", line)
        if m:
            k = int(m.group(2))
            t, f = lv.get(k, (0.0, 0.0))
            lv[k] = (t + float(m.group(4)), f + float(m.group(5)))
            if k == 0 and cycles is None:
                cycles = int(m.group(3))
    T = sum(t for t, _ in lv.values())
    F = sum(f for _, f in lv.values())
    for k in sorted(lv, reverse=True):
        rows = levels[k] if k < len(levels) else 0
        t, f = lv[k]
        print(f"| {n:,} | {k} | {rows:,} | {mats.get(rows, 0):,} | {t / cycles * 1e3:.3g} | {f / t / 1e9 if t else 0:.2f} |")
    complexity = sum(mats.values()) / mats[fine]
    j = json.loads(open(f"{out}/n{n}.json").read())
    summary.append((n, T / cycles * 1e3, F / cycles / n, F / T / 1e9, complexity, j.get("t_step_mean_later_s")))
print()
print("| N | V-cycle (ms) | flop per particle and V-cycle | Gflop/s of the cycle | operator complexity | step in a run (s) |")
print("|---|---|---|---|---|---|")
for n, ms, fpp, rate, cx, step in summary:
    print(f"| {n:,} | {ms:.3g} | {fpp:.0f} | {rate:.2f} | {cx:.2f} | {step:.3g} |")
if len(summary) >= 2:
    import math
    (n0, ms0, f0, r0, _, _), (n1, ms1, f1, r1, _, _) = summary[0], summary[-1]
    L = math.log(n1 / n0)
    work, rate = math.log(f1 / f0) / L, math.log(r0 / r1) / L
    term = lambda x: f"{'+' if x >= 0 else '−'} {abs(x):.3f}"
    print(f"\nV-cycle from {n0:,} to {n1:,}: N^{1 + math.log(ms1 / ms0 / (n1 / n0)) / L:.3f} = 1 "
          f"{term(work)} (flops per particle) {term(rate)} (flop rate)")
PY
