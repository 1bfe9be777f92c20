"""Futures (*_async) and threads sharing one Engine: the same results as the synchronous calls,
arrays kept alive by the future, the GIL released during calls."""

import gc
import threading
import time

import numpy as np
import pytest

import vkrot


def data(seed, n=20_000):
    g = np.random.default_rng(seed)
    return g.normal(size=(n, 3)).astype(np.float32), g.normal(size=(n, 4)).astype(np.float32)


def test_rotate_async_matches_sync(engine):
    p, q = data(0)
    expected = engine.rotate(p.copy(), q)
    work = p.copy()
    f = engine.rotate_async(work, q)
    assert isinstance(f, vkrot.Future)
    assert f.wait(timeout=60)
    assert f.done()
    r = f.result()
    assert r is work
    np.testing.assert_array_equal(r, expected)


def test_future_keeps_arrays_alive(engine):
    def start():
        p, q = data(1)
        expected = engine.rotate(p.copy(), q)
        return engine.rotate_async(p, q), expected  # p, q dropped here

    f, expected = start()
    gc.collect()
    np.testing.assert_array_equal(f.result(timeout=60), expected)


def test_every_async_twin(engine):
    p, q = data(2, 5000)
    pose = (q[0], [1.0, 2.0, 3.0])
    calls = [
        ("rotate", (p, q[0]), {}),
        ("rotate_axis_angle", (p, [0, 0, 1], 0.3), {}),
        ("rotate_rotvec", (p, [0.1, 0.2, 0.3]), {}),
        ("transform", (p, pose), {"center": [1, 0, 0]}),
        ("deskew", (p, np.arange(5000.0), pose, np.eye(4)), {}),
        ("slerp", (q, q[::-1].copy(), np.full(5000, 0.3)), {}),
        ("slerp", (q[0], q[1], np.linspace(0, 1, 50)), {"order": "wxyz"}),
        ("compose", (q, q[1]), {}),
        ("compose", (q, q), {"order": "wxyz"}),
    ]
    for name, args, kwargs in calls:
        fresh = [a.copy() if isinstance(a, np.ndarray) else a for a in args]
        expected = getattr(engine, name)(*fresh, **kwargs)
        fresh = [a.copy() if isinstance(a, np.ndarray) else a for a in args]
        got = getattr(engine, name + "_async")(*fresh, **kwargs).result(timeout=60)
        np.testing.assert_array_equal(got, expected, err_msg=name)


def test_async_float64_points(engine):
    p = 4e6 + np.random.default_rng(3).uniform(-10, 10, size=(3000, 3))
    expected = engine.rotate(p.copy(), [0.1, 0.2, 0.3, 0.9])
    np.testing.assert_array_equal(engine.rotate_async(p, [0.1, 0.2, 0.3, 0.9]).result(60),
                                  expected)


def test_async_engine_error_arrives_through_result(engine):
    buf = np.zeros((1001, 3), np.float32)
    try:
        f = engine.rotate_async(buf[:-1], [0, 0, 0, 1.0], out=buf[1:])
    except vkrot.InvalidArgumentError:
        return  # checked on the calling thread: also a correct place to raise it
    with pytest.raises(vkrot.InvalidArgumentError):
        f.result(timeout=60)


def test_threads_share_one_engine(engine):
    inputs = [data(10 + i, 30_000) for i in range(4)]
    expected = [engine.rotate(p.copy(), q) for p, q in inputs]
    results = [None] * len(inputs)
    errors = []

    def work(i):
        try:
            p, q = inputs[i]
            for _ in range(5):
                out = np.empty_like(p)
                engine.rotate(p, q, out=out)
            results[i] = out
        except Exception as e:  # reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(inputs))]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert not errors, errors
    for r, e in zip(results, expected):
        np.testing.assert_array_equal(r, e)


def test_gil_is_released_during_a_call():
    # Another Python thread runs while the engine call is under way: its timestamps fall inside
    # the call's interval (with the GIL held, no bytecode of another thread could run there).
    # On the scalar reference: one thread, so a core is left for the counting thread, and a
    # call long enough (tens of ms) for it to be scheduled on a loaded machine.
    from conftest import engine_for
    engine = engine_for("cpu")
    p = np.ones((4_000_000, 3), np.float32)
    stamps = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            stamps.append(time.perf_counter())

    counter = threading.Thread(target=count)
    counter.start()
    time.sleep(0.01)
    start = time.perf_counter()
    engine.rotate(p, [0, 0, 0.6, 0.8])
    end = time.perf_counter()
    stop.set()
    counter.join()
    inner = [s for s in stamps if start + 0.2 * (end - start) < s < end - 0.2 * (end - start)]
    assert inner, f"no Python progress during a {1e3 * (end - start):.1f} ms engine call"


def test_future_keeps_converted_copies_alive(engine):
    # Per-point quaternions in float64 wxyz are converted into a copy the call owns; times become
    # a float32 tau the call owns. Both must live until the call is done, not until it returns.
    n = 200_000
    p, q = data(20, n)
    q64 = q.astype(np.float64)[:, [3, 0, 1, 2]]
    expected_r = engine.rotate(p.copy(), q64, order="wxyz")
    times = np.linspace(0, 1, n)
    pose = (q[0], [1.0, 0, 0])
    expected_d = engine.deskew(p.copy(), times, pose, np.eye(4))
    fr = engine.rotate_async(p.copy(), q64, order="wxyz")
    fd = engine.deskew_async(p.copy(), times, pose, np.eye(4))
    junk = [bytearray(b"\xff" * 4096) for _ in range(2000)]  # reuse of freed memory shows
    np.testing.assert_array_equal(fr.result(timeout=60), expected_r)
    np.testing.assert_array_equal(fd.result(timeout=60), expected_d)
    del junk
