#!/bin/bash
# Determinism across thread counts (issue 7): with [solver] blas_threads fixed (default 2), a run
# gives the same stops bit for bit whatever OPENBLAS_NUM_THREADS says (1 or 2). The check first
# shows it can fail: with blas_threads = 0 (the environment decides) the same two runs differ;
# where they do not (a BLAS that does not thread here), the check would prove nothing and is skipped.
#   blas_threads.sh SINTER SNAPSHOT_EQUAL SOURCE_DIR TMP_DIR
set -euo pipefail
sinter=$1 equal=$2 src=$3 tmp=$4
rm -rf "$tmp"
mkdir -p "$tmp/fixed" "$tmp/free"
# cases/nio-ysz-small (2,000 particles), no reduction.
sed -e 's/^from_stops = .*/from_stops = []/' "$src/cases/nio-ysz-small/case.toml" > "$tmp/fixed/case.toml"
sed -e 's/^\[solver\]/[solver]\nblas_threads = 0/' "$tmp/fixed/case.toml" > "$tmp/free/case.toml"
grep -q '^blas_threads = 0' "$tmp/free/case.toml" || printf '\n[solver]\nblas_threads = 0\n' >> "$tmp/free/case.toml"
run() { OPENBLAS_NUM_THREADS=$2 "$sinter" run "$tmp/$1" --output "$tmp/$1/out$2" --quiet --no-figures > /dev/null; }
same() {
  for f in "$tmp/$1/out1"/snapshots/*_stop.h5; do
    "$equal" "$f" "$tmp/$1/out2/snapshots/$(basename "$f")" > /dev/null || return 1
  done
}
run free 1
run free 2
if same free; then
  echo "OPENBLAS_NUM_THREADS 1 and 2 give identical runs even with blas_threads = 0: this BLAS does not thread here; skipped"
  exit 77
fi
echo "blas_threads = 0: OPENBLAS_NUM_THREADS 1 and 2 differ (as expected)"
run fixed 1
run fixed 2
same fixed || { echo "FAIL: blas_threads = 2: OPENBLAS_NUM_THREADS 1 and 2 give different stops" >&2; exit 1; }
echo "blas_threads = 2: every stop bit-identical for OPENBLAS_NUM_THREADS 1 and 2"
