#!/usr/bin/env bash
# End-to-end check of the command line: `sinter run` analyses every stop and collects analysis.csv;
# `sinter analyze` redoes a run folder and one snapshot (with a voxel image); bad flags exit with 2.
set -euo pipefail
sinter=$1 src=$2 tmp=$3
rm -rf "$tmp" && mkdir -p "$tmp"
"$sinter" run "$src/cases/small" --output "$tmp/run" --quiet --no-figures
test "$(wc -l < "$tmp/run/analysis.csv")" -eq 5   # header + green + 3 stops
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
echo "cli analyze: ok"
