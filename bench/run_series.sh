#!/usr/bin/env bash
# The thesis's chapter 5 series on this machine: point clouds of 1k..1M points (1 primitive per
# leaf, as the thesis) and the meshes in ../shared/models, 512x512, every layout:traversal pairing
# (the thesis's hash:bfs and linear:bfs beside octrace's ordered traversal and sparse layout) on
# the given backends. Writes CSV, a Markdown table and a PNG plot under the output folder.
#   bench/run_series.sh [build-dir] [out-dir] [backends, comma separated] [frames]
# POINTS overrides the cloud sizes (space separated). EXHAUSTIVE_MAX (default 16000) skips the exhaustive layout above that many primitives: on a
# 2-core CPU the 64k cloud takes about 40 s per exhaustive frame.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
out=${2:-bench/results/$(date +%Y%m%d-%H%M%S)}
backends=${3:-tbb}
frames=${4:-10}
exhaustive_max=${EXHAUSTIVE_MAX:-16000}
mkdir -p "$out"
bin="$build/bench/bench_frames"
[ -x "$bin" ] || { echo "run_series: $bin not built (cmake --build --preset release)" >&2; exit 2; }

points=""
for n in ${POINTS:-1000 4000 16000 64000 250000 1000000}; do points+="builtin:points:$n,"; done
"$bin" --scenes "${points%,}" --backends "$backends" --frames "$frames" \
  --exhaustive-max-prims "$exhaustive_max" --csv "$out/points.csv" --md "$out/points.md" 2>&1 | tee "$out/points.log"

meshes=""
for m in bun_zipper_res4.ply teapot.obj bun_zipper.ply horse.ply; do
  [ -f "../shared/models/$m" ] && meshes+="../shared/models/$m,"
done
if [ -n "$meshes" ]; then
  "$bin" --scenes "${meshes%,}" --backends "$backends" --frames "$frames" --max-prims-per-leaf 12 \
    --exhaustive-max-prims "$exhaustive_max" \
    --csv "$out/meshes.csv" --md "$out/meshes.md" 2>&1 | tee "$out/meshes.log"
fi

if command -v gnuplot >/dev/null; then
  gnuplot -e "csv='$out/points.csv'; png='$out/points.png'" bench/plot_points.gp
fi
echo "run_series: results in $out"
