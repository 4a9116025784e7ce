#!/usr/bin/env bash
# Benchmark: the reference case cases/nio-ysz from green packing through eps 0.5 -> 0.25 with the
# default backend. Reports wall time of packing and sintering, steps, solver totals and peak memory.
# Usage: bench/sinter_reference.sh [BUILD_DIR] [CASE_DIR]    (Release build expected)
set -euo pipefail
build=${1:-build}
case_dir=${2:-cases/nio-ysz}
out=$(mktemp -d)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
/usr/bin/time -v "$build/sinter" run "$case_dir" --output "$out" -q 2> "$out/time.txt"
grep -E "packing:|sintering done|stop [0-9]" "$out/log.txt"
python3 - "$out/history.csv" <<'PY'
import csv, sys
r = list(csv.DictReader(open(sys.argv[1])))
tot = lambda k: sum(float(x[k]) for x in r)
print(f"steps {len(r)-1}, solves {tot('solves'):.0f}, CG iterations {tot('iterations'):.0f}, "
      f"factorizations {tot('factorizations'):.0f}")
print(f"wall: contacts {tot('t_contacts_s'):.1f} s, assembly {tot('t_assembly_s'):.1f} s, "
      f"solve {tot('t_solve_s'):.1f} s, porosity {tot('t_porosity_s'):.1f} s")
PY
grep -E "Elapsed|Maximum resident" "$out/time.txt"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); commit $(git rev-parse --short HEAD 2>/dev/null || echo '?')"
rm -rf "$out"
