#!/usr/bin/env bash
# End-to-end check of the command line: `sinter run` analyses every stop and collects analysis.csv;
# `sinter reduce` and [reduction] from_stops reduce a stop; `sinter analyze` redoes a run folder and one snapshot (with a voxel image); bad flags exit with 2.
set -euo pipefail
sinter=$1 src=$2 tmp=$3
rm -rf "$tmp" && mkdir -p "$tmp"
"$sinter" run "$src/cases/small" --output "$tmp/run" --quiet --no-figures
test "$(wc -l < "$tmp/run/analysis.csv")" -eq 5   # header + green + 3 stops
# Reduction from stop 3 ([reduction] from_stops): 8 increments + the record at 0.25, row 0 before.
red="$tmp/run/reduction_stop3"
test "$(wc -l < "$red/history.csv")" -eq 11
test -s "$red/snapshots/001_dv0.250.h5" && test -s "$red/snapshots/002_dv0.410.h5"
test "$(wc -l < "$red/analysis.csv")" -eq 3
grep -q "reduction done" "$tmp/run/log.txt"
# The porosity rises with the volume loss and stays below E8's no-shrinkage estimate.
awk -F, 'NR == 2 { e0 = $4 } NR == 11 { exit !($4 > e0 + 0.05 && $4 <= $5 + 1e-3) }' "$red/history.csv"
# `sinter reduce` on a snapshot gives the same final row.
"$sinter" reduce "$src/cases/small" "$tmp/run/snapshots/003_stop.h5" --output "$tmp/red" --quiet --no-figures
cmp <(tail -1 "$red/history.csv" | cut -d, -f1-21) <(tail -1 "$tmp/red/history.csv" | cut -d, -f1-21)
"$sinter" analyze "$tmp/run" --no-figures --quiet --voxels 12
test "$(wc -l < "$tmp/run/analysis.csv")" -eq 5
"$sinter" analyze "$tmp/run/snapshots/003_stop.h5" --no-figures --image --image-voxels 8 --image-format raw \
  --section x=0.3 > "$tmp/out.txt"
grep -q "voxel image" "$tmp/out.txt"
grep -q "^# section x = " "$tmp/run/snapshots/003_stop.section.csv"
test -s "$tmp/run/snapshots/003_stop.labels.raw" && test -s "$tmp/run/snapshots/003_stop.labels.mhd"
test ! -e "$tmp/run/snapshots/003_stop.labels.h5"
# Voxel images beside the snapshots must not be taken for snapshots by resume or analyze.
"$sinter" run "$src/cases/small" --output "$tmp/run" --resume --quiet --no-figures
set +e
"$sinter" analyze "$tmp/run" --section q=2 --quiet; rc=$?
set -e
test $rc -eq 2
# A stop below the densest state the sample reaches is refused once the porosity rises again (exit 2),
# and the stops reached are kept.
mkdir -p "$tmp/floor"
sed 's/^stops = \[.*\]/stops = [0.45, 0.02]/; /^\[reduction\]/,/^$/d' "$src/cases/small/case.toml" > "$tmp/floor/case.toml"
set +e
"$sinter" run "$tmp/floor" --output "$tmp/floor/out" --quiet --no-figures 2> "$tmp/floor/err.txt"; rc=$?
set -e
test $rc -eq 2
grep -q "stop 2 (porosity 0.02) cannot be reached: the porosity passed its minimum" "$tmp/floor/err.txt"
test -s "$tmp/floor/out/snapshots/001_stop.h5"
echo "cli analyze: ok"
