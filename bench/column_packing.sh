# Sourced by the scaling benchmarks: the NiO/YSZ column of N particles with the aspect of
# cases/nio-ysz (lateral size ∝ N^(1/3), stop at porosity 0.45) in DIR/nN, packed once.
# column_packing BUILD_DIR DIR N  → prints the case folder; its green state is
# FOLDER/output/snapshots/000_green.h5 (packed now if missing; the packing time goes to stderr).
column_packing() {
  local build=$1 work=$2 n=$3
  local dir="$work/n$n"
  mkdir -p "$dir"
  local lateral
  lateral=$(python3 -c "print(6.25e-6 * ($n / 1e4) ** (1.0 / 3.0))")
  sed -e "s/^particles = .*/particles = $n/" -e "s/^lateral_size = .*/lateral_size = $lateral/" \
      -e "s/^stops = .*/stops = [0.45]/" cases/nio-ysz/case.toml > "$dir/case.toml"
  if [ ! -f "$dir/output/snapshots/000_green.h5" ]; then
    local t0
    t0=$(date +%s.%N)
    "$build/sinter" pack "$dir" --output "$dir/output" --quiet --no-figures
    echo "packed $n particles in $(python3 -c "print(round($(date +%s.%N) - $t0, 1))") s" >&2
  fi
  echo "$dir"
}
