#!/usr/bin/python3
"""vkrot.dask.transform_files on a local two-process Dask cluster against a serial loop of
vkrot.transform_file, on the same files (issue 10 §6, the Dask row).

    PYTHONPATH=build/python /usr/bin/python3 bench/dask_bench.py [--files 20] [--points 200000]

Writes N binary PLY files (float x, y, z, nx, ny, nz, uchar red, double time) into a temporary
directory, then times: (1) a serial loop in this process with one Engine, (2) the same jobs as
one Dask task per file on LocalCluster(n_workers=2, processes=True, threads_per_worker=1), each
worker with its own Engine (created by a warm-up task, not timed: a device is created once per
worker). Serial and Dask runs alternate (best of --repeat each), the outputs of both are
compared byte for byte. Reports seconds, points/s and the ratio serial / dask (> 1: Dask is
faster). Cluster start-up is not timed.
"""

import argparse
import os
import shutil
import sys
import tempfile

import numpy as np

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests", "python", "files"))
from plyfiles import make_ply  # noqa: E402
from _timing import cpu_label, seconds  # noqa: E402

import vkrot  # noqa: E402
import vkrot.dask  # noqa: E402


def pose(i):
    a = 0.1 + 0.05 * i
    m = np.eye(4)
    m[:3, :3] = [[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]]
    m[:3, 3] = [i, -2.0 * i, 0.5]
    return m


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--files", type=int, default=20)
    ap.add_argument("--points", type=int, default=200_000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--backend", default="auto")
    ap.add_argument("--repeat", type=int, default=3, help="best of this many runs each")
    ap.add_argument("--no-tune-malloc", action="store_true",
                    help="keep Dask's MALLOC_TRIM_THRESHOLD_ effect (transform_files(tune_malloc=False))")
    args = ap.parse_args()

    root = tempfile.mkdtemp(prefix="vkrot-dask-bench-")
    try:
        inputs = []
        for i in range(args.files):
            p = os.path.join(root, f"in{i:02d}.ply")
            make_ply(p, n=args.points, seed=i)
            inputs.append(p)
        total_points = args.files * args.points
        mb = sum(os.path.getsize(p) for p in inputs) / 1e6

        def jobs(out):
            os.makedirs(out, exist_ok=True)
            return [(s, os.path.join(out, os.path.basename(s)), pose(i))
                    for i, s in enumerate(inputs)]

        engine = vkrot.Engine(backend=args.backend)
        from distributed import Client, LocalCluster
        serial, dasked = [], []
        with LocalCluster(n_workers=args.workers, processes=True, threads_per_worker=1,
                          dashboard_address=None, host="127.0.0.1") as cluster, \
                Client(cluster) as client:
            client.wait_for_workers(args.workers, timeout=60)
            # Warm-up: each worker imports vkrot and creates its Engine; the page cache holds
            # the inputs.
            vkrot.dask.transform_files(jobs(os.path.join(root, "warm")), client,
                                       backend=args.backend, timeout=300,
                                       tune_malloc=not args.no_tune_malloc)
            # Serial and Dask runs alternate, so that both see the same machine load.
            for _ in range(args.repeat):
                def serial_loop():
                    for src, dst, m in jobs(os.path.join(root, "serial")):
                        vkrot.transform_file(src, dst, rotation=m, engine=engine)

                def dask_run():
                    vkrot.dask.transform_files(jobs(os.path.join(root, "dask")), client,
                                               backend=args.backend, timeout=600,
                                               tune_malloc=not args.no_tune_malloc)
                serial.append(seconds(serial_loop))
                dasked.append(seconds(dask_run))
            engines = vkrot.dask.worker_engines(client)

        for src in inputs:
            n = os.path.basename(src)
            with open(os.path.join(root, "serial", n), "rb") as a, \
                    open(os.path.join(root, "dask", n), "rb") as b:
                assert a.read() == b.read(), f"{n}: the Dask output differs from the serial one"

        s, d = min(serial), min(dasked)
        print(f"cpu: {cpu_label()}; engine: {engine.describe()}")
        print(f"{args.files} files x {args.points} points ({mb:.1f} MB binary PLY), best of "
              f"{args.repeat}")
        print(f"serial loop (1 process):          {s:7.3f} s  {total_points / s / 1e6:6.2f} M points/s")
        print(f"vkrot.dask ({args.workers} worker processes{', malloc untuned' if args.no_tune_malloc else ''}): {d:7.3f} s  "
              f"{total_points / d / 1e6:6.2f} M points/s")
        print(f"ratio serial / dask: {s / d:.2f}x   (outputs identical byte for byte)")
        print("engines created per worker:",
              sorted(v["engines_created"] for v in engines.values()))
    finally:
        shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
