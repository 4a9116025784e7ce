#!/usr/bin/env bash
# Benchmark: strong scaling of the distributed sintering step from 1 to P processes (issue 6).
# For each N it packs (or reuses) the NiO/YSZ column of bench/scaling.sh and runs build/sinter_bench
# with the PETSc backend (CG + GAMG, the case's settings) for STEPS steps on 1 process and under
# mpirun on each P of NPROCS. Reports a step in a run (the mean after the first), its assembly and
# solve totals, iterations, and speed-up and parallel efficiency against 1 process.
# Prints one JSON line per (N, P) and writes them, with a CSV digest, to OUT (default
# bench/results/strong_scaling.{jsonl,csv}).
#
# Usage: bench/strong_scaling.sh [BUILD_DIR]     environment: SIZES="100000 300000", NPROCS="2",
#        STEPS=4, OUT=DIR, PACKINGS=DIR (reuse DIR/nN/output/snapshots/000_green.h5; keep new ones),
#        PETSC_ARGS="..." (PETSc options for every run, e.g. "-matptap_via allatonce")
set -euo pipefail
source "$(dirname "$0")/column_packing.sh"
build=${1:-build}
sizes=${SIZES:-"100000 300000"}
nprocs=${NPROCS:-2}
steps=${STEPS:-4}
out=${OUT:-bench/results}
mkdir -p "$out"
work=${PACKINGS:-$(mktemp -d)}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
jsonl="$out/strong_scaling.jsonl"
: > "$jsonl"
for n in $sizes; do
  dir=$(column_packing "$build" "$work" "$n")
  for p in 1 $nprocs; do
    launch=()
    [ "$p" -gt 1 ] && launch=(mpirun -n "$p")
    line=$("${launch[@]}" "$build/sinter_bench" --case "$dir" --state "$dir/output/snapshots/000_green.h5" \
             --repeat 1 --steps "$steps" --backend petsc -- ${PETSC_ARGS:-} 2>&1 | tail -1) || true
    [[ $line == \{* ]] || line=$(python3 -c 'import json,sys; print(json.dumps({"error": sys.argv[1]}))' "$line")
    echo "{\"n\": $n, \"processes\": $p, \"result\": $line}" | tee -a "$jsonl"
  done
done
python3 - "$jsonl" "$out/strong_scaling.csv" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
base = {r["n"]: r["result"] for r in rows if r["processes"] == 1 and "error" not in r["result"]}
with open(sys.argv[2], "w") as f:
    f.write("n,processes,t_step_s,t_assembly_s,t_solve_s,iterations,setups,peak_rss_mb_all_ranks,"
            "speedup_step,efficiency_step,speedup_assembly,efficiency_assembly,speedup_solve,efficiency_solve\n")
    for r in rows:
        d, n, p = r["result"], r["n"], r["processes"]
        if "error" in d:
            f.write(f"{n},{p},error\n")
            continue
        b = base.get(n)
        s = lambda key: b[key] / d[key] if b else float("nan")
        f.write(f"{n},{p},{d['t_step_mean_later_s']:.4g},{d['steps_t_assembly_s']/d['steps']:.4g},"
                f"{d['steps_t_solve_s']/d['steps']:.4g},{d['steps_iterations']},{d['steps_setups']},"
                f"{d['steps_peak_rss_mb_all_ranks']:.0f},"
                f"{s('t_step_mean_later_s'):.3f},{s('t_step_mean_later_s')/p:.3f},"
                f"{s('steps_t_assembly_s'):.3f},{s('steps_t_assembly_s')/p:.3f},"
                f"{s('steps_t_solve_s'):.3f},{s('steps_t_solve_s')/p:.3f}\n")
print(open(sys.argv[2]).read())
PY
