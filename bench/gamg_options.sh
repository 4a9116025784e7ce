#!/usr/bin/env bash
# One fresh CG + GAMG solve of a state with extra PETSc options, summarized on one line: iterations,
# PCSetUp and KSPSolve times (from -log_view), the whole solve, peak RSS, the operator complexity
# minus one (coarse levels' nonzeros over the fine matrix's) and the nonzeros of every level.
#   bench/gamg_options.sh CASE_DIR STATE translations|rigid [PETSc options ...]
# e.g. bench/gamg_options.sh /tmp/n300000 /tmp/n300000/output/snapshots/000_green.h5 translations -pc_gamg_square_graph 2
# (a state from bench/scaling.sh with KEEP=1 or PACKINGS=DIR). BUILD=dir (default build).
set -euo pipefail
case=$1; state=$2; ns=$3; shift 3
build=${BUILD:-build}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
out=$("$build/sinter_bench" --case $case --state $state --repeat 1 --near-null-space $ns --backend petsc -- -ksp_type cg -pc_type gamg -ksp_view -log_view "$@" 2>&1)
echo "$out" | python3 -c '
import sys, json, re
t = sys.stdin.read()
j = json.loads([l for l in t.splitlines() if l.startswith("{")][-1])
nnz = [int(x) for x in re.findall(r"total: nonzeros=(\d+)", t)]
# unique level matrices in the order printed: coarse first, fine last
lv = []
for x in nnz:
    if not lv or lv[-1] != x: lv.append(x)
fine = lv[-1] if lv else 1
cx = (sum(lv) - fine) / fine if lv else 0  # the fine matrix appears twice (level and operator)
def ev(name):
    m = re.search(r"^" + re.escape(name) + r"\s+(\d+)\s+\S+\s+(\S+)", t, re.M)
    return float(m.group(2)) if m else 0.0
print("%-14s %-50s it %4s setup %6.2f solve %6.2f total %6.2f rss %5.0f MB  op.complexity %.2f levels %s" % (sys.argv[1], " ".join(sys.argv[2:]), j.get("iterations"), ev("PCSetUp"), ev("KSPSolve"), j.get("t_solve_s", -1), j.get("peak_rss_mb", 0), cx, lv[::-1]))
' "$ns" "$@"
