#!/bin/bash
# Distributed runs (issue 6): cases/small with the PETSc backend on 1, 2 and 3 processes gives the
# same porosity history and the same final state to the solver tolerance; a stop written by the
# 2-process run restarts on 1 and on 3 processes (these reading their parts of it) and reaches the
# same final stop; a resumed run on 2 processes (each reading its part of the last stop) recomputes
# its lost last stop bit for bit; MUMPS, SuperLU_DIST and hypre from PETSc
# options on 2 processes reach the serial last stop; a full disk fails a collective snapshot write
# cleanly and the run resumes once there is room; a numerical failure writes the last good state
# from the ranks' shares; the pore-former bilayer on 3 processes has the serial per-layer history;
# the reduction on 2 and 3 processes (each rank reducing its share of the state) follows the serial
# one; `sinter analyze` on 2 and 3 processes gives the serial metrics; the packing ends in shares
# (no rank holds the whole), and a tiled placement on 3 processes gives the serial green state;
# a serial backend on several processes is refused with a clear error.
#   distributed_run.sh SINTER SNAPSHOT_EQUAL SOURCE_DIR TMP_DIR
set -euo pipefail
sinter=$1 equal=$2 src=$3 tmp=$4
rm -rf "$tmp"
mkdir -p "$tmp/case"
# cases/small (500 particles, stops 0.45, 0.40, 0.35) without its reduction, CG to 1e-12 so that
# the runs differ by little more than round-off.
sed -e 's/^from_stops = \[3\].*/from_stops = []/' "$src/cases/small/case.toml" > "$tmp/case/case.toml"
printf '\n[solver]\nbackend = "petsc"\nrtol = 1e-12\n' >> "$tmp/case/case.toml"
mpi=(mpirun --oversubscribe)
run() {  # run NP OUT [sinter arguments...]
  local np=$1 out=$2
  shift 2
  if [ "$np" -eq 1 ]; then "$sinter" "$@" --output "$out" --quiet --no-figures
  else "${mpi[@]}" -n "$np" "$sinter" "$@" --output "$out" --quiet --no-figures; fi
}
for np in 1 2 3; do run "$np" "$tmp/np$np" run "$tmp/case"; done
# On several processes each rank held its share of the state, and the ghosts were fetched anew as
# the sample shrank (particles cross from one rank's region into another's).
for np in 2 3; do
  grep -Eq "distributed state: [1-9][0-9]* ghost fetches" "$tmp/np$np/log.txt" ||
    { echo "no ghost fetch on $np processes"; exit 1; }
done

# No rank held the whole packing: each placed the whole sample (the case's sequential placement),
# kept and relaxed its own particles, and wrote and analysed its share of the green state.
for np in 2 3; do
  grep -q "holds its share of the green state" "$tmp/np$np/log.txt" ||
    { echo "the packing on $np processes ended in the whole state"; exit 1; }
done
# The tiled placement: each rank places only its own tiles; the green state is the serial one bit
# for bit on 3 processes, and the run reaches the serial last stop.
mkdir -p "$tmp/tiled"
sed -e 's/^\[packing\]/[packing]\nplacement = "tiled"/' "$tmp/case/case.toml" > "$tmp/tiled/case.toml"
grep -q 'placement = "tiled"' "$tmp/tiled/case.toml"
for np in 1 3; do run "$np" "$tmp/tiled/np$np" run "$tmp/tiled"; done
grep -q "each process placed and relaxed its own tiles" "$tmp/tiled/np3/log.txt"
"$equal" "$tmp/tiled/np1/snapshots/000_green.h5" "$tmp/tiled/np3/snapshots/000_green.h5"
"$equal" "$tmp/tiled/np1/snapshots/003_stop.h5" "$tmp/tiled/np3/snapshots/003_stop.h5" 1e-8

# Porosity (column 5) and normalized time (column 3) at every step, against the serial run.
python3 - "$tmp" <<'PY'
import csv, sys
t = sys.argv[1]
def rows(np): return list(csv.DictReader(open(f"{t}/np{np}/history.csv")))
ref = rows(1)
for np in (2, 3):
    r = rows(np)
    assert len(r) == len(ref), f"{np} processes: {len(r)} history rows, serial {len(ref)}"
    de = max(abs(float(a["porosity"]) - float(b["porosity"])) for a, b in zip(r, ref))
    dt = max(abs(float(a["normalized_time"]) - float(b["normalized_time"])) / max(float(b["normalized_time"]), 1e-30)
             for a, b in zip(r, ref))
    print(f"{np} processes: {len(r)} steps, porosity within {de:.2g}, normalized time within {dt:.2g} (relative)")
    assert de < 1e-6 and dt < 1e-5, "history differs from the serial run"
