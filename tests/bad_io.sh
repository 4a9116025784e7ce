#!/bin/bash
# Bad input beyond the case file and failing writes (issue 7), through the command line: a missing
# case directory, an output folder that cannot be created, truncated / foreign snapshots given to
# `sinter sinter --from` and `sinter reduce`, and a disk that fills up during a snapshot write
# (simulated by a file-size limit: each write past it fails with EFBIG, as on a full disk). Each
# gives its exit code and a message naming the file; earlier outputs stay intact and no temporary
# file is left; a run stopped by the full disk resumes once there is room and ends as an
# uninterrupted run.
#   bad_io.sh SINTER SNAPSHOT_EQUAL SOURCE_DIR TMP_DIR
set -euo pipefail
sinter=$1 equal=$2 src=$3 tmp=$4
rm -rf "$tmp"
mkdir -p "$tmp/case"
cp "$src/cases/small/case.toml" "$tmp/case/case.toml"
fail() { echo "FAIL: $*" >&2; exit 1; }
# expect CODE PATTERN CMD...: runs CMD, checks its exit code and that stderr matches PATTERN.
expect() {
  local code=$1 pattern=$2 rc
  shift 2
  set +e
  "$@" > /dev/null 2> "$tmp/err"
  rc=$?
  set -e
  echo "exit $rc: $(head -c 300 "$tmp/err")"
  [ "$rc" -eq "$code" ] || fail "$*: exit code $rc, expected $code"
  grep -Eq -- "$pattern" "$tmp/err" || fail "$*: message does not match /$pattern/"
}
q=(--quiet --no-figures)

"$sinter" run "$tmp/case" --output "$tmp/ref" "${q[@]}" > /dev/null

expect 2 "case file not found: $tmp/nowhere" "$sinter" run "$tmp/nowhere" "${q[@]}"
touch "$tmp/a_file"
expect 4 "cannot create output folder $tmp/a_file/out" "$sinter" run "$tmp/case" --output "$tmp/a_file/out" "${q[@]}"

# A folder without write permission (as an unprivileged user: root writes anywhere).
mkdir -p "$tmp/locked"
chmod 755 "$tmp/locked"
if [ "$(id -u)" -ne 0 ]; then
  chmod 555 "$tmp/locked"
  expect 4 "cannot create output folder $tmp/locked/out/snapshots: Permission denied" \
    "$sinter" run "$tmp/case" --output "$tmp/locked/out" "${q[@]}"
  chmod 755 "$tmp/locked"
elif command -v runuser > /dev/null && runuser -u nobody -- test -x "$sinter" -a -r "$tmp/case/case.toml" 2> /dev/null; then
  expect 4 "cannot create output folder $tmp/locked/out/snapshots: Permission denied" \
    runuser -u nobody -- "$sinter" run "$tmp/case" --output "$tmp/locked/out" "${q[@]}"
else
  echo "unwritable folder: skipped (root, and user nobody cannot run $sinter)"
fi

# A case whose memory estimate exceeds the limit is refused before anything is written.
expect 5 "needs about 0.0[0-9]+ GB of memory \(500 particles" "$sinter" run "$tmp/case" --output "$tmp/no_memory" --memory-limit 0.01 "${q[@]}"
[ ! -e "$tmp/no_memory" ] || fail "the refused run created its output folder"

# Truncated, foreign and missing snapshots.
head -c 20000 "$tmp/ref/snapshots/001_stop.h5" > "$tmp/truncated.h5"
printf 'not a snapshot\n' > "$tmp/text.h5"
for bad in "$tmp/truncated.h5" "$tmp/text.h5" "$tmp/missing.h5"; do
  expect 2 "$bad" "$sinter" sinter "$tmp/case" --from "$bad" --output "$tmp/out_from" "${q[@]}"
  expect 2 "$bad" "$sinter" reduce "$tmp/case" "$bad" --output "$tmp/out_red" "${q[@]}"
done

# A full disk: snapshots larger than 60 kB cannot be written (the green one, 33 kB, can).
cp -r "$tmp/ref" "$tmp/full"
rm -rf "$tmp"/full/snapshots/00[123]_stop* "$tmp/full/reduction_stop3" "$tmp/full/checkpoint.h5"
cp "$tmp/ref/snapshots/000_green.h5" "$tmp/green_before.h5"
set +e
(trap '' XFSZ; ulimit -f 60; exec "$sinter" run "$tmp/case" --output "$tmp/full" --resume "${q[@]}") > /dev/null 2> "$tmp/err"
rc=$?
set -e
echo "full disk: exit $rc: $(cat "$tmp/err")"
[ "$rc" -eq 4 ] || fail "full disk: exit code $rc, expected 4"
grep -Eq "disk full\?|cannot (write|close|flush|create)" "$tmp/err" || fail "full disk: message"
[ -z "$(find "$tmp/full" -name '*.tmp')" ] || fail "full disk: temporary files left: $(find "$tmp/full" -name '*.tmp')"
"$equal" "$tmp/green_before.h5" "$tmp/full/snapshots/000_green.h5" > /dev/null || fail "full disk: green snapshot changed"
# Room again: the run resumes and ends as the uninterrupted one.
"$sinter" run "$tmp/case" --output "$tmp/full" --resume "${q[@]}" > /dev/null
"$equal" "$tmp/ref/snapshots/003_stop.h5" "$tmp/full/snapshots/003_stop.h5"
echo "bad input and failing writes: every case refused with its message, nothing lost"
