#!/usr/bin/env python3
"""Writes a rays file (docs/file-formats.md) for bench/snapshot_outputs.sh:
    make_probe_rays.py OUT N CX,CY,CZ HALF
N rays with origins uniform in the cube of centre C and half-size 1.2 * HALF and directions
uniform in [-1, 1]^3, a quarter of them with an exact +0 or -0 component. Fixed seed, so the file
is the same on every run."""
import random
import struct
import sys


def main():
    path, n = sys.argv[1], int(sys.argv[2])
    centre = [float(v) for v in sys.argv[3].split(",")]
    half = 1.2 * float(sys.argv[4])
    rng = random.Random(12345)
    body = []
    for i in range(n):
        o = [c + rng.uniform(-half, half) for c in centre]
        d = [rng.uniform(-1.0, 1.0) for _ in range(3)]
        if i % 4 == 0:
            d[(i // 4) % 3] = -0.0 if (i & 8) else 0.0
        if d == [0.0, 0.0, 0.0]:
            d[0] = 1.0
        body.append(struct.pack("<8f", *o, *d, 0.0, float("inf")))
    with open(path, "wb") as f:
        f.write(b"OCTRAYS1" + struct.pack("<II", n, 0) + b"".join(body))


main()