PY
for np in 2 3; do "$equal" "$tmp/np1/snapshots/003_stop.h5" "$tmp/np$np/snapshots/003_stop.h5" 1e-8; done

# Other parallel solvers from PETSc options on 2 processes: a direct solve (MUMPS, SuperLU_DIST: no
# initial guess, no lagging) and CG + BoomerAMG (hypre) reach the serial last stop.
for solver in "-ksp_type preonly -pc_type lu -pc_factor_mat_solver_type mumps" \
              "-ksp_type preonly -pc_type lu -pc_factor_mat_solver_type superlu_dist" \
              "-ksp_type cg -pc_type hypre"; do
  rm -rf "$tmp/solver"
  # shellcheck disable=SC2086
  "${mpi[@]}" -n 2 "$sinter" run "$tmp/case" --output "$tmp/solver" --quiet --no-figures -- $solver
  "$equal" "$tmp/np1/snapshots/003_stop.h5" "$tmp/solver/snapshots/003_stop.h5" 1e-8
done
# The green state written from the ranks' shares is the serial one.
cmp "$tmp/np1/snapshots/000_green.h5" "$tmp/np2/snapshots/000_green.h5" > /dev/null ||
  "$equal" "$tmp/np1/snapshots/000_green.h5" "$tmp/np2/snapshots/000_green.h5"

# A stop written by 2 processes restarts on 1 and on 3 and reaches the same last stop.
for np in 1 3; do
  run "$np" "$tmp/restart$np" sinter "$tmp/case" --from "$tmp/np2/snapshots/001_stop.h5"
  "$equal" "$tmp/np2/snapshots/003_stop.h5" "$tmp/restart$np/snapshots/003_stop.h5" 1e-8
done
# On 3 processes each rank read only its part of the snapshot (its rows, the contacts of its particles).
grep -q "each process reading its part" "$tmp/restart3/log.txt" || { echo "the restart on 3 read the whole snapshot"; exit 1; }

# `run --resume` on 2 processes, after the last stop is lost: the recomputed stop is bit for bit the
# first one. (Measured so on 2 processes; two runs on 3 differ by about 4e-11 R, likely because PETSc adds
# contributions from several other ranks in the order they arrive.)
cp -r "$tmp/np2" "$tmp/resumed"
rm "$tmp/resumed/snapshots/003_stop."*
run 2 "$tmp/resumed" run "$tmp/case" --resume
"$equal" "$tmp/np2/snapshots/003_stop.h5" "$tmp/resumed/snapshots/003_stop.h5"
grep -q "each process reading its part" "$tmp/resumed/log.txt" || { echo "the resumed run read the whole snapshot"; exit 1; }

# The reduction of the last stop (cases/small's [reduction]) on 1 and on 2 processes: the same
# porosity at every increment, the same reduced state to the Newton tolerance.
for np in 1 2 3; do run "$np" "$tmp/reduce$np" reduce "$tmp/case" "$tmp/np1/snapshots/003_stop.h5"; done
python3 - "$tmp" <<'PY'
import csv, sys
t = sys.argv[1]
a = list(csv.DictReader(open(f"{t}/reduce1/history.csv")))
# A bond within the Newton tolerance of its strength may break one increment earlier or later with
# another linear solver: the serial run with `-pc_type jacobi` differs from the default by one bond
# at its last increment, and 3 processes by one bond at increment 8 (porosity 2.8e-4 apart there,
# the same again at the end). 2 processes follow the serial run exactly.
for np, bonds, eps in ((2, 0, 1e-6), (3, 1, 5e-4)):
    b = list(csv.DictReader(open(f"{t}/reduce{np}/history.csv")))
    assert len(a) == len(b) > 2, f"reduction increments: {len(a)} and {len(b)}"
    de = max(abs(float(x["porosity"]) - float(y["porosity"])) for x, y in zip(a, b))
    db = max(abs(int(x["bonds"]) - int(y["bonds"])) for x, y in zip(a, b))
    print(f"reduction on {np} processes: {len(b) - 1} increments, porosity within {de:.2g}, bonds within {db}, "
          f"{b[-1]['contacts_gained']} contacts gained")
    assert de < eps and db <= bonds, "reduction differs from the serial one"
    # Each rank searches its share: the same new contacts and loose particles at every increment, and
    # the same final state.
    for key in ("contacts_gained", "touching_contacts", "loose", "detached_clusters"):
        assert [x[key] for x in a] == [y[key] for y in b], key
    for key in ("porosity", "bonds", "bonds_lost"):
        assert a[-1][key] == b[-1][key], key
    assert int(a[-1]["contacts_gained"]) > 10
