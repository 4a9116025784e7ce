#!/bin/bash
# Provenance of the outputs: `sinter --version` prints the CMake project version and the git commit
# of the source tree; a log.txt begins with version, commit, command line, case file and hash
# (FNV-1a of case.toml, computed here independently), backend and PETSc options, and ends with the
# warnings that went to stderr.
#   provenance.sh SINTER SOURCE_DIR TMP_DIR VERSION
set -euo pipefail
sinter=$1 src=$2 tmp=$3 version=$4
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$tmp"
mkdir -p "$tmp/case"
cp "$src/cases/small/case.toml" "$tmp/case/case.toml"

# The commit is the one built: a commit of this repository (HEAD unless commits came after the
# build), or "unknown" outside a git checkout.
out=$("$sinter" --version)
echo "--version: $out"
re="^sinter ${version//./\\.} \\(commit (([0-9a-f]{12})(-dirty)?|unknown)\\)\$"
[[ "$out" =~ $re ]] || fail "--version printed \"$out\", expected /$re/"
commit=${BASH_REMATCH[2]}
if command -v git > /dev/null && git -C "$src" rev-parse HEAD > /dev/null 2>&1; then
  [ -n "$commit" ] && git -C "$src" cat-file -e "$commit^{commit}" 2> /dev/null ||
    fail "--version names commit \"${commit:-unknown}\", not a commit of $src"
else
  [ -z "$commit" ] || fail "--version names commit $commit outside a git checkout"
fi

# A packing whose case has an implausible temperature: one warning, on stderr and at the log's end.
sed -i 's/^\[sintering\]$/[sintering]\ntemperature = 5000.0/' "$tmp/case/case.toml"
line=$(grep -n '^temperature = 5000.0' "$tmp/case/case.toml" | cut -d: -f1)
[ -n "$line" ] || fail "could not add the temperature to the case"
export PETSC_OPTIONS="-no_signal_handler"
"$sinter" pack "$tmp/case" --output "$tmp/out" --quiet --no-figures --backend cholmod > /dev/null 2> "$tmp/err"
warning="$tmp/case/case.toml:$line: key 'sintering.temperature': warning: 5000 K is outside 300 – 2500 K, the range of furnaces (a temperature in °C?)"
grep -qxF "$warning" "$tmp/err" || fail "stderr: $(cat "$tmp/err")"
hash=$(python3 -c '
import sys
h = 1469598103934665603
for c in open(sys.argv[1], "rb").read():
    h = ((h ^ c) * 1099511628211) % 2**64
print("%016x" % h)' "$tmp/case/case.toml")
log="$tmp/out/log.txt"
expected=("$out"
  "command line: $sinter pack $tmp/case --output $tmp/out --quiet --no-figures --backend cholmod"
  "case: $tmp/case/case.toml (hash $hash)"
  "backend: cholmod"
  "petsc options: command line [], PETSC_OPTIONS [-no_signal_handler], case file []")
for k in "${!expected[@]}"; do
  got=$(sed -n "$((k + 1))p" "$log")
  [ "$got" = "${expected[$k]}" ] || fail "log line $((k + 1)): \"$got\", expected \"${expected[$k]}\""
done
[ "$(tail -n 2 "$log")" = "warnings (also printed on stderr): 1"$'\n'"$warning" ] ||
  fail "the log does not end with the warning: $(tail -n 3 "$log")"

# A run without warnings says so at its end.
unset PETSC_OPTIONS
mkdir -p "$tmp/plain" && cp "$src/cases/small/case.toml" "$tmp/plain/case.toml"
"$sinter" pack "$tmp/plain" --output "$tmp/out2" --quiet --no-figures > /dev/null
[ "$(tail -n 1 "$tmp/out2/log.txt")" = "warnings: none" ] || fail "log end: $(tail -n 1 "$tmp/out2/log.txt")"
echo "provenance: --version, the log's header and its warnings as expected"
