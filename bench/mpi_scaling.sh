#!/usr/bin/env bash
# The distributed render's scaling on this machine (docs/distributed.md): `octrace render` under
# mpirun with 1, 2 and 4 ranks of one TBB thread each (--threads 1), more ranks than cores
# oversubscribing them (and said so in the table). Each configuration is first validated: its PNG
# must be byte for byte the one-process render's. Then it renders FRAMES timed frames after a
# warm-up; the table gives the frame time's median, min and max, the speed-up against 1 rank
# measured in the same run, and rank 0's communication time against the ranks' render time.
#   bench/mpi_scaling.sh [build-dir] [out-dir] [scene] [WxH] [frames]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
out=${2:-bench/results/mpi-$(date +%Y%m%d-%H%M%S)}
scene=${3:-builtin:default}
size=${4:-480x360}
frames=${5:-5}
bin="$build/apps/octrace"
[ -x "$bin" ] || { echo "mpi_scaling: $bin not built" >&2; exit 2; }
command -v mpirun >/dev/null || { echo "mpi_scaling: mpirun not found (openmpi-bin)" >&2; exit 2; }
mkdir -p "$out"
cores=$(nproc)
w=${size%x*}
h=${size#*x}
common=(render "$scene" --width "$w" --height "$h")
"$bin" "${common[@]}" -o "$out/one.png" > /dev/null
# The reference: one process, no MPI, every core's TBB thread, in the same run.
"$bin" "${common[@]}" --frames "$frames" -o "$out/ref.png" --stats-json "$out/ref.json" > /dev/null
mpi=(mpirun --allow-run-as-root --oversubscribe --bind-to none --mca btl self,vader)
for n in 1 2 4; do
  "${mpi[@]}" -np "$n" "$bin" "${common[@]}" --threads 1 -o "$out/check$n.png" > /dev/null
  cmp -s "$out/one.png" "$out/check$n.png" ||
    { echo "mpi_scaling: $n ranks gave another image than one process" >&2; exit 1; }
  "${mpi[@]}" -np "$n" "$bin" "${common[@]}" --threads 1 --frames "$frames" \
    -o "$out/run$n.png" --stats-json "$out/ranks$n.json" > "$out/ranks$n.log"
done
/usr/bin/python3 - "$out" "$cores" "$scene" "$size" "$frames" <<'PY' | tee "$out/scaling.md"
import json, sys
out, cores, scene, size, frames = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5]
print(f"{scene} at {size}, {frames} timed frames after a warm-up, one TBB thread per rank, "
      f"{cores} cores; validated: every rank count's PNG equals the one-process PNG byte for byte\n")
print("| ranks | frame ms median | min | max | speed-up vs 1 rank | rank 0 in MPI, ms | "
      "workers in MPI, ms (max) | ranks' render ms (sum) | MB gathered | pixels per rank | note |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
base = None
for n in (1, 2, 4):
    j = json.load(open(f"{out}/ranks{n}.json"))
    f = j["frame_ms"]
    base = base or f["median"]
    note = f"oversubscribed ({n} ranks on {cores} cores)" if n > cores else ""
    workers = max(j["rank_comm_ms"][1:], default=0.0)
    mb = (sum(j["rank_pixels"][1:]) * 3 + sum(j["rank_bands"][1:]) * 80) / 1e6
    print(f"| {n} | {f['median']:.1f} | {f['min']:.1f} | {f['max']:.1f} | "
          f"{base / f['median']:.2f} | {j['rank_comm_ms'][0]:.1f} | {workers:.1f} | "
          f"{sum(j['rank_render_ms']):.1f} | {mb:.1f} | "
          f"{', '.join(str(p) for p in j['rank_pixels'])} | {note} |")
r = json.load(open(f"{out}/ref.json"))["frame_ms"]
print(f"| one process, no MPI, {cores} threads | {r['median']:.1f} | {r['min']:.1f} | "
      f"{r['max']:.1f} | {base / r['median']:.2f} | | | | | | reference |")
print("\nMB gathered: the bytes the other ranks sent to rank 0 in the last frame (3 a pixel and "
      "80 a band: docs/distributed.md).")
PY
echo "mpi_scaling: wrote $out/scaling.md"
