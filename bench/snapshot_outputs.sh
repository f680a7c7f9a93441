#!/usr/bin/env bash
# Writes the hits and PNG bytes of the conformance scenes for every backend x layout that the given
# octrace binary can run, so that two builds can be compared byte for byte after a refactor:
#   bench/snapshot_outputs.sh build/ci/apps/octrace /tmp/before
#   (change, rebuild)
#   bench/snapshot_outputs.sh build/ci/apps/octrace /tmp/after
#   diff -r /tmp/before /tmp/after && echo identical
# Rays for `trace` come from bench/make_probe_rays.py (fixed seed): random origins around the scene
# and random directions, a quarter of them with exact +0 or -0 components. BACKENDS overrides the
# backends (default "tbb opencl").
set -euo pipefail
exe=$1
out=$2
models=${MODELS:-$(cd "$(dirname "$0")/.." && pwd)/../shared/models}
mkdir -p "$out"
here=$(cd "$(dirname "$0")" && pwd)
scenes=(
  "sphere3|builtin:sphere:3|6|8|0,0,0|1"
  "points2k|builtin:points:2000:7|6|1|10,10,10|10"
  "room|builtin:room|5|4|0,1,0|1"
  "default|builtin:default|6|8|0,1,0|1"
  "bunny_res4|$models/bun_zipper_res4.ply|6|8|-0.017,0.11,0|0.08"
  "cornell|$models/CornellBox-Original.obj|5|4|0,1,0|1"
  "teapot|$models/teapot.obj|7|12|0,1.5,0|3.2"
)
backends=(${BACKENDS:-tbb opencl})
for entry in "${scenes[@]}"; do
  IFS='|' read -r name spec depth prims centre half <<<"$entry"
  case "$spec" in builtin:*) ;; *) [ -f "$spec" ] || { echo "skip $name: $spec absent"; continue; } ;; esac
  python3 "$here/make_probe_rays.py" "$out/$name.rays" "${RAYS:-3072}" "$centre" "$half"
  for b in "${backends[@]}"; do
    for l in exhaustive linear hash; do
      tag="$name.$b.$l"
      common=(--backend "$b" --layout "$l" --max-depth "$depth" --max-prims-per-leaf "$prims")
      "$exe" render "$spec" "${common[@]}" --width 96 --height 80 -o "$out/$tag.png" \
        --hits "$out/$tag.render.hits" >/dev/null
      "$exe" trace "$spec" "${common[@]}" --rays "$out/$name.rays" --hits "$out/$tag.trace.hits" >/dev/null
    done
  done
done
ls "$out" | wc -l
