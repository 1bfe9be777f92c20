"""vkrot.rotation.set_output_cache: large float32 results of Rotation.apply reuse a cached
buffer only once nothing refers to it any more; a result in use, or a view of one, is never
overwritten; off by default and emptied by set_output_cache(0)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as ScipyRotation

import vkrot
import vkrot.rotation as vr
from conftest import APPLY_KERNEL

N = 2_000_000          # 24 MB of float32 results: above the cache's 16 MiB floor


@pytest.fixture
def cache():
    previous = vr.set_output_cache(256 << 20)
    yield
    vr.set_output_cache(previous)


def check(result, r_scipy, v):
    expected = r_scipy.apply(v.astype(np.float64))
    err = np.linalg.norm(result - expected, axis=1) / np.maximum(np.linalg.norm(expected, axis=1), 1e-30)
    assert result.dtype == np.float32 and result.shape == v.shape
    assert err.max() <= APPLY_KERNEL


def test_off_by_default_and_results_are_plain_arrays():
    assert vr.set_output_cache(0) == 0
    v = np.ones((N, 3), np.float32)
    out = vkrot.Rotation.from_rotvec([0, 0, 0.5]).apply(v)
    assert out.base is None and out.flags.owndata


def test_a_result_in_use_is_never_reused(cache):
    rng = np.random.default_rng(3)
    v = rng.standard_normal((N, 3), dtype=np.float32)
    r1, r2 = vkrot.Rotation.from_rotvec([0.1, 0.2, 0.3]), vkrot.Rotation.from_rotvec([-1, 0.5, 2])
    s1, s2 = ScipyRotation.from_rotvec([0.1, 0.2, 0.3]), ScipyRotation.from_rotvec([-1, 0.5, 2])
    a = r1.apply(v)
    b = r2.apply(v)                       # a is alive: a new buffer
    assert not np.shares_memory(a, b)
    check(a, s1, v)
    check(b, s2, v)
    view = a[1000:1010].copy(), a[1000:1010]
    del a
    c = r2.apply(v)                       # a's buffer is still held by the view
    assert not np.shares_memory(c, view[1]) and not np.shares_memory(c, b)
    assert np.array_equal(view[0], view[1])
    check(c, s2, v)
    del view, b
    d = r1.apply(v)                       # now a buffer is free: reused
    assert d.base is not None
    assert not np.shares_memory(d, c)
    check(d, s1, v)
    # A smaller result reuses a buffer up to twice its size; a one-vector-many-rotations
    # result comes from the cache too.
    del d
    e = r2.apply(v[: N * 3 // 4])
    check(e, s2, v[: N * 3 // 4])
    assert not np.shares_memory(e, c)


def test_off_again_empties_the_cache(cache):
    v = np.ones((N, 3), np.float32)
    r = vkrot.Rotation.from_rotvec([0, 0, 1.0])
    r.apply(v)
    assert vr.set_output_cache(0) == 256 << 20
    out = r.apply(v)
    assert out.base is None
    with pytest.raises(ValueError):
        vr.set_output_cache(-1)
