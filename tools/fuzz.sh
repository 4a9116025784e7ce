#!/bin/bash
# Fuzzes the case-file reader and the snapshot reader with libFuzzer (ASan + UBSan), each for a
# bounded time, and reports executions and findings.
#   tools/fuzz.sh [SECONDS_PER_TARGET (300)] [BUILD_DIR (build-fuzz)]
# Builds BUILD_DIR with clang (-DSINTER_FUZZ=ON; installs clang with apt-get if it is missing). Seed
# corpora: every cases/*/case.toml, and a green and a sintered snapshot of a 100-particle case.
# Corpora grow in BUILD_DIR/corpus/TARGET (kept between runs); crashes go to fuzz/findings/TARGET/.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-300}
build=${2:-$here/build-fuzz}
if ! command -v clang++ > /dev/null; then
  apt-get update && apt-get install -y clang
fi
if [ ! -f "$build/build.ninja" ]; then
  CC=clang CXX=clang++ cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSINTER_FUZZ=ON \
    -DSINTER_TESTS=OFF
fi
cmake --build "$build" --target fuzz_case_file fuzz_snapshot sinter
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 ASAN_OPTIONS=detect_leaks=0:allocator_may_return_null=1  # a failed malloc returns NULL, as in production

seed=$build/seed
if [ ! -d "$seed/fuzz_snapshot" ]; then
  mkdir -p "$seed/fuzz_case_file" "$seed/fuzz_snapshot" "$seed/case"
  for c in "$here"/cases/*/case.toml; do cp "$c" "$seed/fuzz_case_file/$(basename "$(dirname "$c")").toml"; done
  sed -e 's/^particles = 500.*/particles = 100/' -e 's/^lateral_size = 2.5e-6.*/lateral_size = 1.6e-6/' \
      -e 's/^from_stops = \[3\].*/from_stops = []/' -e 's/^stops = .*/stops = [0.45]/' \
      "$here/cases/small/case.toml" > "$seed/case/case.toml"
  "$build/sinter" run "$seed/case" --output "$seed/out" --quiet --no-figures
  cp "$seed/out/snapshots/000_green.h5" "$seed/out/snapshots/001_stop.h5" "$seed/fuzz_snapshot/"
fi

for target in fuzz_case_file fuzz_snapshot; do
  corpus=$build/corpus/$target
  findings=$here/fuzz/findings/$target
  mkdir -p "$corpus" "$findings"
  echo "== $target: $seconds s"
  # -max_len: snapshots of the seed size (tens of kB) must fit; HDF5 prints its error stacks to stderr.
  "$build/$target" "$corpus" "$seed/$target" -max_total_time="$seconds" -max_len=65536 -timeout=20 \
    -rss_limit_mb=4096 -artifact_prefix="$findings/" -print_final_stats=1 2> "$build/$target.log" || true
  grep -E "^(stat::number_of_executed_units|stat::peak_rss_mb|Done)" "$build/$target.log" || tail -5 "$build/$target.log"
  ls "$findings" | sed 's/^/  finding: /' || true
done
