"""PLY and XYZ files written by hand (not by vkrot), for the file and Dask tests and
bench/dask_bench.py."""

import numpy as np

# float x y z, float nx ny nz, uchar red, double time: the vertex record of make_ply.
VERTEX = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("nx", "<f4"), ("ny", "<f4"),
                   ("nz", "<f4"), ("red", "u1"), ("time", "<f8")])


def vertices(n, seed=0, offset=0.0):
    rng = np.random.default_rng(seed)
    v = np.zeros(n, VERTEX)
    for c in "xyz":
        v[c] = rng.uniform(-50, 50, n) + offset
    nrm = rng.normal(size=(n, 3))
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    v["nx"], v["ny"], v["nz"] = nrm.T
    v["red"] = rng.integers(0, 256, n)
    v["time"] = np.sort(rng.uniform(0, 0.1, n))
    return v


def ply_header(n, fmt="binary_little_endian", faces=0):
    lines = ["ply", f"format {fmt} 1.0", "comment made by the vkrot tests",
             f"element vertex {n}", "property float x", "property float y", "property float z",
             "property float nx", "property float ny", "property float nz",
             "property uchar red", "property double time"]
    if faces:
        lines += [f"element face {faces}", "property list uchar int vertex_indices"]
    return ("\n".join(lines + ["end_header"]) + "\n").encode()


def make_ply(path, n=1000, seed=0, fmt="binary_little_endian", faces=0):
    """A PLY file of n vertices (VERTEX) and `faces` triangles; returns the vertices."""
    v = vertices(n, seed)
    with open(path, "wb") as f:
        f.write(ply_header(n, fmt, faces))
        if fmt == "ascii":
            for r in v:
                f.write((" ".join(repr(float(r[c])) if c not in ("red",) else str(int(r[c]))
                                  for c in VERTEX.names) + "\n").encode())
            for i in range(faces):
                f.write(f"3 {i % n} {(i + 1) % n} {(i + 2) % n}\n".encode())
        else:
            big = fmt == "binary_big_endian"
            f.write((v.astype(VERTEX.newbyteorder(">")) if big else v).tobytes())
            for i in range(faces):
                f.write(np.uint8(3).tobytes() + np.array([i % n, (i + 1) % n, (i + 2) % n],
                                                         ">i4" if big else "<i4").tobytes())
    return v


def make_xyz(path, n=1000, seed=0):
    rng = np.random.default_rng(seed)
    p = rng.uniform(-100, 100, (n, 3))
    with open(path, "w") as f:
        for x, y, z in p:
            f.write(f"{x!r} {y!r} {z!r}\n")
    return p


def csv(values):
    """A CLI list value: --flag=a,b,c (the = keeps a leading minus from reading as a flag)."""
    return ",".join(repr(float(v)) for v in np.ravel(values))
