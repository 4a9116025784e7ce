#!/bin/bash
# Kill-and-resume check (issue 7): a run killed with SIGKILL at random moments and resumed after each
# kill ends with the same final snapshot, bit for bit, and the same history as an uninterrupted run.
#   kill_resume.sh SINTER SNAPSHOT_EQUAL SOURCE_DIR TMP_DIR [TRIALS]    (KILL_SEED=N: other moments)
set -euo pipefail
sinter=$1 equal=$2 src=$3 tmp=$4 trials=${5:-6}
RANDOM=${KILL_SEED:-2026}
rm -rf "$tmp"
mkdir -p "$tmp/case"
# cases/small with 1,500 particles, a checkpoint every 3 steps, no reduction.
sed -e 's/^particles = 500.*/particles = 1500/' -e 's/^lateral_size = 2.5e-6.*/lateral_size = 3.6e-6/' \
    -e 's/^from_stops = \[3\].*/from_stops = []/' "$src/cases/small/case.toml" > "$tmp/case/case.toml"
printf '\n[output]\ncheckpoint_steps = 3\n' >> "$tmp/case/case.toml"
run() { "$sinter" run "$tmp/case" --output "$1" --quiet --no-figures "${@:2}"; }
rows() { if [ -f "$1/history.csv" ]; then wc -l < "$1/history.csv"; else echo 0; fi; }

run "$tmp/a"
killed=0
for t in $(seq 1 "$trials"); do
  flag=()
  [ "$t" -gt 1 ] && flag=(--resume)
  before=$(rows "$tmp/b")
  extra=$((1 + RANDOM % 6))
  delay=$((RANDOM % 200))
  "$sinter" run "$tmp/case" --output "$tmp/b" --quiet --no-figures "${flag[@]}" > /dev/null 2>&1 &
  pid=$!  # the sinter process itself (not a subshell), so SIGKILL stops the run
  if [ "$t" -eq 1 ]; then
    sleep "0.$(printf %03d $((50 + delay)))"  # the first kill by time alone (packing or early sintering)
  else  # later ones once the run has gone `extra` steps past where the last one was killed
    while kill -0 "$pid" 2> /dev/null && [ "$(rows "$tmp/b")" -lt $((before + extra)) ]; do sleep 0.01; done
    sleep "0.$(printf %03d $delay)"
  fi
  if kill -9 "$pid" 2> /dev/null; then
    killed=$((killed + 1))
    echo "trial $t: SIGKILL at $(rows "$tmp/b") history lines (waited for +$extra steps, then $delay ms)"
  else
    echo "trial $t: the run had ended"
  fi
  wait "$pid" 2> /dev/null || true
done
run "$tmp/b" --resume
echo "$killed runs killed; resumed from a checkpoint $(grep -c 'resuming from .*checkpoint.h5' "$tmp/b/log.txt" || true) times"
test "$killed" -ge 5
grep -q 'resuming from .*checkpoint.h5' "$tmp/b/log.txt"
"$equal" "$tmp/a/snapshots/003_stop.h5" "$tmp/b/snapshots/003_stop.h5"
# The same history, step by step (all but the timing columns).
cmp <(cut -d, -f1-17 "$tmp/a/history.csv") <(cut -d, -f1-17 "$tmp/b/history.csv")
echo "kill/resume: final snapshot and history identical"
