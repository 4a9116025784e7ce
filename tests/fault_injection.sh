#!/bin/bash
# Fault-injection check (issue 7) through the command line: each numerical fault, triggered on
# purpose with the test-only SINTER_INJECT_FAULT=KIND@STEP, stops the run with exit code 3 and a
# report naming the step and the particle or contact, saves the last good state (equal bit for bit
# to the checkpoint of the step before), keeps the earlier outputs, and `run --resume` then finishes
# the run as if nothing had happened.
#   fault_injection.sh SINTER SNAPSHOT_EQUAL SOURCE_DIR TMP_DIR
set -euo pipefail
sinter=$1 equal=$2 src=$3 tmp=$4
rm -rf "$tmp"
mkdir -p "$tmp/case"
# cases/small (500 particles) with a checkpoint every 4 steps.
cp "$src/cases/small/case.toml" "$tmp/case/case.toml"
printf '\n[output]\ncheckpoint_steps = 4\n' >> "$tmp/case/case.toml"
run() { "$sinter" run "$tmp/case" --output "$1" --quiet --no-figures "${@:2}"; }
fail() { echo "FAIL: $*" >&2; exit 1; }

run "$tmp/ref" > /dev/null
for fault in nan-velocity singular negative-bond leave-domain; do
  out=$tmp/$fault
  set +e
  SINTER_INJECT_FAULT=$fault@5 run "$out" 2> "$out.err" > /dev/null
  rc=$?
  set -e
  msg=$(cat "$out.err")
  echo "$fault: exit $rc: $msg"
  [ "$rc" -eq 3 ] || fail "$fault: exit code $rc, expected 3"
  case $fault in
    nan-velocity) pattern='step 5: the velocity of particle [0-9]+ \(index [0-9]+, [xyz]\) is nan' ;;
    singular) pattern='step 5: singular system: nothing holds particle [0-9]+' ;;
    negative-bond) pattern='step 5: contact [0-9]+ between particle [0-9]+ and particle [0-9]+ has a bond radius squared of -' ;;
    leave-domain) pattern='step 5: particle [0-9]+ \(index [0-9]+, radius .* m\) left the domain: centre' ;;
  esac
  grep -Eq "$pattern" "$out.err" || fail "$fault: report does not match /$pattern/"
  grep -q "last good state saved to .*failed_last_good.h5" "$out/log.txt" || fail "$fault: no last-good line in the log"
  # The last good state is the state after step 4, as the checkpoint written there holds it.
  "$equal" "$out/snapshots/failed_last_good.h5" "$out/checkpoint.h5" > /dev/null ||
    fail "$fault: the saved state differs from the checkpoint of step 4"
  "$equal" "$out/snapshots/000_green.h5" "$tmp/ref/snapshots/000_green.h5" > /dev/null || fail "$fault: green snapshot lost"
  [ "$(tail -n 1 "$out/history.csv" | cut -d, -f1)" = 4 ] || fail "$fault: history does not end at step 4"
done
# Nothing lost: resuming the failed run (no fault now) ends as the uninterrupted run.
run "$tmp/nan-velocity" --resume > /dev/null
"$equal" "$tmp/ref/snapshots/003_stop.h5" "$tmp/nan-velocity/snapshots/003_stop.h5"
cmp <(cut -d, -f1-17 "$tmp/ref/history.csv") <(cut -d, -f1-17 "$tmp/nan-velocity/history.csv")
# Reduction: the fault in increment 3 keeps the equilibrium after increment 2 (and the stops).
set +e
SINTER_INJECT_FAULT=nan-velocity@3 "$sinter" reduce "$tmp/case" "$tmp/ref/snapshots/003_stop.h5" \
  --output "$tmp/red" --quiet --no-figures 2> "$tmp/red.err" > /dev/null
rc=$?
set -e
echo "reduction: exit $rc: $(cat "$tmp/red.err")"
[ "$rc" -eq 3 ] || fail "reduction: exit code $rc, expected 3"
grep -Eq 'reduction increment 3: the Newton displacement of particle [0-9]+ .* is nan' "$tmp/red.err" ||
  fail "reduction: report"
[ -f "$tmp/red/snapshots/failed_last_good.h5" ] || fail "reduction: no last good state"
# A malformed hook is bad input (exit 2), not a silent no-op.
set +e
SINTER_INJECT_FAULT=nan@x run "$tmp/bad" 2> /dev/null
rc=$?
set -e
[ "$rc" -eq 2 ] || fail "malformed SINTER_INJECT_FAULT: exit code $rc, expected 2"
echo "fault injection: every fault reported, last good states saved, resumed run identical"
