#!/bin/bash
# An output folder belongs to one run: a second `sinter run` into a finished run's folder is refused
# (exit 2, naming --resume and --overwrite) and leaves every file as it was; --overwrite replaces the
# old results, stale files and reduction folders included; a run while another holds the folder's
# lock is refused with the holder's pid; --resume and --overwrite exclude each other.
#   folder_rules.sh SINTER SOURCE_DIR TMP_DIR
set -euo pipefail
sinter=$1 src=$2 tmp=$3
rm -rf "$tmp"
mkdir -p "$tmp"
run() { "$sinter" run "$src/cases/small" --output "$tmp/out" --quiet --no-figures "$@"; }
digest() { (cd "$tmp/out" && find . -type f ! -name .sinter.lock -print0 | sort -z | xargs -0 sha256sum); }
expect_refusal() {  # expect_refusal TEXT COMMAND...: exit 2 and TEXT on stderr
  local text=$1; shift
  set +e; "$@" > "$tmp/stdout" 2> "$tmp/stderr"; local rc=$?; set -e
  [ "$rc" -eq 2 ] || { echo "expected exit 2, got $rc: $*"; cat "$tmp/stderr"; exit 1; }
  grep -qF -- "$text" "$tmp/stderr" || { echo "expected '$text' in:"; cat "$tmp/stderr"; exit 1; }
}

run
digest > "$tmp/before"
expect_refusal "holds the results of another run" run
grep -qF -- "--resume" "$tmp/stderr" && grep -qF -- "--overwrite" "$tmp/stderr"
digest > "$tmp/after"
diff "$tmp/before" "$tmp/after" || { echo "a refused run changed the folder"; exit 1; }
echo "rerun refused, folder unchanged"

touch "$tmp/out/stale.json"
mkdir -p "$tmp/out/reduction_stop9" && touch "$tmp/out/reduction_stop9/history.csv"
run --overwrite
[ ! -e "$tmp/out/stale.json" ] && [ ! -e "$tmp/out/reduction_stop9" ] && [ ! -e "$tmp/out/previous-run" ] \
  || { echo "--overwrite left old results behind"; ls -la "$tmp/out"; exit 1; }
[ -f "$tmp/out/snapshots/000_green.h5" ] && [ -f "$tmp/out/history.csv" ]
echo "--overwrite replaced the old run"

# A holder of the lock (as a running sinter would be): the run is refused with the pid it wrote.
echo 424242 > "$tmp/out/.sinter.lock"
flock -x "$tmp/out/.sinter.lock" sleep 4 &
holder=$!
sleep 0.5
expect_refusal "in use by another sinter run (pid 424242)" run --resume
wait "$holder"
echo "locked folder refused with the holder's pid"

expect_refusal "excludes" run --resume --overwrite
echo "--resume and --overwrite exclude each other"
