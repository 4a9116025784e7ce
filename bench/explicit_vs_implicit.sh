#!/bin/bash
# Implicit against explicit at equal accuracy (issue 8): sinters one green packing from ε ≈ 0.5 to
# 0.35 with (1) a converged implicit reference (max_dh = 0.5, max_displacement = 0.025), (2) the
# default implicit settings and (3) the explicit reference integrator at each mass scaling; reports
# for each the sintering wall time and the largest porosity deviation from the reference at equal
# normalized time (the reference's curve interpolated linearly at the run's own steps).
#   bench/explicit_vs_implicit.sh BUILD [CASE_DIR (cases/small)] [SCALINGS ("1e19 1e18 1e17")]
# Environment: OUT (default /tmp/explicit_vs_implicit). Writes OUT/results.csv.
set -euo pipefail
build=$1 case_dir=${2:-cases/small} scalings=${3-"1e19 1e18 1e17"}
out=${OUT:-/tmp/explicit_vs_implicit}
mkdir -p "$out"
# variant NAME SINTERING_KEYS [EXPLICIT_KEYS]: the case with stops 0.45/0.40/0.35, no reduction.
variant() {
  local dir=$out/$1
  mkdir -p "$dir"
  sed -e 's/^stops = .*/stops = [0.45, 0.40, 0.35]/' -e 's/^from_stops = .*/from_stops = []/' \
      -e "s/^\[sintering\]\$/[sintering]\n$2/" "$case_dir/case.toml" > "$dir/case.toml"
  [ -n "${3:-}" ] && printf '\n[sintering.explicit]\n%s\n' "$3" >> "$dir/case.toml"
  "$build/sinter" run "$dir" --output "$dir/out" --quiet --no-figures
}
variant reference 'max_dh = 0.5\nmax_displacement = 0.025'
variant implicit ''
for m in $scalings; do variant "explicit_$m" 'method = "explicit"' "mass_scaling = $m"; done
python3 - "$out" reference implicit $(for m in $scalings; do echo "explicit_$m"; done) <<'PY'
import csv, re, sys
out, names = sys.argv[1], sys.argv[2:]
def curve(name):
    with open(f"{out}/{name}/out/history.csv") as f:
        rows = [(float(r["normalized_time"]), float(r["porosity"]), int(r["iterations"])) for r in csv.DictReader(f)]
    log = open(f"{out}/{name}/out/log.txt").read()
    m = re.search(r"sintering done: (\d+) steps in ([0-9.]+) s", log)
    return rows, int(m.group(1)), float(m.group(2))
ref, _, _ = curve("reference")
def eps_ref(t):
    for (t0, e0, _), (t1, e1, _) in zip(ref, ref[1:]):
        if t0 <= t <= t1:
            return e0 if t1 == t0 else e0 + (e1 - e0) * (t - t0) / (t1 - t0)
    return None
t_end = ref[-1][0]
with open(f"{out}/results.csv", "w") as f:
    w = csv.writer(f)
    w.writerow(["run", "steps", "substeps_or_iterations", "sinter_wall_s", "t_over_tau_at_0.35", "max_porosity_deviation"])
    for n in names:
        rows, steps, wall = curve(n)
        dev = max(abs(e - eps_ref(t)) for t, e, _ in rows if t <= t_end and eps_ref(t) is not None)
        w.writerow([n, steps, sum(r[2] for r in rows), wall, f"{rows[-1][0]:.5g}", f"{dev:.4f}"])
print(open(f"{out}/results.csv").read())
PY
