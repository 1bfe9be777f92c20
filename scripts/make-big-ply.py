#!/usr/bin/env python3
"""Writes a large binary little-endian PLY point cloud for timing and memory checks.

    scripts/make-big-ply.py OUT.ply POINTS [--seed N]

Each vertex: float x y z nx ny nz, uchar red green blue (27 bytes), as Open3D/PCL write them.
Points lie in a 100 m cube with unit normals; one random block of 65536 points is repeated with a
different x offset per block, so writing gigabytes takes seconds without numpy.
"""
import argparse
import math
import random
import struct
import sys

BLOCK = 65536


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("points", type=int)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    rng = random.Random(args.seed)
    rec = struct.Struct("<6f3B")
    rows = []
    for _ in range(BLOCK):
        n = [rng.gauss(0, 1) for _ in range(3)]
        s = math.sqrt(sum(c * c for c in n)) or 1.0
        rows.append((rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(0, 30),
                     n[0] / s, n[1] / s, n[2] / s,
                     rng.randrange(256), rng.randrange(256), rng.randrange(256)))
    header = ("ply\nformat binary_little_endian 1.0\ncomment made by scripts/make-big-ply.py\n"
              f"element vertex {args.points}\n"
              "property float x\nproperty float y\nproperty float z\n"
              "property float nx\nproperty float ny\nproperty float nz\n"
              "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n")
    # Eight variants of the block (x shifted), packed once, then repeated.
    blocks = []
    for k in range(8):
        blocks.append(b"".join(rec.pack(r[0] + 100 * k, *r[1:]) for r in rows))
    with open(args.out, "wb") as f:
        f.write(header.encode())
        left, i = args.points, 0
        while left > 0:
            n = min(left, BLOCK)
            f.write(blocks[i % 8][: n * rec.size])
            left -= n
            i += 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
