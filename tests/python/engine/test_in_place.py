"""Zero copy: float32 points are worked on in place — the buffer address is unchanged and the
result is correct — and a 50 M-point in-place rotate raises peak RSS by less than 5 MB."""

import os
import subprocess
import sys
import textwrap

import numpy as np

from conftest import EPS, ROTATE_EPS, apply, assert_within, quat_matrix


def address(a):
    return a.__array_interface__["data"][0]


def test_in_place_keeps_the_buffer(engine):
    for width in (3, 4):
        p = np.random.default_rng(0).normal(size=(4096, width)).astype(np.float32)
        before = p.copy()
        where = address(p)
        q = np.array([0.0, 0.6, 0.0, 0.8])
        r = engine.rotate(p, q)
        assert r is p and address(r) == where
        assert_within(p[:, :3], apply(quat_matrix(q.astype(np.float32)), before[:, :3]),
                      ROTATE_EPS * EPS * np.linalg.norm(before[:, :3], axis=1), "in place")
        r = engine.rotate(p, q, out=p)  # out is points: in place too
        assert r is p and address(r) == where


def test_in_place_on_every_points_operation(engine):
    p = np.random.default_rng(1).normal(size=(1000, 3)).astype(np.float32)
    where = address(p)
    pose = np.eye(4)
    for r in (engine.rotate_axis_angle(p, [0, 0, 1], 0.5), engine.rotate_rotvec(p, [0.1, 0, 0]),
              engine.transform(p, pose), engine.deskew(p, np.arange(1000.0), pose, pose),
              engine.rotate(p, np.tile([0, 0, 0, 1.0], (1000, 1)).astype(np.float32))):
        assert r is p and address(r) == where


# Run in a child process so that the peak (VmHWM) starts from this test's own allocation, not
# from whatever earlier tests peaked at. On cpu-fast: the CPU fast path works on the caller's
# memory directly, which is what the zero-copy claim is about, and it is the fast backend (the
# 50 M points take a fraction of a second); Vulkan's host-import path is covered by the buffer
# address test above on lavapipe.
CHILD = textwrap.dedent("""
    import numpy as np, vkrot

    def hwm_kb():
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1])

    n = 50_000_000
    e = vkrot.Engine("cpu-fast")
    e.rotate(np.ones((100_000, 3), np.float32), [0, 0, 0, 1])  # warm: the pool's threads
    p = np.empty((n, 3), np.float32)
    p[:, 0] = 1.0
    p[:, 1] = 2.0
    p[:, 2] = 3.0
    where = p.__array_interface__["data"][0]
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")  # reset VmHWM to the current RSS
    except OSError:
        pass
    before = hwm_kb()
    q = np.array([0.0, 0.0, np.sin(0.25), np.cos(0.25)])
    r = e.rotate(p, q)
    after = hwm_kb()
    assert r is p and p.__array_interface__["data"][0] == where
    print(before, after, p[0].tolist(), p[n // 2].tolist(), p[-1].tolist())
""")


def test_50m_points_in_place_peak_rss_under_5mb():
    out = subprocess.run([sys.executable, "-c", CHILD], capture_output=True, text=True,
                         timeout=120, env=os.environ)
    assert out.returncode == 0, out.stderr
    fields = out.stdout.split(maxsplit=2)
    before, after = int(fields[0]), int(fields[1])
    assert before > 50_000_000 * 12 // 1024  # the array itself was resident
    assert after - before < 5 * 1024, f"peak RSS rose by {(after - before) / 1024:.1f} MB"
    rows = [np.array(eval(s)) for s in fields[2].replace("] [", "]|[").split("|")]
    q = np.array([0.0, 0.0, np.sin(0.25), np.cos(0.25)], np.float32)
    expected = apply(quat_matrix(q), np.array([[1.0, 2.0, 3.0]]))[0]
    for row in rows:
        assert np.linalg.norm(row - expected) <= ROTATE_EPS * EPS * np.sqrt(14)
