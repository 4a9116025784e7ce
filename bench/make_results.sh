#!/usr/bin/env bash
# Regenerates the measured figures of bench/RESULTS.md (issue 8): runs the benchmarks into OUT, then
# bench/render_results.py rewrites the generated tables of RESULTS.md (the blocks between
# "<!-- BEGIN generated:NAME -->" and "<!-- END generated:NAME -->"; the prose around them is not
# touched, so reread it against the new tables).
#
# Usage: bench/make_results.sh [BUILD_DIR]   (a Release build; nothing else should run meanwhile)
# Environment:
#   STAGES="reference scaling large large-others growth levels analysis explicit"
#                                               which benchmarks to run (default: these eight); the
#                                               distributed ones, "strong" (1 → 2 processes at
#                                               100,000 and 300,000) and "weak" (12,500 per process
#                                               on 1–8), run only when named: their tables in
#                                               RESULTS.md are written by hand from OUT/strong and
#                                               OUT/weak (about 8 and 6 min with the packings kept)
#   OUT=bench/results                           where the raw results go (JSON lines, CSV, logs)
#   PACKINGS=DIR                                keep the large packings there and reuse them (packing
#                                               300,000 particles takes about 9 min, 1,000,000 about 40)
#   LARGE_SIZES="300000 1000000"                sizes of the "large" stage (CHOLMOD up to 300,000;
#                                               "large-others": hypre, ICC and Eigen CG at 300,000)
#   SCALINGS="1e19 1e18 1e17"                   explicit mass scalings on cases/small
# Duration on the 2-core development machine, all stages: about 2 hours with fresh packings
# (packing 300,000 and 1,000,000 particles about 50 min). With PACKINGS kept, measured 2026-12-17:
# reference 0.5 min, scaling 1,000–100,000 with five backends 5.5 min, large 6 min, explicit
# 28 min on 500 particles plus 2 min on 10,000; large-others 24 min (Eigen CG alone 15 min),
# growth 10 min, levels 1.5 min, analysis 0.5 min (bench/growth.sh, bench/vcycle_levels.sh,
# bench/analysis_scaling.sh).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$here/build}" && pwd)
out=${OUT:-$here/bench/results}
stages=${STAGES:-"reference scaling large large-others growth levels analysis explicit"}
mkdir -p "$out"
cd "$here"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# One folder of packings for every stage (a scratch one, removed at the end, unless PACKINGS names one).
if [ -z "${PACKINGS:-}" ]; then
  PACKINGS=$(mktemp -d)
  trap 'rm -rf "$PACKINGS"' EXIT
fi
export PACKINGS
# Local changes to the code, not to the results this script rewrites (asked before it writes any).
dirty=$(git diff --quiet HEAD -- . ':(exclude)bench/results' ':(exclude)bench/RESULTS.md' 2>/dev/null || echo ' (with local changes)')
{
  echo "commit $(git rev-parse --short HEAD 2>/dev/null || echo '?')$dirty"
  echo "date $(date -u +%F)"
  echo "machine $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(free -g | awk '/Mem:/ {print $2}') GiB"
} > "$out/machine.txt"
for stage in $stages; do
  echo "== $stage ($(date -u +%T))" >&2
  case $stage in
    reference) bench/sinter_reference.sh "$build" > "$out/reference.txt" ;;
    scaling)   SIZES="1000 10000 100000" REPEAT=2 STEPS=3 OUT="$out/scaling" bench/scaling.sh "$build" > "$out/scaling.log" ;;
    large)     SIZES=${LARGE_SIZES:-"300000 1000000"} BACKENDS="cholmod gamg" REPEAT=1 STEPS=3 OUT="$out/large" \
                 bench/scaling.sh "$build" > "$out/large.log" ;;
    large-others) SIZES=300000 BACKENDS="hypre icc eigen-cg" REPEAT=1 STEPS=3 OUT="$out/large_others" \
                 bench/scaling.sh "$build" > "$out/large_others.log" ;;
    growth)    PROCS="1 2" OUT="$out/growth" bench/growth.sh "$build" > "$out/growth.md" ;;
    levels)    OUT="$out/vcycle_levels" bench/vcycle_levels.sh "$build" > "$out/vcycle_levels.md" ;;
    analysis)  OUT="$out/analysis_scaling" bench/analysis_scaling.sh "$build" > "$out/analysis_scaling.md" ;;
    explicit)  OUT="$out/explicit_small" bench/explicit_vs_implicit.sh "$build" cases/small "${SCALINGS:-1e19 1e18 1e17}" > "$out/explicit_small.log"
               OUT="$out/explicit_10k" bench/explicit_vs_implicit.sh "$build" cases/nio-ysz "" > "$out/explicit_10k.log" ;;
    strong)    OUT="$out/strong" bench/strong_scaling.sh "$build" > "$out/strong.log" ;;
    weak)      OUT="$out/weak" bench/weak_scaling.sh "$build" > "$out/weak.log" ;;
    *) echo "unknown stage $stage" >&2; exit 2 ;;
  esac
done
python3 bench/render_results.py "$out" bench/RESULTS.md