PY
for np in 2 3; do
  "$equal" "$tmp/reduce1/snapshots/002_dv0.410.h5" "$tmp/reduce$np/snapshots/002_dv0.410.h5" 1e-6
  # Each rank reduced its share of the state (no rank held the whole), fetching ghosts as it shrank.
  grep -Eq "each process reduced its share, [1-9][0-9]* ghost fetches" "$tmp/reduce$np/log.txt" ||
    { echo "the reduction on $np processes did not work on shares"; exit 1; }
done

# A full disk on 2 processes (each rank limited to 60 kB files; the green snapshot, 33 kB, fits, the
# checkpoint and the stops do not): the collective write fails on every rank with exit code 4 and
# a clear message, leaves no temporary file and the green snapshot as it was (HDF5 1.10.8 deadlocked
# in closing the failed file before it was given up instead); with room again, --resume ends as
# the uninterrupted run.
cp -r "$tmp/np2" "$tmp/full"
rm -rf "$tmp"/full/snapshots/00[123]_stop* "$tmp/full/checkpoint.h5"
cp "$tmp/full/snapshots/000_green.h5" "$tmp/green_before.h5"
set +e
timeout 120 "${mpi[@]}" -n 2 sh -c "trap '' XFSZ; ulimit -f 60; exec '$sinter' run '$tmp/case' --output '$tmp/full' --resume --quiet --no-figures" > /dev/null 2> "$tmp/full_err"
rc=$?
set -e
[ "$rc" -eq 4 ] || { echo "full disk on 2 processes: exit code $rc, expected 4: $(grep -v '^ *$' "$tmp/full_err" | head -5)"; exit 1; }
grep -q "cannot write .*\.tmp (disk full?)" "$tmp/full_err" || { echo "full disk on 2 processes: no clear message"; exit 1; }
[ -z "$(find "$tmp/full" -name '*.tmp')" ] || { echo "full disk: temporary files left"; exit 1; }
"$equal" "$tmp/green_before.h5" "$tmp/full/snapshots/000_green.h5"
run 2 "$tmp/full" run "$tmp/case" --resume
"$equal" "$tmp/np2/snapshots/003_stop.h5" "$tmp/full/snapshots/003_stop.h5"

# The pore-former bilayer (cases/lsm-ysz-pf-small, 2,810 particles after burn-out) on 3 processes:
# the per-layer porosities and the interface at every step, and the stops, are the serial ones.
mkdir -p "$tmp/bilayer"
sed -e 's/^backend = .*//' "$src/cases/lsm-ysz-pf-small/case.toml" > "$tmp/bilayer/case.toml"
printf '\n[solver]\nbackend = "petsc"\nrtol = 1e-12\n' >> "$tmp/bilayer/case.toml"
"$sinter" pack "$tmp/bilayer" --output "$tmp/bilayer/green" --quiet --no-figures
for np in 1 3; do
  run "$np" "$tmp/bilayer/np$np" sinter "$tmp/bilayer" --from "$tmp/bilayer/green/snapshots/000_green.h5"
done
# Each of the 3 ranks read its rows of the green snapshot (no rank held the whole).
grep -q "each process reading its part" "$tmp/bilayer/np3/log.txt" ||
  { echo "sinter --from a green snapshot on 3 processes read it whole"; exit 1; }
python3 - "$tmp/bilayer" <<'PY'
import csv, sys
t = sys.argv[1]
a, b = (list(csv.DictReader(open(f"{t}/np{np}/history.csv"))) for np in (1, 3))
assert len(a) == len(b) > 10, f"bilayer: {len(a)} and {len(b)} history rows"
cols = [k for k in a[0] if k.startswith(("porosity", "interface_"))] + ["contacts", "isolated"]
assert "porosity_active" in cols and "interface_0_m" in cols, cols
d = max(abs(float(x[k]) - float(y[k])) for x, y in zip(a, b) for k in cols)
print(f"bilayer on 3 processes: {len(b)} steps, layer porosities, interface and contacts within {d:.2g}")
assert d < 1e-6, "the bilayer's history differs from the serial run"
PY
"$equal" "$tmp/bilayer/np1/snapshots/001_stop.h5" "$tmp/bilayer/np3/snapshots/001_stop.h5" 1e-8

# A numerical failure on 2 processes (a NaN velocity injected at step 5 on every rank's share): exit
# code 3, and the last good state (step 4) written by the ranks together from their shares.
set +e
SINTER_INJECT_FAULT=nan-velocity@5 "${mpi[@]}" -x SINTER_INJECT_FAULT -n 2 "$sinter" run "$tmp/case" \
  --output "$tmp/fault" --quiet --no-figures > /dev/null 2> "$tmp/fault_err"
