#!/usr/bin/env bash
# Benchmark: cost of one implicit sintering step against the number of particles, per stage and
# per linear-solver backend (issue 8). For each N it packs a NiO/YSZ column with the aspect of
# cases/nio-ysz (lateral size ∝ N^(1/3)), prepares it for sintering, and runs build/sinter_bench
# on that first sintering step with every backend. Prints one JSON line per (N, backend) and writes
# them, with a CSV digest, to OUT (default bench/results/scaling.{jsonl,csv}).
#
# With STEPS=K (default 3) each backend then runs K sintering steps as a run would (warm starts,
# reuse of factorizations or preconditioners, the backend's pattern skin): the time per step in a run.
#
# Usage: bench/scaling.sh [BUILD_DIR]      environment: SIZES="1000 10000 100000", OUT=DIR,
#        BACKENDS="cholmod gamg hypre icc eigen-cg", REPEAT=3, STEPS=3, KEEP=1 (keep the packings),
#        PACKINGS=DIR (reuse DIR/nN/output/snapshots/000_green.h5 where it exists, and keep new ones there),
#        DIRECT_MAX=300000 (CHOLMOD is skipped above this N: 1,000,000 would need about 20 GB)
set -euo pipefail
source "$(dirname "$0")/column_packing.sh"
build=${1:-build}
sizes=${SIZES:-"1000 10000 100000"}
backends=${BACKENDS:-"cholmod gamg hypre icc eigen-cg"}
repeat=${REPEAT:-3}
steps=${STEPS:-3}
direct_max=${DIRECT_MAX:-300000}
out=${OUT:-bench/results}
mkdir -p "$out"
work=${PACKINGS:-$(mktemp -d)}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
jsonl="$out/scaling.jsonl"
: > "$jsonl"
for n in $sizes; do
  dir=$(column_packing "$build" "$work" "$n")
  for b in $backends; do
    if [ "$b" = cholmod ] && [ "$n" -gt "$direct_max" ]; then continue; fi
    case $b in
      cholmod)  args=(--backend cholmod) ;;
      gamg)     args=(--backend petsc -- -ksp_type cg -pc_type gamg) ;;
      hypre)    args=(--backend petsc -- -ksp_type cg -pc_type hypre) ;;
      icc)      args=(--backend petsc -- -ksp_type cg -pc_type icc) ;;
      eigen-cg) args=(--backend eigen-cg) ;;
      *) echo "unknown backend $b" >&2; exit 2 ;;
    esac
    line=$("$build/sinter_bench" --case "$dir" --state "$dir/output/snapshots/000_green.h5" \
             --repeat "$repeat" --steps "$steps" "${args[@]}" 2>&1 | tail -1) || true
    [[ $line == \{* ]] || line=$(python3 -c 'import json,sys; print(json.dumps({"error": sys.argv[1]}))' "$line")
    echo "{\"label\": \"$b\", \"n\": $n, \"result\": $line}" | tee -a "$jsonl"
  done
done
python3 - "$jsonl" "$out/scaling.csv" <<'PY'
import json, math, sys
rows = []
for line in open(sys.argv[1]):
    try:
        d = json.loads(line)
    except json.JSONDecodeError:
        continue
    r = d.get("result") or {}
    if not isinstance(r, dict) or "t_solve_s" not in r:
        rows.append([d["label"], d["n"]] + [""] * 12 + ["failed"])
        continue
    step = r["t_contacts_s"] + r["t_assembly_s"] + r["t_solve_s"]
    later = r.get("t_step_mean_later_s", "")
    rows.append([d["label"], d["n"], r["t_contacts_s"], r["t_assembly_s"], r["t_solve_s"], r["iterations"],
                 step / r["particles"] * 1e6, r["peak_rss_mb"] * 1024 / r["particles"], r["peak_rss_mb"],
                 r.get("steps", ""), later, r.get("steps_setups", ""), r.get("steps_iterations", ""),
                 r.get("steps_peak_rss_mb", ""), ""])
with open(sys.argv[2], "w") as f:
    f.write("backend,particles,t_contacts_s,t_assembly_s,t_solve_s,iterations,us_per_particle_step,peak_rss_kb_per_particle,"
            "peak_rss_mb,steps,t_step_in_run_s,steps_setups,steps_iterations,steps_peak_rss_mb,note\n")
    for r in rows:
        f.write(",".join(str(x) for x in r) + "\n")
# Fitted exponents vs N per backend (log-log least squares over the sizes measured): of the fresh
# solve (column 4) and of the time per step in a run (column 10, the steps after the first).
def fit(col, what):
    by = {}
    for r in rows:
        if r[-1] == "" and r[col] not in ("", None):
            by.setdefault(r[0], []).append((math.log(r[1]), math.log(r[col])))
    for b, pts in by.items():
        if len(pts) >= 2:
            mx = sum(p[0] for p in pts) / len(pts); my = sum(p[1] for p in pts) / len(pts)
            k = sum((p[0] - mx) * (p[1] - my) for p in pts) / sum((p[0] - mx) ** 2 for p in pts)
            print(f"{b}: {what} ~ N^{k:.2f} over {len(pts)} sizes")
fit(4, "solve time")
fit(10, "time per step in a run")
print("wrote", sys.argv[2])
PY
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); commit $(git rev-parse --short HEAD 2>/dev/null || echo '?')"
if [ -n "${PACKINGS:-}" ] || [ "${KEEP:-0}" = 1 ]; then echo "packings kept in $work"; else rm -rf "$work"; fi
