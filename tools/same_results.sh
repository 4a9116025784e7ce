#!/usr/bin/env bash
# Proves a refactor by its results: runs the small reference cases with a binary, then compares
# every number of every CSV they write (history, analysis series, per-stop tables, reduction)
# with those of another binary's runs, to a relative tolerance (default 1e-9). Wall-clock columns
# (t_*_s) are left out; time_s is the physical time and is compared.
#
#   tools/same_results.sh run BINARY OUTDIR            runs the cases with BINARY into OUTDIR/CASE
#   tools/same_results.sh compare OLDDIR NEWDIR [TOL]  compares two such folders; exit 1 on a difference
#
# Environment: CASES (default: cases/small and the five cases/*-small), JOBS (cases run at once, default 1).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
mode=${1:-}
cases=${CASES:-"small nio-ysz-small nio-ysz-35-small nio-ysz-pf-small nio-ysz-pf-35-small lsm-ysz-pf-small"}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
case "$mode" in
  run)
    bin=$(realpath "$2"); out=$3
    mkdir -p "$out"
    for c in $cases; do
      echo "$c"
      ( rm -rf "$out/$c"; "$bin" run "$here/cases/$c" --output "$out/$c" --quiet --no-figures > "$out/$c.stdout" 2>&1 \
          || { echo "$c failed (exit $?), see $out/$c.stdout"; exit 1; } ) &
      while [ "$(jobs -rp | wc -l)" -ge "${JOBS:-1}" ]; do wait -n; done
    done
    wait
    ;;
  compare)
    old=$2; new=$3; tol=${4:-1e-9}
    python3 - "$old" "$new" "$tol" $cases <<'EOF'
import csv, glob, math, os, sys
old, new, tol = sys.argv[1], sys.argv[2], float(sys.argv[3])
# Wall-clock and machine-dependent columns: not results.
def timing(col):
    return col.startswith("t_") and col.endswith("_s") or any(w in col for w in ("wall", "seconds", "rss", "memory"))
bad = 0
compared = 0
for case in sys.argv[4:]:
    files = sorted(os.path.relpath(f, os.path.join(old, case))
                   for f in glob.glob(os.path.join(old, case, "**", "*.csv"), recursive=True))
    if not files:
        print(f"{case}: no CSV in {old}/{case}"); bad += 1
    for rel in files:
        a_path, b_path = os.path.join(old, case, rel), os.path.join(new, case, rel)
        if not os.path.exists(b_path):
            print(f"{case}/{rel}: missing in {new}"); bad += 1; continue
        a, b = list(csv.DictReader(open(a_path))), list(csv.DictReader(open(b_path)))
        if len(a) != len(b):
            print(f"{case}/{rel}: {len(a)} rows against {len(b)}"); bad += 1; continue
        worst = (0.0, "")
        for k, (ra, rb) in enumerate(zip(a, b)):
            for col, va in ra.items():
                if col is None or timing(col):
                    continue
                vb = rb.get(col)
                if vb is None:
                    print(f"{case}/{rel}: column {col} missing"); bad += 1; break
                try:
                    x, y = float(va), float(vb)
                except (TypeError, ValueError):
                    if va != vb and not col.endswith("file"):
                        print(f"{case}/{rel} row {k} {col}: {va!r} against {vb!r}"); bad += 1
                    continue
                compared += 1
                if math.isnan(x) and math.isnan(y):
                    continue
                d = abs(x - y) / max(abs(x), abs(y), 1e-300) if x != y else 0.0
                if d > worst[0]:
                    worst = (d, f"row {k} {col}: {x!r} against {y!r}")
        status = "differs" if worst[0] > tol else "same"
        if worst[0] > tol:
            bad += 1
        print(f"{case}/{rel}: {status} (largest relative difference {worst[0]:.3g}{', ' + worst[1] if worst[1] else ''})")
print(f"{compared} numbers compared, {bad} differences above {tol:g}")
sys.exit(1 if bad else 0)
EOF
    ;;
  *) echo "usage: tools/same_results.sh run BINARY OUTDIR | compare OLDDIR NEWDIR [TOL]" >&2; exit 2;;
esac
