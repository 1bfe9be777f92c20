"""Engine.rotate's fast path (python/src/rotate_fast.cpp) against the general pybind11 path: the
same bits for every call it takes, and every call it does not take (other keywords, dtypes,
layouts, subclasses, bad values) behaves exactly as before: the general path's result or
error. The GIL: kept only for CPU-backend calls of at most 1024 points."""

import threading
import time

import numpy as np
import pytest

import vkrot
from conftest import BACKENDS, engine_for

Q = np.array([0.1, -0.4, 0.3, 0.85])


def points(n, cols=3, seed=0):
    return np.random.default_rng(seed).uniform(-100, 100, (n, cols)).astype(np.float32)


def general(engine, p, q, **kw):
    """The general path's result: out= a separate array is never the fast path."""
    out = np.empty_like(p)
    engine.rotate(p, q, out=out, **kw)
    return out


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("n,cols", [(0, 3), (1, 3), (64, 3), (64, 4), (1025, 3), (70_000, 4)])
@pytest.mark.parametrize("quat", ["f32", "f64", "list", "tuple", "strided"])
def test_same_bits_as_the_general_path(backend, n, cols, quat):
    engine = engine_for(backend)
    q = {"f32": Q.astype(np.float32), "f64": Q, "list": list(Q), "tuple": tuple(Q),
         "strided": np.repeat(Q, 2)[::2]}[quat]
    p = points(n, cols, seed=n)
    expected = general(engine, p, q)
    address = p.__array_interface__["data"][0]
    got = engine.rotate(p, q)
    assert got is p and p.__array_interface__["data"][0] == address
    np.testing.assert_array_equal(p, expected)
    # The keywords the fast path takes, and wxyz order.
    p2 = points(n, cols, seed=n)
    assert engine.rotate(p2, np.roll(np.asarray(q, float), 1), order="wxyz", out=p2,
                         copy=False) is p2
    np.testing.assert_array_equal(p2, expected)
    p3 = points(n, cols, seed=n)
    assert engine.rotate(p3, q, out=None, order="xyzw") is p3
    np.testing.assert_array_equal(p3, expected)


def test_the_cached_normalisation_follows_the_quaternion():
    engine = engine_for("cpu-fast")
    for q in ([0, 0, 0, 2.0], [0, 0, 1.0, 1.0], [0, 0, -1.0, 1.0], [0.0, 0.0, 1.0, 1.0],
              [-0.0, 0.0, 1.0, 1.0], [0, 0, 1.0, 1.0]):
        p = points(64)
        expected = general(engine, p, q)
        engine.rotate(p, q)
        np.testing.assert_array_equal(p, expected)
    # The same values in the other order are another rotation.
    p, p2 = points(64), points(64)
    engine.rotate(p, [0.1, 0.2, 0.3, 0.9])
    engine.rotate(p2, [0.1, 0.2, 0.3, 0.9], order="wxyz")
    assert not np.array_equal(p, p2)


class MyEngine(vkrot.Engine):
    pass


def test_calls_it_does_not_take_behave_as_before():
    engine = engine_for("cpu-fast")
    p = points(64)
    # A subclass, copy=True, a float64 cloud, per-point quaternions: the general path's results.
    sub = MyEngine("cpu-fast")
    p1 = points(64)
    assert sub.rotate(p1, Q) is p1
    np.testing.assert_array_equal(p1, general(engine, points(64), Q))
    c = engine.rotate(p.astype(np.float64), Q)
    assert c.dtype == np.float64
    per = np.tile(Q, (64, 1)).astype(np.float32)
    p4 = points(64)
    np.testing.assert_array_equal(engine.rotate(p4, per), general(engine, points(64), per))
    # Errors: the general path's types and messages.
    with pytest.raises(vkrot.InvalidArgumentError, match="zero quaternion"):
        engine.rotate(points(64), [0, 0, 0, 0])
    with pytest.raises(vkrot.InvalidArgumentError, match="not finite"):
        engine.rotate(points(64), [0, 0, np.nan, 1])
    with pytest.raises(vkrot.InvalidArgumentError, match="order"):
        engine.rotate(points(64), Q, order="zyxw")
    with pytest.raises(TypeError, match="copy=True"):
        engine.rotate(points(64).astype(">f4"), Q)
    ro = points(64)
    ro.flags.writeable = False
    with pytest.raises((TypeError, ValueError)):
        engine.rotate(ro, Q)
    with pytest.raises(TypeError):
        engine.rotate(points(64))
    with pytest.raises(TypeError):
        engine.rotate(points(64), Q, bogus=1)
    with pytest.raises(TypeError):
        vkrot.Engine.rotate(object(), points(64), Q)
    big = points(64).astype(">f4")
    out = engine.rotate(big, Q, copy=True)
    assert out is not big and out.dtype == np.float32


def gil_released(engine, n):
    """Whether another thread ran bytecode during one rotate of n points, repeated until the
    call is long enough to tell (a held GIL lets no bytecode of another thread run)."""
    p = points(n)
    stamps, stop = [], threading.Event()

    def count():
        while not stop.is_set():
            stamps.append(time.perf_counter())
    t = threading.Thread(target=count)
    t.start()
    time.sleep(0.01)
    inside = 0
    for _ in range(200):
        start = time.perf_counter()
        engine.rotate(p, Q)
        end = time.perf_counter()
        inside += sum(start < s < end for s in stamps[-50:])
    stop.set()
    t.join()
    return inside > 0


def test_the_gil_is_released_for_larger_calls():
    # The scalar reference: slow enough that 2 M points take tens of ms.
    assert gil_released(engine_for("cpu"), 2_000_000 // 200)
