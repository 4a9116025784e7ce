#!/usr/bin/env bash
# Benchmark: two binaries on one case, alternating (old, new, old, new, ...) so that both see the
# same spells of the machine. Reports each run's sintering time (the log's "sintering done" line)
# and wall time of the whole run (packing, sintering, stop analyses), then the medians.
#   bench/side_by_side.sh OLD_BINARY NEW_BINARY [CASE_DIR] [ROUNDS]
# Defaults: CASE_DIR cases/nio-ysz, ROUNDS 3. Figures are not drawn (--no-figures).
set -euo pipefail
old=$(realpath "$1"); new=$(realpath "$2")
case_dir=${3:-cases/nio-ysz}
rounds=${4:-3}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for r in $(seq "$rounds"); do
  for which in old new; do
    bin=$old; [ "$which" = new ] && bin=$new
    out="$tmp/$which-$r"
    start=$(date +%s%N)
    "$bin" run "$case_dir" --output "$out" --quiet --no-figures
    end=$(date +%s%N)
    sint=$(sed -n 's/^sintering done: .* in \([0-9.]*\) s.*/\1/p' "$out/log.txt")
    printf '%s %s %s %s\n' "$which" "$r" "$sint" "$(( (end - start) / 1000000 ))" | tee -a "$tmp/times"
    rm -rf "$out"
  done
done
python3 - "$tmp/times" "$old" "$new" "$case_dir" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
for which, path in (("old", sys.argv[2]), ("new", sys.argv[3])):
    s = [float(r[2]) for r in rows if r[0] == which]
    w = [float(r[3]) / 1000 for r in rows if r[0] == which]  # ms -> s
    print(f"{which}: {path}: sintering median {statistics.median(s):.2f} s (runs {', '.join(f'{x:.2f}' for x in s)}), "
          f"whole run median {statistics.median(w):.2f} s")
print(f"case {sys.argv[4]}")
PY
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
