#!/usr/bin/env bash
# Benchmark of the microstructure analysis (issue 3) on a 100,000-particle sintered state:
#   1. makes the state once (packing + sintering to porosity 0.45 of bench/cases/analysis-100k;
#      about 10 minutes on a 2-core machine), kept in $OUT for later runs;
#   2. times `sinter analyze` on it: all metrics (no voxel image, no figures);
#   3. times the voxel image export at 20 voxels per small-particle diameter (HDF5 + raw).
# Usage: bench/analysis_100k.sh [BUILD_DIR] [OUT]   (defaults: build, /tmp/sinter-analysis-100k)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
out=${2:-/tmp/sinter-analysis-100k}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
snap="$out/snapshots/001_stop.h5"
if [ ! -f "$snap" ]; then
  echo "making the 100k state in $out (once)"
  "$build/sinter" run "$here/bench/cases/analysis-100k" --output "$out" --no-figures --quiet
fi
echo "commit $(git -C "$here" rev-parse --short HEAD), $(nproc) cores, $(date -u +%F)"
timed() {  # runs "$@", prints wall time and peak RSS
  /usr/bin/time -f "  wall %e s, peak RSS %M kB" "$@"
}
echo "== analysis, all metrics except the voxel image =="
for k in 1 2 3; do
  timed "$build/sinter" analyze "$snap" --no-figures | grep -E "particles \(in|porosity  |analysis took|TPB total"
done
echo "== voxel image, 20 voxels per small-particle diameter, HDF5 + raw =="
timed "$build/sinter" analyze "$snap" --no-figures --image --image-voxels 20 | grep -E "voxel image|analysis took"
ls -l "$out"/snapshots/001_stop.labels.* | awk '{print "  " $5 " bytes  " $9}'
