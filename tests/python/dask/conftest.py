"""A two-process local Dask cluster and 20 small PLY files for the vkrot.dask tests."""

import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "files"))
from plyfiles import make_ply  # noqa: E402  (the file tests' PLY writer)

N_FILES = 20


@pytest.fixture(scope="session")
def client():
    from distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                           dashboard_address=None, host="127.0.0.1", timeout=60)
    c = Client(cluster, timeout=60)
    c.wait_for_workers(2, timeout=60)
    yield c
    c.close(timeout=30)
    cluster.close(timeout=30)


@pytest.fixture(scope="session")
def inputs(tmp_path_factory):
    d = tmp_path_factory.mktemp("inputs")
    paths = []
    for i in range(N_FILES):
        p = d / f"scan{i:02d}.ply"
        make_ply(p, n=2000 + 97 * i, seed=100 + i, faces=i % 3)
        paths.append(str(p))
    return paths


def pose_of(i):
    """A different rigid 4x4 matrix per file."""
    a = 0.1 + 0.05 * i
    c, s = np.cos(a), np.sin(a)
    m = np.eye(4)
    m[:3, :3] = [[c, -s, 0], [s, c, 0], [0, 0, 1]]
    m[:3, 3] = [i, -2.0 * i, 0.5]
    return m


@pytest.fixture(scope="session")
def serial(inputs, tmp_path_factory):
    """The outputs of a serial loop of vkrot.transform_file: what every Dask run must match."""
    import vkrot
    d = tmp_path_factory.mktemp("serial")
    engine = vkrot.Engine()
    out = {}
    for i, src in enumerate(inputs):
        dst = d / os.path.basename(src)
        vkrot.transform_file(src, dst, rotation=pose_of(i), engine=engine)
        out[os.path.basename(src)] = dst.read_bytes()
    return out