rc=$?
set -e
[ "$rc" -eq 3 ] || { echo "numerical failure on 2 processes: exit code $rc, expected 3"; exit 1; }
grep -q "velocity of particle" "$tmp/fault_err" || { echo "numerical failure on 2 processes: no clear message"; exit 1; }
"$equal" "$tmp/fault/snapshots/failed_last_good.h5" "$tmp/fault/snapshots/failed_last_good.h5" | grep -q "step 4," ||
  { echo "numerical failure on 2 processes: no last good state of step 4"; exit 1; }

# Only rank 0 writes: one log header, one history.
[ "$(grep -c '^sinter small' "$tmp/np2/log.txt")" -eq 1 ] || { echo "log.txt written by more than one rank"; exit 1; }

# A serial backend on several processes: exit code 2 and a message naming the fix.
set +e
msg=$("${mpi[@]}" -n 2 "$sinter" run "$src/cases/small" --backend cholmod --output "$tmp/refused" --quiet 2>&1)
rc=$?
set -e
echo "$msg" | grep -q 'needs --backend petsc' || { echo "no clear error for cholmod on 2 processes: $msg"; exit 1; }
[ "$rc" -eq 2 ] || { echo "exit code $rc for cholmod on 2 processes (expected 2)"; exit 1; }
# The runs' own analyses measured each stop's state in memory (each rank its share): their records
# are those `sinter analyze` on as many processes makes of the snapshots written, digit for digit.
for np in 2 3; do
  cp "$tmp/np$np/analysis.csv" "$tmp/analysis_run_np$np.csv"
  "${mpi[@]}" -n "$np" "$sinter" analyze "$tmp/np$np" --case "$tmp/case" --quiet --no-figures
  python3 - "$tmp/analysis_run_np$np.csv" "$tmp/np$np/analysis.csv" <<'PY'
import csv, sys
a, b = (list(csv.DictReader(open(p))) for p in sys.argv[1:3])
assert len(a) == len(b) == 4, f"{len(a)} and {len(b)} records"
for x, y in zip(a, b):
    for k in x:
        assert x[k] == y[k], f"{x['snapshot']} {k}: in memory {x[k]}, from the snapshot {y[k]}"
PY
done
# `sinter analyze` under mpirun: the metrics measured by 2 and 3 processes (on shares of the green
# and sintered states) equal the serial run's records (written as the run went) on the same
# snapshots, to the 9 digits written; rank 0 alone writes.
cp "$tmp/np1/analysis.csv" "$tmp/analysis_serial.csv"
cp "$tmp/np1/snapshots/003_stop.section.csv" "$tmp/section_serial.csv"
for np in 2 3; do
  "${mpi[@]}" -n "$np" "$sinter" analyze "$tmp/np1" --case "$tmp/case" --quiet --no-figures
  # Each rank analysed its share of the sintered states (no rank held the whole); the section's
  # disks, gathered on rank 0, are the serial ones.
  cmp "$tmp/section_serial.csv" "$tmp/np1/snapshots/003_stop.section.csv"
  python3 - "$tmp/analysis_serial.csv" "$tmp/np1/analysis.csv" "$np" <<'PY'
import csv, math, sys
a, b = (list(csv.DictReader(open(p))) for p in sys.argv[1:3])
assert len(a) == len(b) == 4, f"{len(a)} and {len(b)} records"
worst = 0.0
for x, y in zip(a, b):
    assert x.keys() == y.keys()
    for k in x:
        if k.startswith("t_") or "time_s" in k or k == "analysis_s":
            continue  # wall times
        try:
            u, v = float(x[k]), float(y[k])
        except ValueError:
            assert x[k] == y[k], f"{k}: {x[k]} vs {y[k]}"
            continue
        if math.isnan(u) and math.isnan(v):
            continue
        d = abs(u - v) / max(abs(u), 1e-300)
        worst = max(worst, d)
        assert d < 2e-8, f"{k}: serial {u}, {sys.argv[3]} processes {v}"
print(f"analyze on {sys.argv[3]} processes: {len(b)} records, every metric within {worst:.2g} (relative) of serial")
PY
done
# The voxel image of a stop analysed on shares (the particles gathered on rank 0) is the serial one.
mkdir -p "$tmp/image"
cp "$tmp/np1/snapshots/003_stop.h5" "$tmp/image/stop.h5"
"$sinter" analyze "$tmp/image/stop.h5" --image --image-format raw --quiet --no-figures
mv "$tmp/image/stop.labels.raw" "$tmp/image/serial.raw"
"${mpi[@]}" -n 2 "$sinter" analyze "$tmp/image/stop.h5" --image --image-format raw --quiet --no-figures
cmp "$tmp/image/serial.raw" "$tmp/image/stop.labels.raw"
echo "distributed runs agree"
