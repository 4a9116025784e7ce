#!/usr/bin/env bash
# End-to-end check of the command line: `sinter run` analyses every stop and collects analysis.csv;
# `sinter reduce` and [reduction] from_stops reduce a stop; `sinter analyze` redoes a run folder and one snapshot (with a voxel image); bad flags, bad
# numbers and PETSc options the backend does not read exit with 2; warnings reach stderr and the log.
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
# Every numeric flag is checked: a refused value exits with 2 and names the flag.
snap="$tmp/run/snapshots/003_stop.h5"
for flag in "--voxels 0" "--voxels 1" "--margin -1" "--slab nan" "--slab 0" "--image-voxels inf" "--voxels 12x"; do
  set +e
  # shellcheck disable=SC2086
  "$sinter" analyze "$snap" --quiet --no-figures $flag 2> "$tmp/flag.txt"; rc=$?
  set -e
  test $rc -eq 2 || { echo "analyze $flag: exit $rc, expected 2"; exit 1; }
  grep -q -- "${flag%% *}" "$tmp/flag.txt" || { echo "analyze $flag: message does not name the flag"; cat "$tmp/flag.txt"; exit 1; }
done
set +e
"$sinter" analyze "$snap" --quiet --section z=0.5x 2> "$tmp/flag.txt"; rc=$?
set -e
test $rc -eq 2 && grep -q -- '--section: "0.5x" is not a number' "$tmp/flag.txt"
set +e
"$sinter" run "$src/cases/small" --output "$tmp/never" --memory-limit nan 2> "$tmp/flag.txt"; rc=$?
set -e
test $rc -eq 2 && grep -q -- "--memory-limit" "$tmp/flag.txt"
# PETSc options with a backend that reads none (cases/small: cholmod) are refused before any file is made.
set +e
"$sinter" run "$src/cases/small" --output "$tmp/never" --quiet -- -ksp_type cg 2> "$tmp/flag.txt"; rc=$?
set -e
test $rc -eq 2 && grep -q "are read only by the backends petsc; the backend is cholmod" "$tmp/flag.txt"
test ! -e "$tmp/never"
# A box narrower than 3 diameters is refused when the case is loaded, naming file, line and key, and
# the former run's outputs stay.
mkdir -p "$tmp/narrow"
sed 's/^lateral_size = .*/lateral_size = 1e-6/' "$src/cases/small/case.toml" > "$tmp/narrow/case.toml"
set +e
"$sinter" run "$tmp/narrow" --output "$tmp/run" --quiet --no-figures 2> "$tmp/narrow/err.txt"; rc=$?
set -e
test $rc -eq 2
grep -Eq "case.toml:[0-9]+: key 'box.lateral_size': the box must be at least 3 largest-particle diameters wide" "$tmp/narrow/err.txt"
test -s "$tmp/run/snapshots/003_stop.h5"
# The log gives each species' count and achieved volume fraction beside the requested one.
grep -Eq '^.*layer "layer", species "NiO": [0-9]+ particles, volume fraction 0\.[0-9]{4} \(requested 0\.[0-9]{4}\)' "$tmp/run/log.txt"
# A plausibility warning (5000 K) goes to stderr and the log, and the run goes on.
mkdir -p "$tmp/hot"
sed 's/^\[sintering\]$/[sintering]\ntemperature = 5000.0/' "$src/cases/small/case.toml" > "$tmp/hot/case.toml"
"$sinter" pack "$tmp/hot" --output "$tmp/hot/out" --quiet --no-figures 2> "$tmp/hot/err.txt"
grep -Eq "case.toml:[0-9]+: key 'sintering.temperature': warning: 5000 K is outside 300 – 2500 K" "$tmp/hot/err.txt"
grep -q "key 'sintering.temperature': warning: 5000 K" "$tmp/hot/out/log.txt"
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
