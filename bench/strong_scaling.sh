#!/usr/bin/env bash
# Benchmark: strong scaling of the distributed sintering step from 1 to P processes (issue 6).
# For each N it packs (or reuses) the NiO/YSZ column of bench/scaling.sh and runs build/sinter_bench
# with the PETSc backend (CG + GAMG, the case's settings) for STEPS steps on 1 process and under
# mpirun on each P of NPROCS. Reports a step in a run (the mean after the first), its assembly and
# solve totals, iterations, and speed-up and parallel efficiency against 1 process.
# Prints one JSON line per (N, P, repeat) and writes them, with a CSV digest, to OUT (default
# bench/results/strong_scaling.{jsonl,csv}). With REPEATS > 1 the process counts alternate
# (1, P, 1, P, …) and the digest gives the median of each time over the repeats, the speed-ups
# and efficiencies of the medians, and the range of the per-repeat step efficiency: on the 2-core
# development machine 1-process times vary by up to 24 % between runs minutes apart.
#
# Usage: bench/strong_scaling.sh [BUILD_DIR]     environment: SIZES="100000 300000", NPROCS="2",
#        STEPS=4, REPEATS=1, OUT=DIR, PACKINGS=DIR (reuse DIR/nN/output/snapshots/000_green.h5;
#        keep new ones), PETSC_ARGS="..." (PETSc options for every run, e.g. "-matptap_via allatonce")
set -euo pipefail
source "$(dirname "$0")/column_packing.sh"
build=${1:-build}
sizes=${SIZES:-"100000 300000"}
nprocs=${NPROCS:-2}
steps=${STEPS:-4}
repeats=${REPEATS:-1}
out=${OUT:-bench/results}
mkdir -p "$out"
work=${PACKINGS:-$(mktemp -d)}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
jsonl="$out/strong_scaling.jsonl"
: > "$jsonl"
for n in $sizes; do
  dir=$(column_packing "$build" "$work" "$n")
  for r in $(seq "$repeats"); do
    for p in 1 $nprocs; do
      launch=()
      [ "$p" -gt 1 ] && launch=(mpirun -n "$p")
      line=$("${launch[@]}" "$build/sinter_bench" --case "$dir" --state "$dir/output/snapshots/000_green.h5" \
               --repeat 1 --steps "$steps" --backend petsc -- ${PETSC_ARGS:-} 2>&1 | tail -1) || true
      [[ $line == \{* ]] || line=$(python3 -c 'import json,sys; print(json.dumps({"error": sys.argv[1]}))' "$line")
      echo "{\"n\": $n, \"processes\": $p, \"repeat\": $r, \"result\": $line}" | tee -a "$jsonl"
    done
  done
done
python3 - "$jsonl" "$out/strong_scaling.csv" <<'PY'
import json, statistics, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
keys = ["t_step_mean_later_s", "steps_t_assembly_s", "steps_t_solve_s"]
runs = {}  # (n, processes) -> the results of its repeats that ran
for r in rows:
    if "error" not in r["result"]:
        runs.setdefault((r["n"], r["processes"]), []).append(r)
med = {k: {key: statistics.median(x["result"][key] for x in v) for key in keys} for k, v in runs.items()}
with open(sys.argv[2], "w") as f:
    f.write("n,processes,repeats,t_step_s,t_assembly_s,t_solve_s,iterations,setups,peak_rss_mb_all_ranks,"
            "speedup_step,efficiency_step,speedup_assembly,efficiency_assembly,speedup_solve,efficiency_solve,"
            "efficiency_step_min,efficiency_step_max\n")
    for (n, p), v in sorted(runs.items()):
        d, b = med[(n, p)], med.get((n, 1))
        last = v[-1]["result"]
        s = lambda key: b[key] / d[key] if b else float("nan")
        # Per repeat: the step against the same repeat's 1-process step (its neighbour in time).
        base = {x["repeat"]: x["result"]["t_step_mean_later_s"] for x in runs.get((n, 1), [])}
        per = [base[x["repeat"]] / x["result"]["t_step_mean_later_s"] / p for x in v if x["repeat"] in base]
        f.write(f"{n},{p},{len(v)},{d['t_step_mean_later_s']:.4g},{d['steps_t_assembly_s']/last['steps']:.4g},"
                f"{d['steps_t_solve_s']/last['steps']:.4g},{last['steps_iterations']},{last['steps_setups']},"
                f"{last['steps_peak_rss_mb_all_ranks']:.0f},"
                f"{s('t_step_mean_later_s'):.3f},{s('t_step_mean_later_s')/p:.3f},"
                f"{s('steps_t_assembly_s'):.3f},{s('steps_t_assembly_s')/p:.3f},"
                f"{s('steps_t_solve_s'):.3f},{s('steps_t_solve_s')/p:.3f},"
                f"{min(per) if per else float('nan'):.3f},{max(per) if per else float('nan'):.3f}\n")
    for r in rows:
        if "error" in r["result"]:
            f.write(f"{r['n']},{r['processes']},error\n")
print(open(sys.argv[2]).read())
PY
