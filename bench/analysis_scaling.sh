#!/usr/bin/env bash
# The analysis stage against N (issue 8's per-stage costs): the whole microstructure analysis of
# docs/physics.md §7 (porosity, pore surface, TPB, contacts, percolation; the default analysis settings, no
# voxel image) and one snapshot write, of the green columns of bench/scaling.sh, on one process.
# Prints a table, the minimum over REPEAT runs of build/snapshot_io_bench per N, and the fitted
# exponents; keeps the JSON lines in OUT/analysis_scaling.jsonl.
#
# Usage: bench/analysis_scaling.sh [BUILD_DIR]   environment: SIZES="1000 10000 100000 300000
#        1000000", REPEAT=3, PACKINGS=DIR (reuse the columns of bench/scaling.sh kept in DIR/nN; packs missing ones there),
#        OUT=DIR (default bench/results/analysis_scaling). About 2 minutes for the default sizes.
set -euo pipefail
source "$(dirname "$0")/column_packing.sh"
build=${1:-build}
sizes=${SIZES:-"1000 10000 100000 300000 1000000"}
repeat=${REPEAT:-3}
work=${PACKINGS:-$(mktemp -d)}
out=${OUT:-bench/results/analysis_scaling}
mkdir -p "$out"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
: > "$out/analysis_scaling.jsonl"
for n in $sizes; do
  snap=$(column_packing "$build" "$work" "$n")/output/snapshots/000_green.h5
  for r in $(seq "$repeat"); do
    echo "{\"n\": $n, \"result\": $("$build/snapshot_io_bench" "$snap" "$scratch" 1 | tail -1)}" >> "$out/analysis_scaling.jsonl"
  done
done
python3 - "$out/analysis_scaling.jsonl" "$(dirname "$0")" <<'PY'
import json, math, sys
sys.path.insert(0, sys.argv[2])
from render_results import fit  # least-squares slope of log y against log x
best = {}
for line in open(sys.argv[1]):
    d = json.loads(line)
    r = d["result"]
    b = best.setdefault(d["n"], {"analysis_s": math.inf, "write_s": math.inf, "particles": r["particles"]})
    b["analysis_s"] = min(b["analysis_s"], r["analysis_s"])
    b["write_s"] = min(b["write_s"], r["write_s"])
print("| N | analysis (s) | per particle (µs) | snapshot write (s) |")
print("|---|---|---|---|")
for n in sorted(best):
    b = best[n]
    print(f"| {n:,} | {b['analysis_s']:.3g} | {b['analysis_s'] / b['particles'] * 1e6:.3g} | {b['write_s']:.3g} |")
for lo, hi in ((10000, 300000), (10000, 1000000)):
    pts = [(n, best[n]["analysis_s"]) for n in best if lo <= n <= hi]
    if len(pts) >= 2:
        print(f"- analysis: N^{fit(pts):.2f} from {lo:,} to {max(p[0] for p in pts):,}")
PY
