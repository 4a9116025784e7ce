#!/usr/bin/env bash
# Benchmark: weak scaling of the distributed sintering step (issue 6): PER_PROCESS particles on each
# of P processes (P = NPROCS, oversubscribed beyond the cores), the NiO/YSZ columns of
# bench/scaling.sh. For each P, build/sinter_bench takes one fresh step and STEPS steps in a run
# with the PETSc backend, and PETSc's -log_view counts the messages, bytes and reductions. Reports
# CG iterations per step and, from -log_view's KSPSolve event (all solves: the CG iterations with
# their V-cycles, and the setups done inside the solves), messages, bytes and reductions per rank
# and per CG iteration; from PCSetUp, the bytes per rank of one preconditioner setup. The
# projection in bench/RESULTS.md uses these (times beyond 2 processes measure oversubscription).
# Prints one JSON line per P and writes them, with a CSV digest, to OUT (default
# bench/results/weak_scaling.{jsonl,csv}).
#
# Usage: bench/weak_scaling.sh [BUILD_DIR]   environment: PER_PROCESS=12500, NPROCS="1 2 4 8", STEPS=3,
#        OUT=DIR, PACKINGS=DIR (reuse DIR/nN/output/snapshots/000_green.h5; keep new ones there)
set -euo pipefail
source "$(dirname "$0")/column_packing.sh"
build=${1:-build}
per=${PER_PROCESS:-12500}
nprocs=${NPROCS:-"1 2 4 8"}
steps=${STEPS:-3}
out=${OUT:-bench/results}
mkdir -p "$out"
work=${PACKINGS:-$(mktemp -d)}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
export OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_mpi_yield_when_idle=1
jsonl="$out/weak_scaling.jsonl"
: > "$jsonl"
for p in $nprocs; do
  n=$((p * per))
  dir=$(column_packing "$build" "$work" "$n")
  log="$out/weak_scaling_p$p.log_view.txt"
  launch=()
  [ "$p" -gt 1 ] && launch=(mpirun -n "$p")
  line=$("${launch[@]}" "$build/sinter_bench" --case "$dir" --state "$dir/output/snapshots/000_green.h5" \
           --repeat 1 --steps "$steps" --backend petsc -- -log_view ":$log" 2>&1 | tail -1) || true
  [[ $line == \{* ]] || line=$(python3 -c 'import json,sys; print(json.dumps({"error": sys.argv[1]}))' "$line")
  echo "{\"per_process\": $per, \"processes\": $p, \"n\": $n, \"result\": $line}" | tee -a "$jsonl"
done
python3 - "$jsonl" "$out" <<'PY'
import json, re, sys
jsonl, out = sys.argv[1], sys.argv[2]
def event(text, name):  # -log_view event line: count, then time, flop, messages, average length, reductions
    m = re.search(r"^" + name + r"\s+(.*)$", text, re.M)
    if not m:
        return None
    f = m.group(1).split()
    return {"count": float(f[0]), "messages": float(f[6]), "avg_len": float(f[7]), "reductions": float(f[8])}
with open(f"{out}/weak_scaling.csv", "w") as f:
    f.write("processes,n,iterations_fresh,iterations_per_step,t_step_s,ksp_messages_per_rank_per_iteration,"
            "ksp_kbytes_per_rank_per_iteration,ksp_reductions_per_iteration,setup_kbytes_per_rank_per_setup\n")
    for l in open(jsonl):
        r = json.loads(l)
        d, p = r["result"], r["processes"]
        if "error" in d:
            f.write(f"{p},{r['n']},error\n")
            continue
        text = open(f"{out}/weak_scaling_p{p}.log_view.txt").read()
        ksp, setup = event(text, "KSPSolve"), event(text, "PCSetUp")
        its = d["iterations"] + d["steps_iterations"]  # every CG iteration the log covers
        setups = 1 + d["steps_setups"]
        f.write(f"{p},{r['n']},{d['iterations']},{d['steps_iterations'] / d['steps']:.1f},"
                f"{d['t_step_mean_later_s']:.3g},{ksp['messages'] / p / its:.1f},"
                f"{ksp['messages'] * ksp['avg_len'] / p / its / 1e3:.1f},{ksp['reductions'] / its:.2f},"
                f"{setup['messages'] * setup['avg_len'] / p / setups / 1e3:.0f}\n")
print(open(f"{out}/weak_scaling.csv").read())
PY
